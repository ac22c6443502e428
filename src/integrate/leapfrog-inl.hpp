// Kernel file (util/foreach_simd_level.hpp), one copy per SIMD level: the leapfrog update of
// integrate/leapfrog.cpp, eight particles at a time at the AVX-512 level, four at the AVX2
// level, one by one otherwise. Each particle's update is its own: the same bits in any grouping.
#if GRAINLAB_SIMD_LEVEL == 2
#include "geometry/vec3x8-inl.hpp"
#elif GRAINLAB_SIMD_LEVEL == 1
#include "geometry/vec3x4-inl.hpp"
#endif

#if GRAINLAB_SIMD_LEVEL == 2
// sign and damp of eight lanes, the same bit operations and roundings as above.
inline __m512d sign8(__m512d x) {
  const __mmask8 nonzero = _mm512_cmp_pd_mask(x, _mm512_setzero_pd(), _CMP_NEQ_UQ);  // not +-0 (NaN: nonzero)
  const __m512i sign_bit = _mm512_and_si512(_mm512_castpd_si512(x), _mm512_set1_epi64(static_cast<long long>(0x8000000000000000ull)));
  const __m512i one = _mm512_maskz_mov_epi64(nonzero, _mm512_set1_epi64(0x3FF0000000000000ll));
  return _mm512_castsi512_pd(_mm512_or_si512(sign_bit, one));
}
inline __m512d damp8(__m512d acceleration, __m512d half_step_velocity, double dt, double alpha) {
  const __m512d on_step = _mm512_add_pd(half_step_velocity, _mm512_mul_pd(_mm512_set1_pd(0.5 * dt), acceleration));
  const __m512d factor = _mm512_sub_pd(_mm512_set1_pd(1.0),
                                       _mm512_mul_pd(_mm512_set1_pd(alpha), sign8(_mm512_mul_pd(acceleration, on_step))));
  return _mm512_mul_pd(acceleration, factor);
}
// lo + (x - lo) stretch (PeriodicBox::affine_image), lane by lane.
inline simd::Components8 affine_image8(const PeriodicBox& cell, const simd::Components8& x, const Vec3& stretch) {
  auto axis = [](__m512d c, double lo, double s) {
    return _mm512_add_pd(_mm512_set1_pd(lo), _mm512_mul_pd(_mm512_sub_pd(c, _mm512_set1_pd(lo)), _mm512_set1_pd(s)));
  };
  return {axis(x.x, cell.lo.x, stretch.x), axis(x.y, cell.lo.y, stretch.y), axis(x.z, cell.lo.z, stretch.z)};
}
#endif

