#pragma once
// The periodic cell's drive (docs/physics.md §13.3): each axis of the cell is driven by a target
// normal stress (a servo on that axis's strain rate) or by a prescribed strain rate, mixed
// freely; the lateral axes can also keep the volume exactly constant. The stage laws
// (lab/stage_laws.hpp) give an axial direction (z) and a lateral one (x and y, each servoed on
// its own stress); the drive sets the cell's velocity gradient for the next step.
#include "control/servo.hpp"
#include "engine/simulation.hpp"
#include "lab/periodic/cell_stress.hpp"
#include "lab/stage_laws.hpp"

namespace grainlab {

// Sets sim.settings.periodic->velocity_gradient for the next step. `measured`: the cell's stress
// and stiffness now; `reference_volume`: the volume kept by DriveMode::constant_volume (lateral
// only), m^3.
void apply_cell_drive(Simulation& sim, const DirectionDrive& axial, const DirectionDrive& lateral,
                      const CellStress& measured, const ServoSettings& servo, double reference_volume);

// The servo law of one axis: the compression strain rate (1/s, compression positive) that closes
// a fraction `gain_factor` of the stress error in one step on the affine stiffness M (Pa),
//   eps_dot = alpha (sigma_target - sigma) / (M dt),  |eps_dot| <= max_strain_rate,
// and +-max_strain_rate while no contact carries load (M = 0).
inline double servo_strain_rate(double target_stress, double stress, double affine_stiffness, double dt,
                                const ServoSettings& servo) {
  // The wall servo's law (control/servo.hpp) with stresses for forces and M for K_c.
  return servo_inward_velocity(target_stress, stress, affine_stiffness, dt, servo.gain_factor, servo.max_strain_rate);
}

}  // namespace grainlab
