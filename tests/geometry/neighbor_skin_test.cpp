// The Verlet skin changes when the list is rebuilt, never the result: forces and
// trajectories are bit-identical with skin 0 (rebuild every step) and the default skin.
#include <gtest/gtest.h>

#include <algorithm>
#include <random>

#include "geometry/verlet_skin.hpp"
#include "support/models.hpp"

using namespace grainlab;
using namespace grainlab::test;

namespace {

// A frictional, damped assembly falling under gravity into a cylinder closed by a floor
// plane, with spin: many contacts open and close and history is carried across rebuilds.
Simulation falling_assembly(double skin) {
  Simulation sim;
  sim.materials = {grain_material(0.3), grain_material(0.2)};
  sim.materials[1].name = "wall";
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  const double r0 = 0.2e-3;
  for (int ix = -3; ix <= 3; ++ix)
    for (int iy = -3; iy <= 3; ++iy)
      for (int iz = 0; iz < 6; ++iz) {
        const Vec3 x{ix * 2.1 * r0, iy * 2.1 * r0, (iz + 0.6) * 2.1 * r0};
        if (x.x * x.x + x.y * x.y > std::pow(3.2 * 2.1 * r0, 2)) continue;
        const double r = r0 * (0.85 + 0.15 * unit(rng));
        // Spin drawn before velocity, each in a statement of its own: as function arguments
        // their order of evaluation is up to the compiler (GCC's order kept).
        const Vec3 w{1000 * (unit(rng) - 0.5), 0, 0};
        const Vec3 v{1.0 * (unit(rng) - 0.5), 1.0 * (unit(rng) - 0.5), -2.0};
        sim.particles.add(x, r, v, w, 0, sim.materials[0].density);
      }
  Wall floor = plane_wall({0, 0, 0}, {0, 0, 1}, 1);
  Wall cylinder;
  cylinder.type = WallType::cylinder;
  cylinder.radius = 3.6 * 2.1 * r0;
  cylinder.radius_rate = -0.3;  // closing: a moving wall too
  cylinder.material = 1;
  sim.walls = {floor, cylinder};
  sim.settings.gravity = {0, 0, -9.81};
  sim.settings.local_damping = 0.1;
  sim.settings.time_step = 0.2 * rayleigh_time_step(0.85 * r0, 2650, 12e9, 0.15);
  sim.settings.skin = skin;
  sim.initialize();
  return sim;
}

}  // namespace

TEST(NeighborSkin, ZeroSkinAndDefaultSkinAreBitIdentical) {
  Simulation every_step = falling_assembly(0.0);
  Simulation with_skin = falling_assembly(0.2 * 0.2e-3);
  const int steps = 10000;
  std::uint64_t contact_steps = 0;
  for (int s = 0; s < steps; ++s) {
    every_step.advance();
    with_skin.advance();
    contact_steps += with_skin.contact_count();
  }
  std::printf("  %zu particles, %llu contact-steps, %zu contacts at the end; builds: skin 0 -> %llu, skin 0.04 mm -> %llu\n",
              with_skin.particles.size(), static_cast<unsigned long long>(contact_steps), with_skin.contact_count(),
              static_cast<unsigned long long>(every_step.neighbors.build_count),
              static_cast<unsigned long long>(with_skin.neighbors.build_count));
  EXPECT_GT(contact_steps, 100000u);  // contacts lasting across many rebuilds
  EXPECT_GT(with_skin.contact_count(), 30u);
  EXPECT_GT(with_skin.neighbors.build_count, 20u);                  // many rebuilds with the skin
  EXPECT_GT(every_step.neighbors.build_count, 9000u);               // every step without it
  for (std::size_t i = 0; i < with_skin.particles.size(); ++i) {
    ASSERT_EQ(every_step.particles.position[i], with_skin.particles.position[i]) << "particle " << i;
    ASSERT_EQ(every_step.particles.velocity[i], with_skin.particles.velocity[i]) << "particle " << i;
    ASSERT_EQ(every_step.particles.angular_velocity[i], with_skin.particles.angular_velocity[i]) << "particle " << i;
    ASSERT_EQ(every_step.particles.force[i], with_skin.particles.force[i]) << "particle " << i;
    ASSERT_EQ(every_step.particles.torque[i], with_skin.particles.torque[i]) << "particle " << i;
  }
  for (std::size_t w = 0; w < with_skin.walls.size(); ++w) {
    EXPECT_EQ(every_step.walls[w].force, with_skin.walls[w].force);
    EXPECT_GT(with_skin.walls[w].contact_count, 0u);
  }
}

