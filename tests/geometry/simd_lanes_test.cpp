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

// ---- AVX2: four lanes
GRAINLAB_TARGET_BEGIN(GRAINLAB_SIMD_TARGET_AVX2)
namespace avx2 {
#define GRAINLAB_SIMD_LEVEL 1
#include "geometry/vec3x4-inl.hpp"
#undef GRAINLAB_SIMD_LEVEL

std::vector<double> lanes(__m256d v) {
  alignas(32) double out[4];
  _mm256_store_pd(out, v);
  return {out, out + 4};
}

void indexed_records_arrive_as_their_components() {
  std::vector<Vec3> records = random_records(11, 1);
  records.shrink_to_fit();  // the last record is the array's last double
  const std::uint32_t index[4] = {10, 0, 3, 10};
  const simd::Components4 c = simd::load_transpose(records.data(), index);
  const std::vector<double> x = lanes(c.x), y = lanes(c.y), z = lanes(c.z);
  for (int q = 0; q < 4; ++q) {
    EXPECT_EQ(x[q], records[index[q]].x) << "lane " << q;
    EXPECT_EQ(y[q], records[index[q]].y) << "lane " << q;
    EXPECT_EQ(z[q], records[index[q]].z) << "lane " << q;
  }
}

void consecutive_records_round_trip() {
  const std::vector<Vec3> source = random_records(4, 2);
  const simd::Components4 c = simd::load_consecutive(source.data());
  std::vector<Vec3> target(6, Vec3{7.0, 8.0, 9.0});
  simd::store_consecutive(c, target.data() + 1);
  EXPECT_EQ(target[0], (Vec3{7.0, 8.0, 9.0}));
  EXPECT_EQ(target[5], (Vec3{7.0, 8.0, 9.0}));
  for (int q = 0; q < 4; ++q) EXPECT_EQ(target[q + 1], source[q]) << "record " << q;
}

void minimum_image_equals_the_scalar_one() {
  PeriodicBox box;
  box.lo = {-1.0, 0.0, 0.5};
  box.hi = {1.0, 3.0, 2.5};
  box.periodic = {true, true, false};
  // Components on and about +-L/2, where the scalar form's comparisons decide.
  const std::vector<Vec3> d = {{1.0, 1.5, 1.0}, {-1.0, -1.5, -1.0}, {1.0000001, 1.4999999, 3.0}, {-0.7, 2.9, -2.9}};
  const simd::Components4 c = simd::minimum_image(box, simd::load_consecutive(d.data()));
  std::vector<Vec3> out(4);
  simd::store_consecutive(c, out.data());
  for (int q = 0; q < 4; ++q) EXPECT_EQ(out[q], box.minimum_image(d[q])) << "lane " << q;
}
}  // namespace avx2
GRAINLAB_TARGET_END

TEST(RecordTranspose, FourIndexedRecordsArriveAsTheirComponents) {
  SKIP_WITHOUT(SimdLevel::avx2);
  avx2::indexed_records_arrive_as_their_components();
}

TEST(RecordTranspose, FourConsecutiveRecordsRoundTripAndTouchNothingOutside) {
  SKIP_WITHOUT(SimdLevel::avx2);
  avx2::consecutive_records_round_trip();
}

TEST(RecordTranspose, MinimumImageOnFourLanesEqualsTheScalarOne) {
  SKIP_WITHOUT(SimdLevel::avx2);
  avx2::minimum_image_equals_the_scalar_one();
}

// ---- AVX-512: eight lanes
GRAINLAB_TARGET_BEGIN(GRAINLAB_SIMD_TARGET_AVX512)
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wuninitialized"
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
namespace avx512 {
#define GRAINLAB_SIMD_LEVEL 2
#include "geometry/vec3x8-inl.hpp"
#undef GRAINLAB_SIMD_LEVEL

std::vector<double> lanes(__m512d v) {
  alignas(64) double out[8];
  _mm512_store_pd(out, v);
  return {out, out + 8};
}

void eight_indexed() {
  // The array ends exactly at its last record (its capacity too): the masked loads must not
  // read past it. Indices repeat and come in any order, as partners do.
  std::vector<Vec3> records = random_records(11, 1);
  records.shrink_to_fit();
  const std::uint32_t index[8] = {10, 0, 3, 3, 7, 1, 10, 5};
  const simd::Components8 c = simd::load_transpose(records.data(), index);
  const std::vector<double> x = lanes(c.x), y = lanes(c.y), z = lanes(c.z);
  for (int q = 0; q < 8; ++q) {
    EXPECT_EQ(x[q], records[index[q]].x) << "lane " << q;
    EXPECT_EQ(y[q], records[index[q]].y) << "lane " << q;
    EXPECT_EQ(z[q], records[index[q]].z) << "lane " << q;
  }
}

void eight_consecutive() {
  const std::vector<Vec3> source = random_records(8, 2);
  const simd::Components8 c = simd::load_consecutive(source.data());
  const std::vector<double> x = lanes(c.x), y = lanes(c.y), z = lanes(c.z);
  for (int q = 0; q < 8; ++q) {
    EXPECT_EQ(x[q], source[q].x);
    EXPECT_EQ(y[q], source[q].y);
    EXPECT_EQ(z[q], source[q].z);
  }
  // Stored at records 1..8 of ten: records 0 and 9 keep their values.
  std::vector<Vec3> target(10, Vec3{7.0, 8.0, 9.0});
  simd::store_consecutive(c, target.data() + 1);
  EXPECT_EQ(target[0], (Vec3{7.0, 8.0, 9.0}));
  EXPECT_EQ(target[9], (Vec3{7.0, 8.0, 9.0}));
  for (int q = 0; q < 8; ++q) EXPECT_EQ(target[q + 1], source[q]) << "record " << q;
}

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

TEST(RecordTranspose, EightIndexedRecordsArriveAsTheirComponents) {
  SKIP_WITHOUT(SimdLevel::avx512);
  avx512::eight_indexed();
}

TEST(RecordTranspose, ConsecutiveRecordsRoundTripAndTouchNothingOutside) {
  SKIP_WITHOUT(SimdLevel::avx512);
  avx512::eight_consecutive();
}

TEST(RecordTranspose, ScatteredAddsEqualScalarAddsAndLeaveNeighboursAlone) {
  SKIP_WITHOUT(SimdLevel::avx512);
  avx512::eight_scattered_adds();
}

#else

TEST(RecordTranspose, FourIndexedRecordsArriveAsTheirComponents) {
  GTEST_SKIP() << "a build with the baseline level only (not GCC on x86-64)";
}

#endif
