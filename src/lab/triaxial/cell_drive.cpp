#include "lab/triaxial/cell_drive.hpp"

#include <cmath>

namespace grainlab {

void apply_drive(Simulation& sim, const TriaxialCell& cell, const DirectionDrive& axial, const DirectionDrive& radial,
                 const ServoSettings& servo, double reference_volume) {
  const double dt = sim.settings.time_step;
  const double height = cell.height(sim), radius = cell.radius(sim);
  Wall& bottom = sim.walls[cell.bottom];
  Wall& top = sim.walls[cell.top];
  Wall& lateral = sim.walls[cell.lateral];

  // Axial: each platen on its own measured force (PFC servos each wall separately), or
  // symmetric strain control: each platen moves by eps_dot H / 2 towards the centre.
  if (axial.mode == DriveMode::stress) {
    const double area = cell.platen_area(sim), v_max = servo.max_strain_rate * height;
    for (Wall* platen : {&bottom, &top})
      platen->normal_velocity = servo_inward_velocity(axial.target_stress * area, platen->normal_force_sum,
                                                      platen->stiffness_sum, dt, servo.gain_factor, v_max);
  } else {
    bottom.normal_velocity = top.normal_velocity = 0.5 * axial.strain_rate * height;
  }

  // Radial.
  switch (radial.mode) {
    case DriveMode::stress: {
      const double v_in = servo_inward_velocity(radial.target_stress * cell.lateral_area(sim), lateral.normal_force_sum,
                                                lateral.stiffness_sum, dt, servo.gain_factor,
                                                servo.max_strain_rate * radius);
      lateral.radius_rate = -v_in;
      break;
    }
    case DriveMode::strain_rate:
      lateral.radius_rate = -radial.strain_rate * radius;  // eps_r = -dR/R, compression positive
      break;
    case DriveMode::constant_volume: {
      // Radius that keeps pi R^2 H = V0 after this step's platen motion.
      const double next_height = height - (bottom.normal_velocity + top.normal_velocity) * dt;
      const double next_radius = std::sqrt(reference_volume / (M_PI * next_height));
      lateral.radius_rate = (next_radius - radius) / dt;
      break;
    }
  }
}

}  // namespace grainlab