// The adaptive skin (geometry/verlet_skin.hpp): s* = sqrt(B/a d_min w), w = s_prev / n_prev.
TEST(NeighborSkin, AdaptiveSkinBalancesBuildsAgainstListedPairs) {
  const double d_min = 80e-6, lo = 0.005 * d_min, hi = 0.1 * d_min;
  // 1.2 um lasting 200 steps: w = 6e-9 m/step, s* = sqrt(3 * 80e-6 * 6e-9) = 1.2 um (steady).
  EXPECT_NEAR(next_verlet_skin(1.2e-6, 200, d_min, lo, hi), 1.2e-6, 1e-12);
  // A list 4x shorter-lived doubles the skin; 4x longer-lived halves it (square root).
  EXPECT_NEAR(next_verlet_skin(1.2e-6, 50, d_min, lo, hi), 2.4e-6, 1e-12);
  EXPECT_NEAR(next_verlet_skin(1.2e-6, 800, d_min, lo, hi), 0.6e-6, 1e-12);
  EXPECT_EQ(next_verlet_skin(1.2e-6, 1, d_min, lo, hi), hi);        // fast motion: the largest
  EXPECT_EQ(next_verlet_skin(1.2e-6, 1000000, d_min, lo, hi), lo);  // at rest: the smallest
  EXPECT_EQ(next_verlet_skin(1.2e-6, 0, d_min, lo, hi), hi);
}

TEST(NeighborSkin, AdaptiveSkinChangesTheSkinAndNotTheResult) {
  const double r0 = 0.2e-3;
  Simulation every_step = falling_assembly(0.0);
  Simulation adaptive = falling_assembly(0.4 * r0);
  adaptive.settings.min_skin = 0.002 * r0;
  double smallest = adaptive.settings.skin, largest = 0.0;
  for (int s = 0; s < 10000; ++s) {
    every_step.advance();
    adaptive.advance();
    smallest = std::min(smallest, adaptive.neighbors.skin);
    largest = std::max(largest, adaptive.neighbors.skin);
  }
  std::printf("  adaptive skin between %.3g and %.3g um over 10,000 steps (range %.3g-%.3g um), %llu builds\n",
              smallest * 1e6, largest * 1e6, adaptive.settings.min_skin * 1e6, adaptive.settings.skin * 1e6,
              static_cast<unsigned long long>(adaptive.neighbors.build_count));
  EXPECT_GE(smallest, adaptive.settings.min_skin);
  EXPECT_LE(largest, adaptive.settings.skin);
  EXPECT_LT(smallest, 0.5 * largest);  // it did adapt as the assembly came to rest
  for (std::size_t i = 0; i < adaptive.particles.size(); ++i) {
    ASSERT_EQ(every_step.particles.position[i], adaptive.particles.position[i]) << "particle " << i;
    ASSERT_EQ(every_step.particles.velocity[i], adaptive.particles.velocity[i]) << "particle " << i;
    ASSERT_EQ(every_step.particles.angular_velocity[i], adaptive.particles.angular_velocity[i]) << "particle " << i;
  }
  for (std::size_t w = 0; w < adaptive.walls.size(); ++w) EXPECT_EQ(every_step.walls[w].force, adaptive.walls[w].force);
}
