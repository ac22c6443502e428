#pragma once
// The triaxial cell's drive: the axial direction (two platens) and the radial direction
// (lateral cylinder) are each driven by a target stress (servo), or a prescribed strain rate;
// the radial direction can also keep the volume constant. The stage laws
// (lab/stage_laws.hpp) say which, the drive moves the walls.
#include "control/servo.hpp"
#include "lab/stage_laws.hpp"
#include "lab/triaxial/triaxial_cell.hpp"

namespace grainlab {

// Sets the platen velocities and the cylinder's radius rate for the next step.
// `reference_volume` is the volume kept by DriveMode::constant_volume (radial only).
void apply_drive(Simulation& sim, const TriaxialCell& cell, const DirectionDrive& axial, const DirectionDrive& radial,
                 const ServoSettings& servo, double reference_volume);

}  // namespace grainlab
