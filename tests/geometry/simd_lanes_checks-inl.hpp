// Checks of the lanes of one SIMD level (geometry/lanes-inl.hpp), written once for both widths:
// included by tests/geometry/simd_lanes_test.cpp inside each level's target region and
// namespace, after the level's lanes. `random_records` comes from the including file.

std::vector<double> lanes(simd::Lanes v) {
  alignas(64) double out[simd::kLanes];
  simd::store(out, v);
  return {out, out + simd::kLanes};
}

// Indices repeat and come in any order, as partners do; the array ends exactly at its last
// record (its capacity too): no access may read past it.
void indexed_records_arrive_as_their_components() {
  std::vector<Vec3> records = random_records(11, 1);
  records.shrink_to_fit();
  const std::uint32_t index[8] = {10, 0, 3, 3, 7, 1, 10, 5};
  const simd::Components c = simd::load_transpose(records.data(), index);
  const std::vector<double> x = lanes(c.x), y = lanes(c.y), z = lanes(c.z);
  for (int q = 0; q < simd::kLanes; ++q) {
    EXPECT_EQ(x[q], records[index[q]].x) << "lane " << q;
    EXPECT_EQ(y[q], records[index[q]].y) << "lane " << q;
    EXPECT_EQ(z[q], records[index[q]].z) << "lane " << q;
  }
}

// Stored at records 1..kLanes of kLanes + 2: the first and the last keep their values.
void consecutive_records_round_trip() {
  const std::vector<Vec3> source = random_records(simd::kLanes, 2);
  const simd::Components c = simd::load_consecutive(source.data());
  const std::vector<double> x = lanes(c.x), y = lanes(c.y), z = lanes(c.z);
  for (int q = 0; q < simd::kLanes; ++q) EXPECT_EQ((Vec3{x[q], y[q], z[q]}), source[q]) << "lane " << q;
  std::vector<Vec3> target(simd::kLanes + 2, Vec3{7.0, 8.0, 9.0});
  simd::store_consecutive(c, target.data() + 1);
  EXPECT_EQ(target.front(), (Vec3{7.0, 8.0, 9.0}));
  EXPECT_EQ(target.back(), (Vec3{7.0, 8.0, 9.0}));
  for (int q = 0; q < simd::kLanes; ++q) EXPECT_EQ(target[q + 1], source[q]) << "record " << q;
}

// Components on and about +-L/2, where the scalar form's comparisons decide, and the norm.
void minimum_image_and_norm_equal_the_scalar_ones() {
  PeriodicBox box;
  box.lo = {-1.0, 0.0, 0.5};
  box.hi = {1.0, 3.0, 2.5};
  box.periodic = {true, true, false};
  const std::vector<Vec3> pattern = {{1.0, 1.5, 1.0}, {-1.0, -1.5, -1.0}, {1.0000001, 1.4999999, 3.0}, {-0.7, 2.9, -2.9}};
  std::vector<Vec3> d(simd::kLanes);
  for (int q = 0; q < simd::kLanes; ++q) d[q] = pattern[q % 4] * (q < 4 ? 1.0 : -1.0);
  const simd::Components c = simd::minimum_image(box, simd::load_consecutive(d.data()));
  std::vector<Vec3> out(simd::kLanes);
  simd::store_consecutive(c, out.data());
  const std::vector<double> n2 = lanes(simd::norm2(c));
  for (int q = 0; q < simd::kLanes; ++q) {
    EXPECT_EQ(out[q], box.minimum_image(d[q])) << "lane " << q;
    EXPECT_EQ(n2[q], norm2(box.minimum_image(d[q]))) << "lane " << q;
  }
}
