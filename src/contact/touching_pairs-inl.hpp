// Kernel file (util/foreach_simd_level.hpp), one copy per SIMD level: the picking of the
// touching pairs of a stretch of the Verlet list (contact/touching_pairs.hpp). Included by
// contact/pair_forces-inl.hpp.

// Tests the listed pairs k0 .. k0 + n - 1 (n <= 8; members first[k0 + q], second[k0 + q]),
// appends the touching ones to `out` (room for 8 more is the caller's), zeroes the history
// shear[k] of the open ones, and returns `slot` advanced past the chunk's cross pairs
// (second member >= block_end).
template <bool Periodic, int Capacity>
inline std::uint32_t select_touching(const pair_batch::ParticleView& p, const PeriodicBox& box,
                                     const std::uint32_t* __restrict first,
                                     const std::uint32_t* __restrict second, std::uint32_t k0, int n,
                                     std::uint32_t block_end, std::uint32_t slot, Vec3* __restrict shear,
                                     TouchingPairs<Capacity>& out) {
#if GRAINLAB_SIMD_LEVEL == 2
  if (n == 8) {
    const __m256i fi = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(first + k0));
    const __m256i si = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(second + k0));
    const std::uint32_t* i8 = first + k0;
    const std::uint32_t* j8 = second + k0;
    simd::Components l = simd::difference(simd::load_transpose(p.position, j8), simd::load_transpose(p.position, i8));
    if constexpr (Periodic) l = simd::minimum_image(box, l);
    const __m512d distance2 = simd::norm2(l);
    const __m512d contact_distance =
        _mm512_add_pd(_mm512_setr_pd(p.radius[i8[0]], p.radius[i8[1]], p.radius[i8[2]], p.radius[i8[3]], p.radius[i8[4]],
                                     p.radius[i8[5]], p.radius[i8[6]], p.radius[i8[7]]),
                      _mm512_setr_pd(p.radius[j8[0]], p.radius[j8[1]], p.radius[j8[2]], p.radius[j8[3]], p.radius[j8[4]],
                                     p.radius[j8[5]], p.radius[j8[6]], p.radius[j8[7]]));
    const __mmask8 touching =
        _mm512_cmp_pd_mask(distance2, _mm512_mul_pd(contact_distance, contact_distance), _CMP_LT_OQ);
    const __mmask8 crossing = _mm256_cmpge_epu32_mask(si, _mm256_set1_epi32(static_cast<int>(block_end)));
    // Slot of lane q: `slot` plus the cross pairs in lanes below q (an inclusive prefix sum of
    // the crossing bits, less the lane's own).
    const __m256i own = _mm256_maskz_mov_epi32(crossing, _mm256_set1_epi32(1));
    __m256i below = own;
    below = _mm256_add_epi32(below, _mm256_maskz_permutexvar_epi32(0xFE, _mm256_setr_epi32(0, 0, 1, 2, 3, 4, 5, 6), below));
    below = _mm256_add_epi32(below, _mm256_maskz_permutexvar_epi32(0xFC, _mm256_setr_epi32(0, 0, 0, 1, 2, 3, 4, 5), below));
    below = _mm256_add_epi32(below, _mm256_maskz_permutexvar_epi32(0xF0, _mm256_setr_epi32(0, 0, 0, 0, 0, 1, 2, 3), below));
    const __m256i slots = _mm256_add_epi32(_mm256_set1_epi32(static_cast<int>(slot)), _mm256_sub_epi32(below, own));
    // Pack the touching lanes (register compress, then a plain store: the memory form is
    // microcoded on AMD Zen 4).
    const int c = out.count;
    const __m256i lane = _mm256_add_epi32(_mm256_set1_epi32(static_cast<int>(k0)), _mm256_setr_epi32(0, 1, 2, 3, 4, 5, 6, 7));
    _mm256_storeu_si256(reinterpret_cast<__m256i*>(out.pair + c), _mm256_maskz_compress_epi32(touching, lane));
    _mm256_storeu_si256(reinterpret_cast<__m256i*>(out.first + c), _mm256_maskz_compress_epi32(touching, fi));
    _mm256_storeu_si256(reinterpret_cast<__m256i*>(out.second + c), _mm256_maskz_compress_epi32(touching, si));
    _mm256_storeu_si256(reinterpret_cast<__m256i*>(out.slot + c), _mm256_maskz_compress_epi32(touching, slots));
    out.count = c + __builtin_popcount(touching);
    // The open pairs' histories to zero: record q is doubles 3q .. 3q + 2 of the eight.
    const std::uint32_t open_records = _pdep_u32(static_cast<std::uint32_t>(static_cast<__mmask8>(~touching)), 0x249249u);
    const std::uint32_t open_doubles = open_records | (open_records << 1) | (open_records << 2);
    double* h = &shear[k0].x;
    const __m512d zero = _mm512_setzero_pd();
    _mm512_mask_storeu_pd(h, static_cast<__mmask8>(open_doubles), zero);
    _mm512_mask_storeu_pd(h + 8, static_cast<__mmask8>(open_doubles >> 8), zero);
    _mm512_mask_storeu_pd(h + 16, static_cast<__mmask8>(open_doubles >> 16), zero);
    return slot + static_cast<std::uint32_t>(__builtin_popcount(crossing));
  }
