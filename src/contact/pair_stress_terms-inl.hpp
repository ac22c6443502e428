// Kernel file (util/foreach_simd_level.hpp), one copy per SIMD level: the stress sums' terms of a
// resolved batch of the pair pass (contact/pair_stress_sums.hpp), added to a running sum in list
// order, or stored for a later sum in list order (a parallel pass). Above the baseline, four
// pairs at a time at either level: the twelve terms in lanes, a 4x4 transpose of each four of
// them into records, and the sums as three registers of four, so each sum's additions stay in
// list order; every term with PairStressTerm::of's operations, so every level gives its bits.

#if GRAINLAB_SIMD_LEVEL >= 1
namespace stress_lanes {

// Rows a, b, c, d of four lanes each, transposed: out[q] = {a[q], b[q], c[q], d[q]}.
[[gnu::always_inline]] inline void transpose4(__m256d a, __m256d b, __m256d c, __m256d d, __m256d out[4]) {
  const __m256d ab_even = _mm256_unpacklo_pd(a, b), ab_odd = _mm256_unpackhi_pd(a, b);  // [a0 b0 a2 b2], [a1 b1 a3 b3]
  const __m256d cd_even = _mm256_unpacklo_pd(c, d), cd_odd = _mm256_unpackhi_pd(c, d);
  out[0] = _mm256_permute2f128_pd(ab_even, cd_even, 0x20);
  out[1] = _mm256_permute2f128_pd(ab_odd, cd_odd, 0x20);
  out[2] = _mm256_permute2f128_pd(ab_even, cd_even, 0x31);
  out[3] = _mm256_permute2f128_pd(ab_odd, cd_odd, 0x31);
}

// The terms of the batch's pairs [m, m + 4) as records: record[q][g] holds pair m + q's terms
// [4 g, 4 g + 4). An open pair's are +0 (adding them changes no sum: one that starts at +0 never
// holds -0). Returns the touching lanes' bits.
[[gnu::always_inline]] inline unsigned terms_of_four(const PairBatch& __restrict b, int m, __m256d record[4][3]) {
  const __m256d l[3] = {_mm256_load_pd(b.branch_x + m), _mm256_load_pd(b.branch_y + m), _mm256_load_pd(b.branch_z + m)};
  const __m256d f[3] = {_mm256_load_pd(b.force_x + m), _mm256_load_pd(b.force_y + m), _mm256_load_pd(b.force_z + m)};
  const __m256d touching = _mm256_cmp_pd(_mm256_load_pd(b.touching + m), _mm256_setzero_pd(), _CMP_NEQ_UQ);
  __m256d t[12];
  for (int a = 0; a < 3; ++a)
    for (int c = 0; c < 3; ++c) t[3 * a + c] = _mm256_mul_pd(f[a], l[c]);
  const __m256d length2 =
      _mm256_add_pd(_mm256_add_pd(_mm256_mul_pd(l[0], l[0]), _mm256_mul_pd(l[1], l[1])), _mm256_mul_pd(l[2], l[2]));
  const __m256d inverse_length2 = _mm256_div_pd(_mm256_set1_pd(1.0), length2);
  const __m256d k_n = _mm256_load_pd(b.normal_stiffness + m);
  for (int k = 0; k < 3; ++k) {
    const __m256d l2 = _mm256_mul_pd(l[k], l[k]);
    t[9 + k] = _mm256_mul_pd(_mm256_mul_pd(_mm256_mul_pd(k_n, l2), l2), inverse_length2);
  }
  for (__m256d& term : t) term = _mm256_and_pd(term, touching);
  for (int g = 0; g < 3; ++g) {
    __m256d rows[4];
    transpose4(t[4 * g], t[4 * g + 1], t[4 * g + 2], t[4 * g + 3], rows);
    for (int q = 0; q < 4; ++q) record[q][g] = rows[q];
  }
  return static_cast<unsigned>(_mm256_movemask_pd(touching));
}

// The sums' twelve values as three registers (PairStressTerm's order), and back.
[[gnu::always_inline]] inline void load_sums(const PairStressSums& s, __m256d sum[3]) {
  alignas(32) double v[12];
  for (int a = 0; a < 3; ++a)
    for (int c = 0; c < 3; ++c) v[3 * a + c] = s.force_branch[a][c];
  for (int k = 0; k < 3; ++k) v[9 + k] = s.normal_stiffness[k];
  for (int g = 0; g < 3; ++g) sum[g] = _mm256_load_pd(v + 4 * g);
}
[[gnu::always_inline]] inline void store_sums(const __m256d sum[3], PairStressSums& s) {
  alignas(32) double v[12];
  for (int g = 0; g < 3; ++g) _mm256_store_pd(v + 4 * g, sum[g]);
  for (int a = 0; a < 3; ++a)
    for (int c = 0; c < 3; ++c) s.force_branch[a][c] = v[3 * a + c];
  for (int k = 0; k < 3; ++k) s.normal_stiffness[k] = v[9 + k];
}

}  // namespace stress_lanes
#endif

