// Kernel file (util/foreach_simd_level.hpp): included inside the AVX2 level's namespace only.
// Four particles' 3-vectors in three 4-wide registers (AVX2 holds four doubles), one per
// component, moved in from arrays of Vec3 and back: the 4-lane form of geometry/vec3x8-inl.hpp.
// A record's x and y travel as one 128-bit half, its z alone (GROMACS's AVX_256
// gatherLoadTranspose for three components): no masked access (slow on AMD Zen before Zen 4
// for stores) and no read past a record.
//
// Data movement only, and the minimum image lane by lane as selects: the same values as the
// scalar paths.
#if GRAINLAB_SIMD_LEVEL != 1
#error "geometry/vec3x4-inl.hpp is the AVX2 level's"
#endif

namespace simd {

// The lane vocabulary both SIMD levels share (geometry/vec3x8-inl.hpp has the 8-lane one), so
// that a kernel is written once for either width: one rounding per operation, no fused
// multiply-add, the scalar code's order.
using Lanes = __m256d;
inline constexpr int kLanes = 4;
[[gnu::always_inline]] inline Lanes load(const double* aligned) { return _mm256_load_pd(aligned); }
[[gnu::always_inline]] inline Lanes load_unaligned(const double* p) { return _mm256_loadu_pd(p); }
[[gnu::always_inline]] inline void store(double* aligned, Lanes v) { _mm256_store_pd(aligned, v); }
[[gnu::always_inline]] inline Lanes broadcast(double v) { return _mm256_set1_pd(v); }
[[gnu::always_inline]] inline Lanes add(Lanes a, Lanes b) { return _mm256_add_pd(a, b); }
[[gnu::always_inline]] inline Lanes sub(Lanes a, Lanes b) { return _mm256_sub_pd(a, b); }
[[gnu::always_inline]] inline Lanes mul(Lanes a, Lanes b) { return _mm256_mul_pd(a, b); }
[[gnu::always_inline]] inline Lanes div(Lanes a, Lanes b) { return _mm256_div_pd(a, b); }
// Bit q set where lane q compares true (ordered: false for NaN).
[[gnu::always_inline]] inline unsigned less_bits(Lanes a, Lanes b) {
  return static_cast<unsigned>(_mm256_movemask_pd(_mm256_cmp_pd(a, b, _CMP_LT_OQ)));
}
[[gnu::always_inline]] inline unsigned greater_bits(Lanes a, Lanes b) {
  return static_cast<unsigned>(_mm256_movemask_pd(_mm256_cmp_pd(a, b, _CMP_GT_OQ)));
}
[[gnu::always_inline]] inline unsigned greater_equal_bits(Lanes a, Lanes b) {
  return static_cast<unsigned>(_mm256_movemask_pd(_mm256_cmp_pd(a, b, _CMP_GE_OQ)));
}
// The integrator's branch-free sign (sign(0) = 0, NaN: +-1), the same bits lane by lane.
[[gnu::always_inline]] inline Lanes sign(Lanes x) {
  const __m256d nonzero = _mm256_cmp_pd(x, _mm256_setzero_pd(), _CMP_NEQ_UQ);
  return _mm256_or_pd(_mm256_and_pd(x, _mm256_set1_pd(-0.0)), _mm256_and_pd(nonzero, _mm256_set1_pd(1.0)));
}

// x, y, z of four records, lane q from record q.
struct Components {
  __m256d x, y, z;
};

[[gnu::always_inline]] inline __m256d xy_of_two(const Vec3& low, const Vec3& high) {
  return _mm256_insertf128_pd(_mm256_castpd128_pd256(_mm_loadu_pd(&low.x)), _mm_loadu_pd(&high.x), 1);
}

// The three components of records base[index[0..3]].
[[gnu::always_inline]] inline Components load_transpose(const Vec3* base, const std::uint32_t* index) {
  const Vec3 &r0 = base[index[0]], &r1 = base[index[1]], &r2 = base[index[2]], &r3 = base[index[3]];
  const __m256d a0 = xy_of_two(r0, r2), a1 = xy_of_two(r1, r3);  // [x0 y0 | x2 y2], [x1 y1 | x3 y3]
  return {_mm256_unpacklo_pd(a0, a1), _mm256_unpackhi_pd(a0, a1), _mm256_setr_pd(r0.z, r1.z, r2.z, r3.z)};
}

// The components of four consecutive records base[0..3].
[[gnu::always_inline]] inline Components load_consecutive(const Vec3* base) {
  const __m256d a0 = xy_of_two(base[0], base[2]), a1 = xy_of_two(base[1], base[3]);
  return {_mm256_unpacklo_pd(a0, a1), _mm256_unpackhi_pd(a0, a1), _mm256_setr_pd(base[0].z, base[1].z, base[2].z, base[3].z)};
}

// base[0..3] = the records of c (the inverse of load_consecutive).
[[gnu::always_inline]] inline void store_consecutive(const Components& c, Vec3* base) {
  const __m256d even = _mm256_unpacklo_pd(c.x, c.y), odd = _mm256_unpackhi_pd(c.x, c.y);  // [x0 y0 | x2 y2], [x1 y1 | x3 y3]
  _mm_storeu_pd(&base[0].x, _mm256_castpd256_pd128(even));
  _mm_storeu_pd(&base[2].x, _mm256_extractf128_pd(even, 1));
  _mm_storeu_pd(&base[1].x, _mm256_castpd256_pd128(odd));
  _mm_storeu_pd(&base[3].x, _mm256_extractf128_pd(odd, 1));
  alignas(32) double z[4];
  _mm256_store_pd(z, c.z);
  base[0].z = z[0], base[1].z = z[1], base[2].z = z[2], base[3].z = z[3];
}

// PeriodicBox::minimum_image lane by lane, as selects (the same comparisons and operations).
[[gnu::always_inline]] inline Components minimum_image(const PeriodicBox& box, Components d) {
  __m256d* component[3] = {&d.x, &d.y, &d.z};
  for (int a = 0; a < 3; ++a) {
    if (!box.periodic[a]) continue;
    const double length_a = box.hi[a] - box.lo[a];
    const __m256d length = _mm256_set1_pd(length_a);
    __m256d& c = *component[a];
    const __m256d above = _mm256_cmp_pd(c, _mm256_set1_pd(0.5 * length_a), _CMP_GT_OQ);
    const __m256d below = _mm256_cmp_pd(c, _mm256_set1_pd(-0.5 * length_a), _CMP_LT_OQ);
    c = _mm256_blendv_pd(c, _mm256_sub_pd(c, length), above);
    c = _mm256_blendv_pd(c, _mm256_add_pd(c, length), below);
  }
  return d;
}

}  // namespace simd
