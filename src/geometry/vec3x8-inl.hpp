// Kernel file (util/foreach_simd_level.hpp): included inside the AVX-512 level's namespace only.
// Eight particles' 3-vectors in three 8-wide registers, one per component: moved in from arrays
// of Vec3 (24 bytes apart) and back, and the periodic cell's minimum image on them. The pair loop
// (contact/pair_batch-inl.hpp) gathers its partners' records and scatters their forces this way,
// and the integrator (integrate/leapfrog-inl.hpp) updates eight consecutive particles at once.
// Each record is read or updated with one masked 256-bit access and the eight are transposed
// with shuffles, in place of 24 scalar loads or read-modify-write triples: the scheme of
// GROMACS's SIMD layer (gatherLoadTranspose / transposeScatterIncr).
//
// The arithmetic is the scalar code's, lane by lane (one rounding per operation, no fused
// multiply-add): results are bit-identical to the scalar paths, which remain for the
// remainders and for the other levels.
#if GRAINLAB_SIMD_LEVEL != 2
#error "geometry/vec3x8-inl.hpp is the AVX-512 level's"
#endif

namespace simd {


// The lane vocabulary both SIMD levels share (geometry/vec3x4-inl.hpp has the 4-lane one), so
// that a kernel is written once for either width: one rounding per operation, no fused
// multiply-add, the scalar code's order.
using Lanes = __m512d;
inline constexpr int kLanes = 8;
[[gnu::always_inline]] inline Lanes load(const double* aligned) { return _mm512_load_pd(aligned); }
[[gnu::always_inline]] inline Lanes load_unaligned(const double* p) { return _mm512_loadu_pd(p); }
[[gnu::always_inline]] inline void store(double* aligned, Lanes v) { _mm512_store_pd(aligned, v); }
[[gnu::always_inline]] inline Lanes broadcast(double v) { return _mm512_set1_pd(v); }
[[gnu::always_inline]] inline Lanes add(Lanes a, Lanes b) { return _mm512_add_pd(a, b); }
[[gnu::always_inline]] inline Lanes sub(Lanes a, Lanes b) { return _mm512_sub_pd(a, b); }
[[gnu::always_inline]] inline Lanes mul(Lanes a, Lanes b) { return _mm512_mul_pd(a, b); }
[[gnu::always_inline]] inline Lanes div(Lanes a, Lanes b) { return _mm512_div_pd(a, b); }
// Bit q set where lane q compares true (ordered: false for NaN).
[[gnu::always_inline]] inline unsigned less_bits(Lanes a, Lanes b) { return _mm512_cmp_pd_mask(a, b, _CMP_LT_OQ); }
[[gnu::always_inline]] inline unsigned greater_bits(Lanes a, Lanes b) { return _mm512_cmp_pd_mask(a, b, _CMP_GT_OQ); }
[[gnu::always_inline]] inline unsigned greater_equal_bits(Lanes a, Lanes b) { return _mm512_cmp_pd_mask(a, b, _CMP_GE_OQ); }
// The integrator's branch-free sign (sign(0) = 0, NaN: +-1), the same bits lane by lane.
[[gnu::always_inline]] inline Lanes sign(Lanes x) {
  const __mmask8 nonzero = _mm512_cmp_pd_mask(x, _mm512_setzero_pd(), _CMP_NEQ_UQ);
  const __m512i sign_bit = _mm512_and_si512(_mm512_castpd_si512(x), _mm512_set1_epi64(static_cast<long long>(0x8000000000000000ull)));
  const __m512i one = _mm512_maskz_mov_epi64(nonzero, _mm512_set1_epi64(0x3FF0000000000000ll));
  return _mm512_castsi512_pd(_mm512_or_si512(sign_bit, one));
}

// x, y, z of eight records, lane q from record q.
struct Components {
  __m512d x, y, z;
};

// Record (x, y, z, 0); the masked load reads only the three doubles of the record (no read
// past the last element of the array).
inline __m256d load_record(const Vec3& v) { return _mm256_maskz_loadu_pd(0x7, &v.x); }

// The three components of records base[index[0..7]].
[[gnu::always_inline]] inline Components load_transpose(const Vec3* base, const std::uint32_t* index) {
  // a0 = [r0 | r2], a1 = [r1 | r3], a2 = [r4 | r6], a3 = [r5 | r7] (256-bit halves)
  const __m512d a0 = _mm512_insertf64x4(_mm512_castpd256_pd512(load_record(base[index[0]])), load_record(base[index[2]]), 1);
  const __m512d a1 = _mm512_insertf64x4(_mm512_castpd256_pd512(load_record(base[index[1]])), load_record(base[index[3]]), 1);
  const __m512d a2 = _mm512_insertf64x4(_mm512_castpd256_pd512(load_record(base[index[4]])), load_record(base[index[6]]), 1);
  const __m512d a3 = _mm512_insertf64x4(_mm512_castpd256_pd512(load_record(base[index[5]])), load_record(base[index[7]]), 1);
  // t0 = [x0 x1 | z0 z1 | x2 x3 | z2 z3], t1 = [y0 y1 | 0 0 | y2 y3 | 0 0], t2, t3 likewise for r4..r7
  const __m512d t0 = _mm512_unpacklo_pd(a0, a1), t1 = _mm512_unpackhi_pd(a0, a1);
  const __m512d t2 = _mm512_unpacklo_pd(a2, a3), t3 = _mm512_unpackhi_pd(a2, a3);
  // 128-bit lanes (0, 2) of t0 then of t2: x; lanes (1, 3): z.
  return {_mm512_shuffle_f64x2(t0, t2, 0x88), _mm512_shuffle_f64x2(t1, t3, 0x88), _mm512_shuffle_f64x2(t0, t2, 0xDD)};
}

// Eight records (x, y, z, 0) from the three components, record q in out[q].
inline void transpose_to_records(const Components& c, __m256d out[8]) {
  const __m512d zero = _mm512_setzero_pd();
  const __m512d t0 = _mm512_unpacklo_pd(c.x, c.y);  // [x0 y0 | x2 y2 | x4 y4 | x6 y6]
  const __m512d t1 = _mm512_unpackhi_pd(c.x, c.y);  // [x1 y1 | x3 y3 | x5 y5 | x7 y7]
  const __m512d t2 = _mm512_unpacklo_pd(c.z, zero);  // [z0 0 | z2 0 | z4 0 | z6 0]
  const __m512d t3 = _mm512_unpackhi_pd(c.z, zero);  // [z1 0 | z3 0 | z5 0 | z7 0]
  const __m512i low = _mm512_setr_epi64(0, 1, 8, 9, 2, 3, 10, 11), high = _mm512_setr_epi64(4, 5, 12, 13, 6, 7, 14, 15);
  const __m512d r02 = _mm512_permutex2var_pd(t0, low, t2), r46 = _mm512_permutex2var_pd(t0, high, t2);
  const __m512d r13 = _mm512_permutex2var_pd(t1, low, t3), r57 = _mm512_permutex2var_pd(t1, high, t3);
  out[0] = _mm512_castpd512_pd256(r02), out[2] = _mm512_extractf64x4_pd(r02, 1);
  out[4] = _mm512_castpd512_pd256(r46), out[6] = _mm512_extractf64x4_pd(r46, 1);
  out[1] = _mm512_castpd512_pd256(r13), out[3] = _mm512_extractf64x4_pd(r13, 1);
  out[5] = _mm512_castpd512_pd256(r57), out[7] = _mm512_extractf64x4_pd(r57, 1);
}

// target += v and target -= v for a record (x, y, z, 0); only the three doubles are written.
inline void add_to_record(Vec3& target, __m256d v) {
  _mm256_mask_storeu_pd(&target.x, 0x7, _mm256_add_pd(load_record(target), v));
}
inline void subtract_from_record(Vec3& target, __m256d v) {
  _mm256_mask_storeu_pd(&target.x, 0x7, _mm256_sub_pd(load_record(target), v));
}

// The components of eight consecutive records, base[0..7] (24 doubles, three 512-bit loads).
inline Components load_consecutive(const Vec3* base) {
  const double* d = &base->x;
  const __m512d s0 = _mm512_loadu_pd(d), s1 = _mm512_loadu_pd(d + 8), s2 = _mm512_loadu_pd(d + 16);
  // Component c of record q is double 3q + c: picked from s0, s1 (indices 8..15), then s2.
  const __m512d tx = _mm512_permutex2var_pd(s0, _mm512_setr_epi64(0, 3, 6, 9, 12, 15, 0, 0), s1);
  const __m512d ty = _mm512_permutex2var_pd(s0, _mm512_setr_epi64(1, 4, 7, 10, 13, 0, 0, 0), s1);
  const __m512d tz = _mm512_permutex2var_pd(s0, _mm512_setr_epi64(2, 5, 8, 11, 14, 0, 0, 0), s1);
  return {_mm512_permutex2var_pd(tx, _mm512_setr_epi64(0, 1, 2, 3, 4, 5, 10, 13), s2),
          _mm512_permutex2var_pd(ty, _mm512_setr_epi64(0, 1, 2, 3, 4, 8, 11, 14), s2),
          _mm512_permutex2var_pd(tz, _mm512_setr_epi64(0, 1, 2, 3, 4, 9, 12, 15), s2)};
}

// base[0..7] = the records of c (the inverse of load_consecutive).
inline void store_consecutive(const Components& c, Vec3* base) {
  double* d = &base->x;
  // out0 = [x0 y0 z0 x1 y1 z1 x2 y2], out1 = [z2 x3 y3 z3 x4 y4 z4 x5], out2 = [y5 z5 x6 y6 z6 x7 y7 z7]
  const __m512d u0 = _mm512_permutex2var_pd(c.x, _mm512_setr_epi64(0, 8, 0, 1, 9, 0, 2, 10), c.y);
  const __m512d u1 = _mm512_permutex2var_pd(c.x, _mm512_setr_epi64(0, 3, 11, 0, 4, 12, 0, 5), c.y);
  const __m512d u2 = _mm512_permutex2var_pd(c.x, _mm512_setr_epi64(13, 0, 6, 14, 0, 7, 15, 0), c.y);
  _mm512_storeu_pd(d, _mm512_permutex2var_pd(u0, _mm512_setr_epi64(0, 1, 8, 3, 4, 9, 6, 7), c.z));
  _mm512_storeu_pd(d + 8, _mm512_permutex2var_pd(u1, _mm512_setr_epi64(10, 1, 2, 11, 4, 5, 12, 7), c.z));
  _mm512_storeu_pd(d + 16, _mm512_permutex2var_pd(u2, _mm512_setr_epi64(0, 13, 2, 3, 14, 5, 6, 15), c.z));
}

// PeriodicBox::minimum_image lane by lane, as selects.
inline Components minimum_image(const PeriodicBox& box, Components d) {
  __m512d* component[3] = {&d.x, &d.y, &d.z};
  for (int a = 0; a < 3; ++a) {
    if (!box.periodic[a]) continue;
    const double length_a = box.hi[a] - box.lo[a];
    const __m512d length = _mm512_set1_pd(length_a), half = _mm512_set1_pd(0.5 * length_a);
    __m512d& c = *component[a];
    const __mmask8 above = _mm512_cmp_pd_mask(c, half, _CMP_GT_OQ);
    const __mmask8 below = _mm512_cmp_pd_mask(c, _mm512_set1_pd(-0.5 * length_a), _CMP_LT_OQ);
    c = _mm512_mask_add_pd(_mm512_mask_sub_pd(c, above, c, length), below, c, length);
  }
  return d;
}

}  // namespace simd
