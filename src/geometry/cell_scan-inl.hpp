// Kernel file (util/foreach_simd_level.hpp), one copy per SIMD level: the neighbour search's
// inner loop (geometry/cell_scan.hpp). Compiled per level by geometry/neighbor_list.cpp.
#include "geometry/lanes-inl.hpp"

// Writes to out[0..) the particles j among entries [begin, end) of `cloud` with
// |x_j - x_i|^2 < (R_i + R_j + skin)^2 (minimum image in `box` where given), in entry order;
// returns how many. `out` has room for end - begin + kScanSlack indices.
std::uint32_t scan_cell_run(const CellOrderedCloud& cloud, std::uint32_t begin, std::uint32_t end,
                                   const Vec3& x_i, double radius_i, double skin,
                                   const PeriodicBox* box, std::uint32_t* out) {
  std::uint32_t count = 0;
  std::uint32_t e = begin;
#if GRAINLAB_SIMD_LEVEL == 2
  const __m512d xi = _mm512_set1_pd(x_i.x), yi = _mm512_set1_pd(x_i.y), zi = _mm512_set1_pd(x_i.z);
  const __m512d ri = _mm512_set1_pd(radius_i), s = _mm512_set1_pd(skin);
  for (; e < end; e += 8) {
    const std::uint32_t left = end - e;
    const __mmask8 lanes = left >= 8 ? __mmask8(0xFF) : static_cast<__mmask8>((1u << left) - 1u);
    simd::Components d{_mm512_sub_pd(_mm512_maskz_loadu_pd(lanes, cloud.x + e), xi),
                        _mm512_sub_pd(_mm512_maskz_loadu_pd(lanes, cloud.y + e), yi),
                        _mm512_sub_pd(_mm512_maskz_loadu_pd(lanes, cloud.z + e), zi)};
    if (box) d = simd::minimum_image(*box, d);
    const __m512d d2 = simd::norm2(d);
    const __m512d cutoff = _mm512_add_pd(_mm512_add_pd(ri, _mm512_maskz_loadu_pd(lanes, cloud.r + e)), s);
    const __m256i j = _mm256_maskz_loadu_epi32(lanes, cloud.index + e);
    const __mmask8 take = lanes & _mm512_cmp_pd_mask(d2, _mm512_mul_pd(cutoff, cutoff), _CMP_LT_OQ);
    // Compress in a register, then one plain store: the compress-to-memory form is microcoded
    // and slow on AMD Zen 4.
    _mm256_storeu_si256(reinterpret_cast<__m256i*>(out + count), _mm256_maskz_compress_epi32(take, j));
    count += static_cast<std::uint32_t>(std::popcount(static_cast<unsigned>(take)));
  }
#elif GRAINLAB_SIMD_LEVEL == 1
  const __m256d xi = _mm256_set1_pd(x_i.x), yi = _mm256_set1_pd(x_i.y), zi = _mm256_set1_pd(x_i.z);
  const __m256d ri = _mm256_set1_pd(radius_i), s = _mm256_set1_pd(skin);
  for (; e + 4 <= end; e += 4) {
    simd::Components d{_mm256_sub_pd(_mm256_loadu_pd(cloud.x + e), xi), _mm256_sub_pd(_mm256_loadu_pd(cloud.y + e), yi),
                        _mm256_sub_pd(_mm256_loadu_pd(cloud.z + e), zi)};
    if (box) d = simd::minimum_image(*box, d);
    const __m256d d2 = simd::norm2(d);
    const __m256d cutoff = _mm256_add_pd(_mm256_add_pd(ri, _mm256_loadu_pd(cloud.r + e)), s);
    const unsigned take = simd::less_bits(d2, _mm256_mul_pd(cutoff, cutoff));
    for (unsigned q = 0; q < 4; ++q) {  // written always, kept when taken
      out[count] = cloud.index[e + q];
      count += (take >> q) & 1u;
    }
  }
#endif
#if GRAINLAB_SIMD_LEVEL != 2
  for (; e < end; ++e) {
    Vec3 d{cloud.x[e] - x_i.x, cloud.y[e] - x_i.y, cloud.z[e] - x_i.z};
    if (box) d = box->minimum_image(d);
    const double cutoff = radius_i + cloud.r[e] + skin;
    const std::uint32_t j = cloud.index[e];
    out[count] = j;
    count += static_cast<std::uint32_t>(norm2(d) < cutoff * cutoff);
  }
#endif
  return count;
}