#elif GRAINLAB_SIMD_LEVEL == 1
  if (n == 8) {
    // The test on four lanes at a time (the same operations as below), the picking one by one.
    unsigned touching_bits = 0;
    for (int h = 0; h < 8; h += 4) {
      const std::uint32_t* i4 = first + k0 + h;
      const std::uint32_t* j4 = second + k0 + h;
      simd::Components l = simd::difference(simd::load_transpose(p.position, j4), simd::load_transpose(p.position, i4));
      if constexpr (Periodic) l = simd::minimum_image(box, l);
      const __m256d distance2 = simd::norm2(l);
      const __m256d contact_distance =
          _mm256_add_pd(_mm256_setr_pd(p.radius[i4[0]], p.radius[i4[1]], p.radius[i4[2]], p.radius[i4[3]]),
                        _mm256_setr_pd(p.radius[j4[0]], p.radius[j4[1]], p.radius[j4[2]], p.radius[j4[3]]));
      const __m256d touching = _mm256_cmp_pd(distance2, _mm256_mul_pd(contact_distance, contact_distance), _CMP_LT_OQ);
      touching_bits |= static_cast<unsigned>(_mm256_movemask_pd(touching)) << h;
    }
    for (int q = 0; q < 8; ++q) {
      const std::uint32_t k = k0 + static_cast<std::uint32_t>(q), i = first[k], j = second[k];
      const bool touching = (touching_bits >> q) & 1u;
      const int c = out.count;  // written always, kept when touching
      out.pair[c] = k, out.first[c] = i, out.second[c] = j, out.slot[c] = slot;
      out.count = c + touching;
      if (!touching) shear[k] = Vec3{};
      slot += j >= block_end;
    }
    return slot;
  }
#endif
  // A last chunk of fewer than eight pairs, or below the AVX2 level: one pair at a time.
  for (int q = 0; q < n; ++q) {
    const std::uint32_t k = k0 + static_cast<std::uint32_t>(q), i = first[k], j = second[k];
    const Vec3 l = pair_batch::branch_vector<Periodic>(p, i, j, box);
    const double contact_distance = p.radius[i] + p.radius[j];
    const bool touching = norm2(l) < contact_distance * contact_distance;
    const int c = out.count;  // written always, kept when touching (no branch on the test)
    out.pair[c] = k, out.first[c] = i, out.second[c] = j, out.slot[c] = slot;
    out.count = c + touching;
    if (!touching) shear[k] = Vec3{};
    slot += j >= block_end;
  }
  return slot;
}

