#pragma once
// The inner loop of the neighbour search (geometry/neighbor_list.cpp): which particles of a run
// of consecutive grid cells lie within R_i + R_j + skin of particle i.
//
// The build copies the cloud into cell order, one array per component (structure of arrays), so
// that the three cells of a grid row along x are one contiguous run of candidates. The test is
// then the same arithmetic on every candidate, with no branch on its outcome: eight candidates
// at a time with AVX-512 (distance and cutoff compared as a mask, the accepted indices
// packed with a register compress), one at a time otherwise, written unconditionally and kept by
// advancing the count. Both paths list a pair when d^2 < (R_i + R_j + skin)^2, with the same
// operations in the same order (no fused multiply-add), so they give the same list. LAMMPS's
// binned half build (npair_half_bin_newton) tests the same condition, one pair at a time.
#include <bit>
#include <cstdint>

#include "geometry/periodic_box.hpp"
#include "geometry/vec3.hpp"
#include "geometry/vec3x8.hpp"

namespace grainlab {

// The cloud in cell order: entry e is particle index[e] at (x[e], y[e], z[e]) with radius r[e].
struct CellOrderedCloud {
  const double* x;
  const double* y;
  const double* z;
  const double* r;
  const std::uint32_t* index;
};

// Room `out` needs past the candidates of a run: the vector path stores eight indices at a time.
inline constexpr std::uint32_t kScanSlack = 8;

// Writes to out[0..) the particles j among entries [begin, end) of `cloud` with
// |x_j - x_i|^2 < (R_i + R_j + skin)^2 (minimum image in `box` where given), in entry order;
// returns how many. `out` has room for end - begin + kScanSlack indices.
inline std::uint32_t scan_cell_run(const CellOrderedCloud& cloud, std::uint32_t begin, std::uint32_t end,
                                   const Vec3& x_i, double radius_i, double skin,
                                   const PeriodicBox* box, std::uint32_t* out) {
  std::uint32_t count = 0;
  std::uint32_t e = begin;
#ifdef GRAINLAB_VEC3X8
  const __m512d xi = _mm512_set1_pd(x_i.x), yi = _mm512_set1_pd(x_i.y), zi = _mm512_set1_pd(x_i.z);
  const __m512d ri = _mm512_set1_pd(radius_i), s = _mm512_set1_pd(skin);
  for (; e < end; e += 8) {
    const std::uint32_t left = end - e;
    const __mmask8 lanes = left >= 8 ? __mmask8(0xFF) : static_cast<__mmask8>((1u << left) - 1u);
    simd::Components8 d{_mm512_sub_pd(_mm512_maskz_loadu_pd(lanes, cloud.x + e), xi),
                        _mm512_sub_pd(_mm512_maskz_loadu_pd(lanes, cloud.y + e), yi),
                        _mm512_sub_pd(_mm512_maskz_loadu_pd(lanes, cloud.z + e), zi)};
    if (box) d = simd::minimum_image(*box, d);
    const __m512d d2 = _mm512_add_pd(_mm512_add_pd(_mm512_mul_pd(d.x, d.x), _mm512_mul_pd(d.y, d.y)),
                                     _mm512_mul_pd(d.z, d.z));
    const __m512d cutoff = _mm512_add_pd(_mm512_add_pd(ri, _mm512_maskz_loadu_pd(lanes, cloud.r + e)), s);
    const __m256i j = _mm256_maskz_loadu_epi32(lanes, cloud.index + e);
    const __mmask8 take = lanes & _mm512_cmp_pd_mask(d2, _mm512_mul_pd(cutoff, cutoff), _CMP_LT_OQ);
    // Compress in a register, then one plain store: the compress-to-memory form is microcoded
    // and slow on AMD Zen 4.
    _mm256_storeu_si256(reinterpret_cast<__m256i*>(out + count), _mm256_maskz_compress_epi32(take, j));
    count += static_cast<std::uint32_t>(std::popcount(static_cast<unsigned>(take)));
  }
#else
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

}  // namespace grainlab
