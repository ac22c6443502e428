// Kernel file (util/foreach_simd_level.hpp), one copy per SIMD level: the leapfrog update of
// integrate/leapfrog.cpp, eight particles at a time at the AVX-512 level, four at the AVX2
// level, one by one otherwise. Each particle's update is its own: the same bits in any grouping.
#include "geometry/lanes-inl.hpp"

#if GRAINLAB_SIMD_LEVEL >= 1
// damp() on lanes: the same operations and roundings.
[[gnu::always_inline]] inline simd::Lanes damp_lanes(simd::Lanes acceleration, simd::Lanes half_step_velocity, double dt,
                                                      double alpha) {
  using namespace simd;
  const Lanes on_step = add(half_step_velocity, mul(broadcast(0.5 * dt), acceleration));
  return mul(acceleration, sub(broadcast(1.0), mul(broadcast(alpha), sign(mul(acceleration, on_step)))));
}
#endif

// How far ahead the integration asks for the records it will write, with more than one thread.
constexpr std::size_t kWriteAhead = 256;  // particles (32 groups of eight)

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
  // Particles [8 g, 8 g + 8): eight at a time where none has a blocked degree of freedom and
  // none leaves the cell (the wrap's rare case); otherwise, and for the last few, one by one.
  // With more than one thread, the records a group will write are asked for ahead, for writing:
  // some of them were read by the neighbouring thread's pair pass (its partners in this thread's
  // particles), and a line held by another core must be taken back from it before it can be
  // written. Asked for early and for writing, several such transfers are under way at once
  // (docs/performance.md, round nine). On one thread the lines are this core's already.
  const bool parallel = n >= kParallelThreshold && team_size(threads) > 1;
  auto update_group = [=](std::size_t group) {
    const std::size_t i = 8 * group;
    bool moved = false;
#if GRAINLAB_SIMD_LEVEL >= 1
    if (i + 8 <= n) {
      if (parallel && i + kWriteAhead + 8 <= n)
        for (int line = 0; line < 3; ++line) {  // eight records: three cache lines of each array
          __builtin_prefetch(&velocity[i + kWriteAhead].x + 8 * line, 1);
          __builtin_prefetch(&spin[i + kWriteAhead].x + 8 * line, 1);
          __builtin_prefetch(&position[i + kWriteAhead].x + 8 * line, 1);
        }
      // kLanes particles at a time (the group once at AVX-512, in two halves at AVX2), each
      // lane as update(): where no particle of the lanes has a blocked degree of freedom and
      // none leaves the cell; otherwise those particles one by one.
      using namespace simd;
      const Lanes dt_lanes = broadcast(dt), one = broadcast(1.0);
      for (std::size_t h = i; h < i + 8; h += kLanes) {
        std::uint64_t blocked_lanes = 0;
        std::memcpy(&blocked_lanes, blocked_dofs + h, kLanes);
        unsigned outside = 1;
        if (blocked_lanes == 0) {
          const Lanes inv_mass = div(one, load_unaligned(mass + h));
          const Lanes inv_inertia = div(one, load_unaligned(inertia + h));
          Components v = load_consecutive(velocity + h), w = load_consecutive(spin + h);
          const Components f = load_consecutive(force + h), t = load_consecutive(torque + h);
          Lanes* const vk[3] = {&v.x, &v.y, &v.z};
          Lanes* const wk[3] = {&w.x, &w.y, &w.z};
          const Lanes fk[3] = {f.x, f.y, f.z}, tk[3] = {t.x, t.y, t.z};
          for (int k = 0; k < 3; ++k) {
            const Lanes a = damp_lanes(mul(fk[k], inv_mass), *vk[k], dt, alpha);
            *vk[k] = add(*vk[k], mul(dt_lanes, add(a, broadcast(g[k]))));
            *wk[k] = add(*wk[k], mul(dt_lanes, damp_lanes(mul(tk[k], inv_inertia), *wk[k], dt, alpha)));
          }
          Components x = load_consecutive(position + h);
          if constexpr (Affine) x = affine_image(cell, x, stretch);
          x = {add(x.x, mul(v.x, dt_lanes)), add(x.y, mul(v.y, dt_lanes)), add(x.z, mul(v.z, dt_lanes))};
          outside = 0;
          if (wrap) {
            const Lanes xk[3] = {x.x, x.y, x.z};
            for (int k = 0; k < 3; ++k)
              if (cell.periodic[k])
                outside |= greater_equal_bits(xk[k], broadcast(cell.hi[k])) | less_bits(xk[k], broadcast(cell.lo[k]));
          }
          if (outside == 0) {
            store_consecutive(v, velocity + h);
            store_consecutive(w, spin + h);
            store_consecutive(x, position + h);
            if constexpr (Check) {
              Components r = load_consecutive(reference + h);
              if constexpr (Affine) r = affine_image(cell, r, reference_stretch);
              Components d = difference(x, r);
              if (wrap) d = minimum_image(cell, d);
              moved = greater_bits(norm2(d), broadcast(limit2)) != 0 || moved;
            }
          }
        }
        if (outside != 0)
          for (std::size_t q = h; q < h + kLanes; ++q) moved = update(q) || moved;
      }
      return moved;
    }
#endif
    for (std::size_t q = i; q < std::min(n, i + 8); ++q) moved = update(q) || moved;
    return moved;
  };
  const std::size_t groups = (n + 7) / 8;
  bool moved = false;
  if (parallel) {
    // Contiguous ranges, as for_each_index (util/parallel.hpp).
#pragma omp parallel for schedule(static) reduction(|| : moved) num_threads(team_size(threads))
    for (std::size_t group = 0; group < groups; ++group) moved = update_group(group) || moved;
  } else {
    for (std::size_t group = 0; group < groups; ++group) moved = update_group(group) || moved;
  }
  return moved;
}
