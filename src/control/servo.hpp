#pragma once
// PFC-style wall servo (docs/physics.md §4.1; PFC `wall servo`): the wall moves towards the
// specimen with v = G (F_target - F_measured), G = alpha / (K_c dt), K_c = sum of the normal
// tangent stiffnesses of the wall's contacts, |v| <= v_max. With alpha < 1 the servo closes a
// fraction alpha of the force error per step; with no contacts the wall approaches at v_max.
#include <algorithm>
#include <cmath>

namespace grainlab {

struct ServoSettings {
  // alpha (PFC default 0.8; docs/physics.md §12.5 advises <= 0.8, lower for alpha_damp = 0.1)
  double gain_factor = 0.5;
  double max_strain_rate = 5.0;  // 1/s: v_max = max_strain_rate * (specimen height or radius)
};

// Velocity towards the specimen (m/s, positive = inward).
inline double servo_inward_velocity(double target_force, double measured_force, double contact_stiffness, double dt,
                                    double gain_factor, double max_velocity) {
  const double error = target_force - measured_force;  // > 0: push harder, move in
  if (!(contact_stiffness > 0.0)) return error > 0 ? max_velocity : (error < 0 ? -max_velocity : 0.0);
  const double v = gain_factor * error / (contact_stiffness * dt);
  return std::clamp(v, -max_velocity, max_velocity);
}

}  // namespace grainlab
