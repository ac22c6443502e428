#include "lab/periodic/cell_drive.hpp"

#include <cmath>

namespace grainlab {

void apply_cell_drive(Simulation& sim, const DirectionDrive& axial, const DirectionDrive& lateral,
                      const CellStress& measured, const ServoSettings& servo, double reference_volume) {
  PeriodicBox& cell = *sim.settings.periodic;
  const double dt = sim.settings.time_step;
  Vec3& gradient = cell.velocity_gradient;  // L_kk = -eps_dot_k (extension positive)
  auto drive_axis = [&](int k, const DirectionDrive& d) {
    if (d.mode == DriveMode::stress)
      gradient[k] = -servo_strain_rate(d.target_stress, measured.stress(k, k), measured.affine_stiffness[k], dt, servo);
    else
      gradient[k] = -d.strain_rate;
  };
  drive_axis(2, axial);
  if (lateral.mode == DriveMode::constant_volume) {
    // Equal lateral stretch s with Lx s Ly s Lz (1 + dt L_zz) = V0: the volume stays V0 to
    // round-off at every step, without drift (docs/physics.md §13.3).
    const Vec3 length = cell.length();
    const double s = std::sqrt(reference_volume / (length.x * length.y * length.z * (1.0 + dt * gradient.z)));
    gradient.x = gradient.y = (s - 1.0) / dt;
  } else {
    drive_axis(0, lateral);
    drive_axis(1, lateral);
  }
}

}  // namespace grainlab
