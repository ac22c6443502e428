// The record transposes of the pair loop and the integrator: eight Vec3 records in and out of
// three 8-wide registers at the AVX-512 level (geometry/vec3x8-inl.hpp), four in and out of
// three 4-wide ones at the AVX2 level (geometry/vec3x4-inl.hpp). Each value must arrive exactly
// (a transpose moves bits, it computes nothing), and no access may touch a double outside the
// records it names: the last record of an array, or the neighbour of an updated record. The
// periodic minimum image on lanes equals PeriodicBox::minimum_image bit for bit. A level this
// CPU lacks is skipped.
#include <gtest/gtest.h>

#include <cstdint>
#include <random>
#include <vector>

#include "geometry/periodic_box.hpp"
#include "geometry/vec3.hpp"
#include "util/simd_level.hpp"

using namespace grainlab;

#if defined(GRAINLAB_SIMD_MULTILEVEL)
#include <immintrin.h>

namespace {

std::vector<Vec3> random_records(std::size_t n, unsigned seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::vector<Vec3> v(n);
  for (Vec3& r : v) r = {u(rng), u(rng), u(rng)};
  return v;
}

#define SKIP_WITHOUT(level) \
  if (!simd_level_supported(level)) GTEST_SKIP() << "this CPU lacks " << simd_level_name(level)

}  // namespace

// The checks written once (simd_lanes_checks-inl.hpp), compiled for each level.
#define LANE_TESTS(level, space)                                                          \
  TEST(RecordTranspose, IndexedRecordsArriveAsTheirComponents_##space) {                  \
    SKIP_WITHOUT(level);                                                                  \
    space::indexed_records_arrive_as_their_components();                                  \
  }                                                                                       \
  TEST(RecordTranspose, ConsecutiveRecordsRoundTripAndTouchNothingOutside_##space) {      \
    SKIP_WITHOUT(level);                                                                  \
    space::consecutive_records_round_trip();                                              \
  }                                                                                       \
  TEST(RecordTranspose, MinimumImageAndNormOnLanesEqualTheScalarOnes_##space) {           \
    SKIP_WITHOUT(level);                                                                  \
    space::minimum_image_and_norm_equal_the_scalar_ones();                                \
  }

// ---- AVX2: four lanes
GRAINLAB_TARGET_BEGIN(GRAINLAB_SIMD_TARGET_AVX2)
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wpsabi"
namespace avx2 {
#define GRAINLAB_SIMD_LEVEL 1
#include "geometry/lanes-inl.hpp"
#include "geometry/simd_lanes_checks-inl.hpp"
#undef GRAINLAB_SIMD_LEVEL
}  // namespace avx2
#pragma GCC diagnostic pop
GRAINLAB_TARGET_END

LANE_TESTS(SimdLevel::avx2, avx2)

// ---- AVX-512: eight lanes, and the scatter of the pair loop's second members
GRAINLAB_TARGET_BEGIN(GRAINLAB_SIMD_TARGET_AVX512)
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wuninitialized"
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#pragma GCC diagnostic ignored "-Wpsabi"
namespace avx512 {
#define GRAINLAB_SIMD_LEVEL 2
#include "geometry/lanes-inl.hpp"
#include "geometry/simd_lanes_checks-inl.hpp"
#undef GRAINLAB_SIMD_LEVEL

void eight_scattered_adds() {
  // Components of eight contributions, added to and subtracted from records with the vector
  // path and with scalar Vec3 arithmetic: bit-identical sums, in the same order, with records
  // hit more than once; the records in between (odd indices) must not change.
  const std::vector<Vec3> contribution = random_records(8, 3);
  alignas(64) double cx[8], cy[8], cz[8];
  for (int q = 0; q < 8; ++q) cx[q] = contribution[q].x, cy[q] = contribution[q].y, cz[q] = contribution[q].z;
  __m256d record[8];
  simd::transpose_to_records({_mm512_load_pd(cx), _mm512_load_pd(cy), _mm512_load_pd(cz)}, record);
  const std::uint32_t target_of[8] = {0, 2, 2, 4, 0, 6, 8, 8};
  std::vector<Vec3> vector_sum = random_records(9, 4);
  vector_sum.shrink_to_fit();  // record 8 is the array's last: no write past it
  std::vector<Vec3> scalar_sum = vector_sum;
  const std::vector<Vec3> before = vector_sum;
  for (int q = 0; q < 8; ++q) {
    if (q % 3 == 0) {
      simd::subtract_from_record(vector_sum[target_of[q]], record[q]);
      scalar_sum[target_of[q]] -= contribution[q];
    } else {
      simd::add_to_record(vector_sum[target_of[q]], record[q]);
      scalar_sum[target_of[q]] += contribution[q];
    }
  }
  for (std::size_t r = 0; r < vector_sum.size(); ++r) {
    EXPECT_EQ(vector_sum[r], scalar_sum[r]) << "record " << r;
    if (r % 2 == 1) {
      EXPECT_EQ(vector_sum[r], before[r]) << "record " << r;
    }
  }
}

}  // namespace avx512
#pragma GCC diagnostic pop
GRAINLAB_TARGET_END

LANE_TESTS(SimdLevel::avx512, avx512)

TEST(RecordTranspose, ScatteredAddsEqualScalarAddsAndLeaveNeighboursAlone) {
  SKIP_WITHOUT(SimdLevel::avx512);
  avx512::eight_scattered_adds();
}

#else

TEST(RecordTranspose, LanesOfTheUpperLevels) {
  GTEST_SKIP() << "a build with the baseline level only (not GCC on x86-64)";
}

#endif
