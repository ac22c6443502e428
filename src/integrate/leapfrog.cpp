#include "integrate/leapfrog.hpp"

#include <algorithm>
#include <bit>
#include <cstdint>
#include <cstring>
#include <utility>

#include "geometry/periodic_box.hpp"
#include "util/parallel.hpp"

namespace grainlab {

namespace {
// Branch-free sign (sign(0) = 0), on the bits: in a jammed packing the velocities oscillate
// about zero, so the sign is random and a branch on it (which GCC emits even for
// (x > 0) - (x < 0)) mispredicts about half the time.
[[gnu::always_inline]] inline double sign(double x) {
  const std::uint64_t bits = std::bit_cast<std::uint64_t>(x);
  const std::uint64_t nonzero = static_cast<std::uint64_t>((bits << 1) != 0);  // not +-0
  return std::bit_cast<double>((bits & 0x8000000000000000ull) | (-nonzero & 0x3FF0000000000000ull));
}

// Cundall's local damping on one component: -alpha |F| sign(v), with v the on-step velocity
// predicted from the half-step one.
[[gnu::always_inline]] inline double damp(double acceleration, double half_step_velocity, double dt, double alpha) {
  return acceleration * (1.0 - alpha * sign(acceleration * (half_step_velocity + 0.5 * dt * acceleration)));
}

}  // namespace

void integrate_leapfrog(Particles& p, double dt, double alpha, const Vec3& gravity, int threads) {
  integrate_leapfrog(p, dt, alpha, gravity, nullptr, threads);
}

}  // namespace grainlab

// The update of every particle, one copy per SIMD level (integrate/leapfrog-inl.hpp).
#define GRAINLAB_SIMD_KERNELS "integrate/leapfrog-inl.hpp"
#include "util/foreach_simd_level.hpp"

namespace grainlab {

namespace {
// leapfrog<Check, Affine>(args...) at the active SIMD level.
template <bool Check, bool Affine = false, class... Args>
bool leapfrog_at_level(Args&&... args) {
  GRAINLAB_SIMD_DISPATCH(leapfrog<Check, Affine>(std::forward<Args>(args)...));
}
}  // namespace

void integrate_leapfrog(Particles& p, double dt, double alpha, const Vec3& gravity, const PeriodicBox* box,
                        int threads) {
  leapfrog_at_level<false>(p, dt, alpha, gravity, box, nullptr, 0.0, threads);
}

bool integrate_leapfrog(Particles& p, double dt, double alpha, const Vec3& gravity, const PeriodicBox* box,
                        const std::vector<Vec3>& reference, double max_displacement, int threads) {
  if (reference.size() != p.size()) {
    leapfrog_at_level<false>(p, dt, alpha, gravity, box, nullptr, 0.0, threads);
    return true;
  }
  return leapfrog_at_level<true>(p, dt, alpha, gravity, box, reference.data(), max_displacement * max_displacement, threads);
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
    leapfrog_at_level<false, true>(p, dt, alpha, gravity, &next, nullptr, 0.0, threads, stretch, reference_stretch);
    return true;
  }
  return leapfrog_at_level<true, true>(p, dt, alpha, gravity, &next, reference.data(), max_displacement * max_displacement,
                              threads, stretch, reference_stretch);
}

}  // namespace grainlab