// Adds the resolved batch's touching pairs [0, count) to the stress sums, in list order.
[[gnu::always_inline]] inline void add_stress_terms(const PairBatch& __restrict b, int count, PairStressSums& sums) {
  int m = 0;
#if GRAINLAB_SIMD_LEVEL >= 1
  if (count >= 4) {
    __m256d sum[3];
    stress_lanes::load_sums(sums, sum);
    for (; m + 4 <= count; m += 4) {
      __m256d record[4][3];
      sums.contacts += static_cast<std::uint64_t>(__builtin_popcount(stress_lanes::terms_of_four(b, m, record)));
      for (int q = 0; q < 4; ++q)
        for (int g = 0; g < 3; ++g) sum[g] = _mm256_add_pd(sum[g], record[q][g]);
    }
    stress_lanes::store_sums(sum, sums);
  }
#endif
  for (; m < count; ++m)
    if (b.touching[m] != 0.0)
      sums.add({b.branch_x[m], b.branch_y[m], b.branch_z[m]}, {b.force_x[m], b.force_y[m], b.force_z[m]},
               b.normal_stiffness[m]);
}

// Stores the resolved batch's touching pairs' terms [0, count) from `terms`, in list order, and
// returns how many. Without a branch: every pair's terms are written at the next place, which
// only a touching pair then keeps (the place lies in the block's own range, at most the pair's).
[[gnu::always_inline]] inline int store_stress_terms(const PairBatch& __restrict b, int count,
                                                     PairStressTerm* __restrict terms) {
  int stored = 0, m = 0;
#if GRAINLAB_SIMD_LEVEL >= 1
  for (; m + 4 <= count; m += 4) {
    __m256d record[4][3];
    const unsigned touching = stress_lanes::terms_of_four(b, m, record);
    for (int q = 0; q < 4; ++q) {
      for (int g = 0; g < 3; ++g) _mm256_store_pd(terms[stored].value + 4 * g, record[q][g]);
      stored += static_cast<int>((touching >> q) & 1u);
    }
  }
#endif
  for (; m < count; ++m) {
    terms[stored] = PairStressTerm::of({b.branch_x[m], b.branch_y[m], b.branch_z[m]},
                                       {b.force_x[m], b.force_y[m], b.force_z[m]}, b.normal_stiffness[m]);
    stored += b.touching[m] != 0.0;
  }
  return stored;
}

// Adds stored terms [0, count) to the sums, in their order.
[[gnu::always_inline]] inline void add_stored_terms(const PairStressTerm* __restrict terms, std::uint32_t count,
                                                    PairStressSums& sums) {
#if GRAINLAB_SIMD_LEVEL >= 1
  __m256d sum[3];
  stress_lanes::load_sums(sums, sum);
  for (std::uint32_t c = 0; c < count; ++c)
    for (int g = 0; g < 3; ++g) sum[g] = _mm256_add_pd(sum[g], _mm256_load_pd(terms[c].value + 4 * g));
  stress_lanes::store_sums(sum, sums);
  sums.contacts += count;
#else
  for (std::uint32_t c = 0; c < count; ++c) sums.add(terms[c]);
#endif
}
