#pragma once
// One stress-path controller for the triaxial cell: the axial direction (two platens) and
// the radial direction (lateral cylinder) are each driven by a target stress (servo) or a
// prescribed strain rate; the radial direction can also keep the volume constant.
// Stages (isotropic, drained, CSD, undrained, constant p') are target laws on top of it.
#include "control/servo.hpp"
#include "walls/triaxial_cell.hpp"

namespace grainlab {

enum class DriveMode { stress, strain_rate, constant_volume };

struct DirectionDrive {
  DriveMode mode = DriveMode::stress;
  double target_stress = 0.0;  // Pa, compression positive (stress mode)
  double strain_rate = 0.0;    // 1/s, compression positive (strain-rate mode)
};

// Sets the platen velocities and the cylinder's radius rate for the next step.
// `reference_volume` is the volume kept by DriveMode::constant_volume (radial only).
void apply_drive(Simulation& sim, const TriaxialCell& cell, const DirectionDrive& axial, const DirectionDrive& radial,
                 const ServoSettings& servo, double reference_volume);

}  // namespace grainlab
