#include "integrate/leapfrog.hpp"

#include <bit>
#include <cstdint>

#include "util/parallel.hpp"

namespace grainlab {

namespace {
// Branch-free sign (sign(0) = 0), on the bits: in a jammed packing the velocities oscillate
// about zero, so the sign is random and a branch on it (which GCC emits even for
// (x > 0) - (x < 0)) mispredicts about half the time.
inline double sign(double x) {
  const std::uint64_t bits = std::bit_cast<std::uint64_t>(x);
  const std::uint64_t nonzero = static_cast<std::uint64_t>((bits << 1) != 0);  // not +-0
  return std::bit_cast<double>((bits & 0x8000000000000000ull) | (-nonzero & 0x3FF0000000000000ull));
}

// Cundall's local damping on one component: -alpha |F| sign(v), with v the on-step velocity
// predicted from the half-step one.
inline double damp(double acceleration, double half_step_velocity, double dt, double alpha) {
  return acceleration * (1.0 - alpha * sign(acceleration * (half_step_velocity + 0.5 * dt * acceleration)));
}
}  // namespace

void integrate_leapfrog(Particles& p, double dt, double alpha, const Vec3& gravity, int threads) {
  integrate_leapfrog(p, dt, alpha, gravity, nullptr, threads);
}

namespace {
// The update of every particle; with Check, also whether some particle now lies more than
// sqrt(limit2) from `reference` (an OR over particles: the same answer for any thread count).
// With Affine (a deforming cell, docs/physics.md §13.1) the position is first carried with the
// homogeneous flow, x <- lo + (x - lo) stretch, and the reference with the flow since the build,
// lo + (reference - lo) reference_stretch; `box` is then the cell after this step.
template <bool Check, bool Affine = false>
bool leapfrog(Particles& p, double dt, double alpha, const Vec3& gravity, const PeriodicBox* box, const Vec3* reference,
              double limit2, int threads, Vec3 stretch = {}, Vec3 reference_stretch = {}) {
  const std::size_t n = p.size();
  // Raw pointers captured by value: the loop body then keeps them in registers instead of
  // reloading every std::vector's data pointer after each store.
  Vec3* __restrict position = p.position.data();
  Vec3* __restrict velocity = p.velocity.data();
  Vec3* __restrict spin = p.angular_velocity.data();
  const Vec3* __restrict force = p.force.data();
  const Vec3* __restrict torque = p.torque.data();
  const double* __restrict mass = p.mass.data();
  const double* __restrict inertia = p.inertia.data();
  const std::uint8_t* __restrict blocked_dofs = p.blocked.data();
  const Vec3 g = gravity;
  const bool wrap = box != nullptr;
  const PeriodicBox cell = box ? *box : PeriodicBox{};
  auto update = [=](std::size_t i) {
    const double inv_mass = 1.0 / mass[i];
    const double inv_inertia = 1.0 / inertia[i];
    const std::uint8_t blocked = blocked_dofs[i];
    Vec3 v = velocity[i];
    Vec3 w = spin[i];
    const Vec3 f = force[i], t = torque[i];
    if (blocked == 0) {  // the common case, without a test per component
      v.x += dt * (damp(f.x * inv_mass, v.x, dt, alpha) + g.x);
      v.y += dt * (damp(f.y * inv_mass, v.y, dt, alpha) + g.y);
      v.z += dt * (damp(f.z * inv_mass, v.z, dt, alpha) + g.z);
      w.x += dt * damp(t.x * inv_inertia, w.x, dt, alpha);
      w.y += dt * damp(t.y * inv_inertia, w.y, dt, alpha);
      w.z += dt * damp(t.z * inv_inertia, w.z, dt, alpha);
    } else {
      for (int k = 0; k < 3; ++k) {
        if (!(blocked & (kBlockX << k))) v[k] += dt * (damp(f[k] * inv_mass, v[k], dt, alpha) + g[k]);
        if (!(blocked & (kBlockSpinX << k))) w[k] += dt * damp(t[k] * inv_inertia, w[k], dt, alpha);
      }
    }
    velocity[i] = v;
    spin[i] = w;
    const Vec3 x = (Affine ? cell.affine_image(position[i], stretch) : position[i]) + dt * v;
    position[i] = wrap ? cell.wrap(x) : x;
    if constexpr (Check) {
      const Vec3 d = position[i] - (Affine ? cell.affine_image(reference[i], reference_stretch) : reference[i]);
      return norm2(wrap ? cell.minimum_image(d) : d) > limit2;
    }
    return false;
  };
  bool moved = false;
  if (n >= kParallelThreshold) {
    // Contiguous ranges, as for_each_index (util/parallel.hpp).
#pragma omp parallel for schedule(static) reduction(|| : moved) num_threads(team_size(threads))
    for (std::size_t i = 0; i < n; ++i) moved = update(i) || moved;
  } else {
    for (std::size_t i = 0; i < n; ++i) moved = update(i) || moved;
  }
  return moved;
}
}  // namespace

void integrate_leapfrog(Particles& p, double dt, double alpha, const Vec3& gravity, const PeriodicBox* box,
                        int threads) {
  leapfrog<false>(p, dt, alpha, gravity, box, nullptr, 0.0, threads);
}

bool integrate_leapfrog(Particles& p, double dt, double alpha, const Vec3& gravity, const PeriodicBox* box,
                        const std::vector<Vec3>& reference, double max_displacement, int threads) {
  if (reference.size() != p.size()) {
    leapfrog<false>(p, dt, alpha, gravity, box, nullptr, 0.0, threads);
    return true;
  }
  return leapfrog<true>(p, dt, alpha, gravity, box, reference.data(), max_displacement * max_displacement, threads);
}

bool integrate_leapfrog_in_deforming_cell(Particles& p, double dt, double alpha, const Vec3& gravity,
                                          const PeriodicBox& box, const std::vector<Vec3>& reference,
                                          const Vec3& reference_length, double max_displacement, int threads) {
  const PeriodicBox next = box.deformed(dt);
  const Vec3 stretch = box.step_stretch(dt);
  const Vec3 next_length = next.length();
  const Vec3 reference_stretch{next_length.x / reference_length.x, next_length.y / reference_length.y,
                               next_length.z / reference_length.z};
  if (reference.size() != p.size() || !(max_displacement > 0.0)) {
    leapfrog<false, true>(p, dt, alpha, gravity, &next, nullptr, 0.0, threads, stretch, reference_stretch);
    return true;
  }
  return leapfrog<true, true>(p, dt, alpha, gravity, &next, reference.data(), max_displacement * max_displacement,
                              threads, stretch, reference_stretch);
}

}  // namespace grainlab
