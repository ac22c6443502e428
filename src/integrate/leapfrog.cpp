#include "integrate/leapfrog.hpp"

#include "util/parallel.hpp"

namespace grainlab {

namespace {
inline double sign(double x) { return x > 0.0 ? 1.0 : (x < 0.0 ? -1.0 : 0.0); }

// Cundall's local damping on one component: -alpha |F| sign(v), with v the on-step velocity
// predicted from the half-step one.
inline double damp(double acceleration, double half_step_velocity, double dt, double alpha) {
  return acceleration * (1.0 - alpha * sign(acceleration * (half_step_velocity + 0.5 * dt * acceleration)));
}
}  // namespace

void integrate_leapfrog(Particles& p, double dt, double alpha, const Vec3& gravity) {
  integrate_leapfrog(p, dt, alpha, gravity, nullptr);
}

void integrate_leapfrog(Particles& p, double dt, double alpha, const Vec3& gravity, const PeriodicBox* box) {
  const std::size_t n = p.size();
  for_each_index(n, [&](std::size_t i) {
    const double inv_mass = 1.0 / p.mass[i];
    const double inv_inertia = 1.0 / p.inertia[i];
    const std::uint8_t blocked = p.blocked[i];
    Vec3& v = p.velocity[i];
    Vec3& w = p.angular_velocity[i];
    for (int k = 0; k < 3; ++k) {
      if (!(blocked & (kBlockX << k))) {
        const double a = damp(p.force[i][k] * inv_mass, v[k], dt, alpha) + gravity[k];
        v[k] += dt * a;
      }
      if (!(blocked & (kBlockSpinX << k))) {
        const double alpha_k = damp(p.torque[i][k] * inv_inertia, w[k], dt, alpha);
        w[k] += dt * alpha_k;
      }
    }
    p.position[i] += dt * v;
    if (box) p.position[i] = box->wrap(p.position[i]);
  });
}

}  // namespace grainlab