#if GRAINLAB_SIMD_LEVEL == 1
// sign and damp of four lanes, the same bit operations and roundings as sign() and damp().
[[gnu::always_inline]] inline __m256d sign4(__m256d x) {
  const __m256d nonzero = _mm256_cmp_pd(x, _mm256_setzero_pd(), _CMP_NEQ_UQ);  // not +-0 (NaN: nonzero)
  return _mm256_or_pd(_mm256_and_pd(x, _mm256_set1_pd(-0.0)), _mm256_and_pd(nonzero, _mm256_set1_pd(1.0)));
}
[[gnu::always_inline]] inline __m256d damp4(__m256d acceleration, __m256d half_step_velocity, double dt, double alpha) {
  const __m256d on_step = _mm256_add_pd(half_step_velocity, _mm256_mul_pd(_mm256_set1_pd(0.5 * dt), acceleration));
  const __m256d factor = _mm256_sub_pd(_mm256_set1_pd(1.0),
                                       _mm256_mul_pd(_mm256_set1_pd(alpha), sign4(_mm256_mul_pd(acceleration, on_step))));
  return _mm256_mul_pd(acceleration, factor);
}
// lo + (x - lo) stretch (PeriodicBox::affine_image), lane by lane.
[[gnu::always_inline]] inline simd::Components4 affine_image4(const PeriodicBox& cell, const simd::Components4& x,
                                                              const Vec3& stretch) {
  auto axis = [](__m256d c, double lo, double s) {
    return _mm256_add_pd(_mm256_set1_pd(lo), _mm256_mul_pd(_mm256_sub_pd(c, _mm256_set1_pd(lo)), _mm256_set1_pd(s)));
  };
  return {axis(x.x, cell.lo.x, stretch.x), axis(x.y, cell.lo.y, stretch.y), axis(x.z, cell.lo.z, stretch.z)};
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
#if GRAINLAB_SIMD_LEVEL == 2
    std::uint64_t blocked8 = 1;
    if (i + 8 <= n) std::memcpy(&blocked8, blocked_dofs + i, 8);
    if (blocked8 == 0) {
      if (parallel && i + kWriteAhead + 8 <= n)
        for (int line = 0; line < 3; ++line) {  // eight records: three cache lines of each array
          __builtin_prefetch(&velocity[i + kWriteAhead].x + 8 * line, 1);
          __builtin_prefetch(&spin[i + kWriteAhead].x + 8 * line, 1);
          __builtin_prefetch(&position[i + kWriteAhead].x + 8 * line, 1);
        }
      const __m512d dt8 = _mm512_set1_pd(dt), one = _mm512_set1_pd(1.0);
      const __m512d inv_mass = _mm512_div_pd(one, _mm512_loadu_pd(mass + i));
      const __m512d inv_inertia = _mm512_div_pd(one, _mm512_loadu_pd(inertia + i));
      simd::Components8 v = simd::load_consecutive(velocity + i), w = simd::load_consecutive(spin + i);
      const simd::Components8 f = simd::load_consecutive(force + i), t = simd::load_consecutive(torque + i);
      __m512d* const vk[3] = {&v.x, &v.y, &v.z};
      __m512d* const wk[3] = {&w.x, &w.y, &w.z};
      const __m512d fk[3] = {f.x, f.y, f.z}, tk[3] = {t.x, t.y, t.z};
      for (int k = 0; k < 3; ++k) {
        const __m512d a = damp8(_mm512_mul_pd(fk[k], inv_mass), *vk[k], dt, alpha);
        *vk[k] = _mm512_add_pd(*vk[k], _mm512_mul_pd(dt8, _mm512_add_pd(a, _mm512_set1_pd(g[k]))));
        *wk[k] = _mm512_add_pd(*wk[k], _mm512_mul_pd(dt8, damp8(_mm512_mul_pd(tk[k], inv_inertia), *wk[k], dt, alpha)));
      }
      simd::Components8 x = simd::load_consecutive(position + i);
      if constexpr (Affine) x = affine_image8(cell, x, stretch);
      x = {_mm512_add_pd(x.x, _mm512_mul_pd(v.x, dt8)), _mm512_add_pd(x.y, _mm512_mul_pd(v.y, dt8)),
           _mm512_add_pd(x.z, _mm512_mul_pd(v.z, dt8))};
      __mmask8 outside = 0;
      if (wrap) {
        const __m512d xk[3] = {x.x, x.y, x.z};
        for (int k = 0; k < 3; ++k)
          if (cell.periodic[k])
            outside |= _mm512_cmp_pd_mask(xk[k], _mm512_set1_pd(cell.hi[k]), _CMP_GE_OQ) |
                        _mm512_cmp_pd_mask(xk[k], _mm512_set1_pd(cell.lo[k]), _CMP_LT_OQ);
      }
      if (outside == 0) {
        simd::store_consecutive(v, velocity + i);
        simd::store_consecutive(w, spin + i);
        simd::store_consecutive(x, position + i);
        if constexpr (Check) {
          simd::Components8 r = simd::load_consecutive(reference + i);
          if constexpr (Affine) r = affine_image8(cell, r, reference_stretch);
          simd::Components8 d{_mm512_sub_pd(x.x, r.x), _mm512_sub_pd(x.y, r.y), _mm512_sub_pd(x.z, r.z)};
          if (wrap) d = simd::minimum_image(cell, d);
          const __m512d d2 = _mm512_add_pd(_mm512_add_pd(_mm512_mul_pd(d.x, d.x), _mm512_mul_pd(d.y, d.y)),
                                           _mm512_mul_pd(d.z, d.z));
          moved = _mm512_cmp_pd_mask(d2, _mm512_set1_pd(limit2), _CMP_GT_OQ) != 0;
        }
        return moved;
      }
    }
#elif GRAINLAB_SIMD_LEVEL == 1
    // Two halves of four lanes, each as the eight-lane form: the update where no particle of
    // the half has a blocked degree of freedom or leaves the cell, else one by one.
    if (i + 8 <= n) {
      const __m256d dt4 = _mm256_set1_pd(dt), one = _mm256_set1_pd(1.0);
      for (std::size_t h = i; h < i + 8; h += 4) {
        std::uint32_t blocked4 = 1;
        std::memcpy(&blocked4, blocked_dofs + h, 4);
        bool done = false;
        if (blocked4 == 0) {
          const __m256d inv_mass = _mm256_div_pd(one, _mm256_loadu_pd(mass + h));
          const __m256d inv_inertia = _mm256_div_pd(one, _mm256_loadu_pd(inertia + h));
          simd::Components4 v = simd::load_consecutive(velocity + h), w = simd::load_consecutive(spin + h);
          const simd::Components4 f = simd::load_consecutive(force + h), t = simd::load_consecutive(torque + h);
          __m256d* const vk[3] = {&v.x, &v.y, &v.z};
          __m256d* const wk[3] = {&w.x, &w.y, &w.z};
          const __m256d fk[3] = {f.x, f.y, f.z}, tk[3] = {t.x, t.y, t.z};
          for (int k = 0; k < 3; ++k) {
            const __m256d a = damp4(_mm256_mul_pd(fk[k], inv_mass), *vk[k], dt, alpha);
            *vk[k] = _mm256_add_pd(*vk[k], _mm256_mul_pd(dt4, _mm256_add_pd(a, _mm256_set1_pd(g[k]))));
            *wk[k] = _mm256_add_pd(*wk[k], _mm256_mul_pd(dt4, damp4(_mm256_mul_pd(tk[k], inv_inertia), *wk[k], dt, alpha)));
          }
          simd::Components4 x = simd::load_consecutive(position + h);
          if constexpr (Affine) x = affine_image4(cell, x, stretch);
          x = {_mm256_add_pd(x.x, _mm256_mul_pd(v.x, dt4)), _mm256_add_pd(x.y, _mm256_mul_pd(v.y, dt4)),
               _mm256_add_pd(x.z, _mm256_mul_pd(v.z, dt4))};
          int outside = 0;
          if (wrap) {
            const __m256d xk[3] = {x.x, x.y, x.z};
            for (int k = 0; k < 3; ++k)
              if (cell.periodic[k])
                outside |= _mm256_movemask_pd(_mm256_cmp_pd(xk[k], _mm256_set1_pd(cell.hi[k]), _CMP_GE_OQ)) |
                           _mm256_movemask_pd(_mm256_cmp_pd(xk[k], _mm256_set1_pd(cell.lo[k]), _CMP_LT_OQ));
          }
          if (outside == 0) {
            simd::store_consecutive(v, velocity + h);
            simd::store_consecutive(w, spin + h);
            simd::store_consecutive(x, position + h);
            if constexpr (Check) {
              simd::Components4 r = simd::load_consecutive(reference + h);
              if constexpr (Affine) r = affine_image4(cell, r, reference_stretch);
              simd::Components4 d{_mm256_sub_pd(x.x, r.x), _mm256_sub_pd(x.y, r.y), _mm256_sub_pd(x.z, r.z)};
              if (wrap) d = simd::minimum_image(cell, d);
              const __m256d d2 = _mm256_add_pd(_mm256_add_pd(_mm256_mul_pd(d.x, d.x), _mm256_mul_pd(d.y, d.y)),
                                               _mm256_mul_pd(d.z, d.z));
              moved = _mm256_movemask_pd(_mm256_cmp_pd(d2, _mm256_set1_pd(limit2), _CMP_GT_OQ)) != 0 || moved;
            }
            done = true;
          }
        }
        if (!done)
          for (std::size_t q = h; q < h + 4; ++q) moved = update(q) || moved;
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
