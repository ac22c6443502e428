// The thread count never changes the result: a periodic, frictional, damped assembly of a few
// thousand spheres (above the parallel threshold, so every parallel loop really runs on two
// threads) gives bit-identical positions, velocities, forces and torques with 1 and 2 OpenMP
// threads, over a run with many neighbour rebuilds.
#include <gtest/gtest.h>
#include <omp.h>

#include <random>

#include "support/models.hpp"
#include "util/parallel.hpp"

using namespace grainlab;
using namespace grainlab::test;

namespace {

constexpr double kEdge = 2.0e-3;  // m, periodic cell edge

Simulation periodic_assembly() {
  Simulation sim;
  sim.materials = {grain_material(0.3)};
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  const int per_edge = 16;  // 4096 particles
  const double spacing = kEdge / per_edge;
  for (int ix = 0; ix < per_edge; ++ix)
    for (int iy = 0; iy < per_edge; ++iy)
      for (int iz = 0; iz < per_edge; ++iz) {
        const Vec3 x{(ix + 0.5) * spacing, (iy + 0.5) * spacing, (iz + 0.5) * spacing};
        const double r = 0.5 * spacing * (0.96 + 0.08 * unit(rng));
        sim.particles.add(x, r, {2.0 * (unit(rng) - 0.5), 2.0 * (unit(rng) - 0.5), 2.0 * (unit(rng) - 0.5)},
                          {2000 * (unit(rng) - 0.5), 2000 * (unit(rng) - 0.5), 0}, 0, sim.materials[0].density);
      }
  sim.settings.local_damping = 0.1;
  sim.settings.time_step = 0.25 * rayleigh_time_step(0.48 * spacing, 2650, 12e9, 0.15);
  sim.settings.skin = 0.02 * spacing;
  PeriodicBox box;
  box.hi = {kEdge, kEdge, kEdge};
  sim.settings.periodic = box;
  return sim;
}

Simulation run_with_threads(int threads, int steps) {
  const int saved = omp_get_max_threads();
  omp_set_num_threads(threads);
  Simulation sim = periodic_assembly();
  sim.initialize();
  for (int s = 0; s < steps; ++s) sim.advance();
  omp_set_num_threads(saved);
  return sim;
}

}  // namespace

TEST(ThreadDeterminism, OneAndTwoThreadsAreBitIdentical) {
  const int steps = 400;
  const Simulation one = run_with_threads(1, steps);
  const Simulation two = run_with_threads(2, steps);
  std::printf("  %zu particles (parallel threshold %zu), %zu contacts, %zu listed pairs, %llu neighbour builds\n",
              two.particles.size(), kParallelThreshold, two.contact_count(), two.neighbors.pair_count(),
              static_cast<unsigned long long>(two.neighbors.build_count));
  ASSERT_GE(two.particles.size(), 2 * kParallelThreshold);
  EXPECT_GT(two.neighbors.pair_count(), kParallelThreshold);
  EXPECT_GT(two.contact_count(), 1000u);
  EXPECT_GT(two.neighbors.build_count, 5u);
  EXPECT_EQ(one.neighbors.build_count, two.neighbors.build_count);
  ASSERT_EQ(one.neighbors.partner, two.neighbors.partner);
  for (std::size_t i = 0; i < one.particles.size(); ++i) {
    ASSERT_EQ(one.particles.id[i], two.particles.id[i]) << "particle " << i;
    ASSERT_EQ(one.particles.position[i], two.particles.position[i]) << "particle " << i;
    ASSERT_EQ(one.particles.velocity[i], two.particles.velocity[i]) << "particle " << i;
    ASSERT_EQ(one.particles.angular_velocity[i], two.particles.angular_velocity[i]) << "particle " << i;
    ASSERT_EQ(one.particles.force[i], two.particles.force[i]) << "particle " << i;
    ASSERT_EQ(one.particles.torque[i], two.particles.torque[i]) << "particle " << i;
  }
  for (std::size_t k = 0; k < one.neighbors.pair_count(); ++k)
    ASSERT_EQ(one.neighbors.shear_force[k], two.neighbors.shear_force[k]) << "pair " << k;
}
