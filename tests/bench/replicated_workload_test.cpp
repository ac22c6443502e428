// `grainlab bench --replicate K` measures sizes beyond the caches with the same assembly: the
// periodic packing repeated K times along each axis. Each copy of a particle has the same
// neighbours at the same distances as the original, so its force, torque and motion must be
// the original's: equal up to the summation order of its contacts (a few ulps at the start,
// round-off amplified by the dynamics later), and the contacts per particle exactly the same.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "bench/standard_workload.hpp"
#include "io/packing.hpp"

using namespace grainlab;

namespace {

// A jammed periodic cube: a 4 x 4 x 4 simple cubic lattice of spacing 200 um, radii 102-104 um
// (overlaps of 1-5 % of the radius: every lattice neighbour touches), centres moved by up to 1 um.
SpherePacking jammed_lattice() {
  SpherePacking p;
  const double a = 200e-6;
  const int cells = 4;
  p.box.lo = {0, 0, 0};
  p.box.hi = {cells * a, cells * a, cells * a};
  std::mt19937_64 random(7);
  std::uniform_real_distribution<double> jitter(-1e-6, 1e-6), radius(102e-6, 104e-6);
  for (int x = 0; x < cells; ++x)
    for (int y = 0; y < cells; ++y)
      for (int z = 0; z < cells; ++z) {
        p.id.push_back(static_cast<std::uint32_t>(p.position.size() + 1));
        p.type.push_back(1);
        p.position.push_back({(x + 0.5) * a + jitter(random), (y + 0.5) * a + jitter(random), (z + 0.5) * a + jitter(random)});
        p.radius.push_back(radius(random));
      }
  return p;
}

}  // namespace

TEST(ReplicatedWorkload, EveryCopyMovesAsTheOriginal) {
  const SpherePacking original = jammed_lattice();
  const SpherePacking replicated = replicate_periodic(original, 2);
  ASSERT_EQ(replicated.size(), 8 * original.size());
  EXPECT_DOUBLE_EQ(replicated.box.length().x, 2 * original.box.length().x);
  EXPECT_EQ(replicated.id.back(), replicated.size());

  WorkloadSettings settings;
  settings.threads = 1;
  Simulation one = make_standard_workload(original, settings);
  Simulation eight = make_standard_workload(replicated, settings);
  EXPECT_EQ(eight.contact_count(), 8 * one.contact_count());
  ASSERT_GT(one.contact_count(), 3 * original.size() - 1);  // the 3 N lattice bonds at least
  // Rows are not reordered below 4,096 particles: copy c of particle i is row c N + i. The
  // largest difference of a copy's force from the original's, relative to the largest force,
  // and of its position, m (positions wrap into each box: compared modulo the original's edge).
  const std::size_t n = original.size();
  const Vec3 edge = original.box.length();
  auto worst_differences = [&] {
    double force_scale = 0, worst_force = 0, worst_position = 0;
    for (std::size_t i = 0; i < n; ++i) force_scale = std::max(force_scale, norm(one.particles.force[i]));
    for (int c = 0; c < 8; ++c) {
      const Vec3 shift{(c / 4) * edge.x, ((c / 2) % 2) * edge.y, (c % 2) * edge.z};
      for (std::size_t i = 0; i < n; ++i) {
        const std::size_t r = c * n + i;
        worst_force = std::max(worst_force, norm(eight.particles.force[r] - one.particles.force[i]) / force_scale);
        Vec3 d = eight.particles.position[r] - (one.particles.position[i] + shift);
        for (int k = 0; k < 3; ++k) d[k] -= edge[k] * std::round(d[k] / edge[k]);
        worst_position = std::max(worst_position, norm(d));
      }
    }
    return std::pair{worst_force, worst_position};
  };
  // At the start only the order of the ~6 contact sums differs: a few ulps of the contact forces,
  // which nearly cancel in the net force (1.0e-13 of the largest net force measured).
  const auto [force_at_start, position_at_start] = worst_differences();
  EXPECT_LT(force_at_start, 1e-12);
  EXPECT_EQ(position_at_start, 0.0);
  // 200 steps on, the packing's dynamics has amplified that round-off (2.4e-11 measured), still
  // far below any physical difference.
  for (int s = 0; s < 200; ++s) one.advance(), eight.advance();
  EXPECT_EQ(eight.contact_count(), 8 * one.contact_count());
  const auto [force_after, position_after] = worst_differences();
  EXPECT_LT(force_after, 1e-9);
  EXPECT_LT(position_after, 1e-15);  // m, on 200 um spheres
}

TEST(ReplicatedWorkload, CopiesBelowOneAreRefused) {
  EXPECT_THROW(replicate_periodic(jammed_lattice(), 0), ConfigError);
}
