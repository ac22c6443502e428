// An undamped, frictionless cloud in a closed box keeps its total energy (docs/physics.md §10 check iii).
#include <gtest/gtest.h>

#include <cstdio>
#include <random>

#include "support/models.hpp"

using namespace grainlab;
using namespace grainlab::test;

TEST(EnergyConservation, FrictionlessCloudInClosedBoxOver100kSteps) {
  Simulation sim;
  sim.materials = {grain_material(/*friction=*/0.0)};
  const double box = 6e-3;  // m, cube [0, box]^3
  std::mt19937_64 rng(42);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  // 64 spheres of radius 0.30–0.45 mm on a lattice, random velocity components up to 2 m/s.
  for (int ix = 0; ix < 4; ++ix)
    for (int iy = 0; iy < 4; ++iy)
      for (int iz = 0; iz < 4; ++iz) {
        const Vec3 x{(ix + 0.5) * box / 4, (iy + 0.5) * box / 4, (iz + 0.5) * box / 4};
        const double r = 0.3e-3 + 0.15e-3 * unit(rng);
        const Vec3 v{4 * (unit(rng) - 0.5), 4 * (unit(rng) - 0.5), 4 * (unit(rng) - 0.5)};  // up to 2 m/s
        sim.particles.add(x, r, v, {}, 0, sim.materials[0].density);
      }
  sim.walls = {plane_wall({0, 0, 0}, {1, 0, 0}), plane_wall({box, 0, 0}, {-1, 0, 0}),
               plane_wall({0, 0, 0}, {0, 1, 0}), plane_wall({0, box, 0}, {0, -1, 0}),
               plane_wall({0, 0, 0}, {0, 0, 1}), plane_wall({0, 0, box}, {0, 0, -1})};
  sim.settings.time_step = 0.1 * rayleigh_time_step(0.3e-3, 2650, 12e9, 0.15);
  sim.settings.skin = 0.05e-3;
  sim.initialize();
  const double e0 = sim.kinetic_energy() + sim.elastic_energy();
  double worst = 0.0;
  std::uint64_t contacts_seen = 0;
  for (int s = 0; s < 100000; ++s) {
    sim.advance();
    contacts_seen += sim.contact_count();
    for (const Wall& w : sim.walls) contacts_seen += w.contact_count;
    const double e = sim.kinetic_energy() + sim.elastic_energy();
    worst = std::max(worst, std::abs(e / e0 - 1.0));
  }
  std::printf("  energy: max |E/E0 - 1| = %.3e over %llu steps, %llu contact-steps, %llu neighbour builds\n", worst,
              static_cast<unsigned long long>(sim.step), static_cast<unsigned long long>(contacts_seen),
              static_cast<unsigned long long>(sim.neighbors.build_count));
  EXPECT_GT(contacts_seen, 10000u);              // the particles really collided, many times
  EXPECT_GT(sim.neighbors.build_count, 5u);
  EXPECT_LT(worst, 2e-4);  // total (kinetic + elastic): the issue asks 0.1 %; leapfrog at dt = 0.1 dt_R holds 0.02 %
}

TEST(Health, BlowUpIsReportedWithStepParticleCauseAndRemedy) {
  // Two spheres driven into each other far too fast for the time step (20x the Rayleigh step).
  Simulation sim;
  sim.materials = {grain_material(0.3)};
  const double r = 1e-4;
  sim.particles.add({-r, 0, 0}, r, {50, 0, 0}, {}, 0, 2650);
  sim.particles.add({r, 0, 0}, r, {-50, 0, 0}, {}, 0, 2650);
  sim.settings.time_step = 20 * rayleigh_time_step(r, 2650, 12e9, 0.15);
  sim.settings.skin = 0.1 * r;
  sim.initialize();
  EXPECT_EQ(sim.check_health(), "");
  std::string problem;
  for (int s = 0; s < 1000 && problem.empty(); ++s) {
    sim.advance();
    problem = sim.check_health();
  }
  std::printf("  %s\n", problem.c_str());
  ASSERT_FALSE(problem.empty());
  EXPECT_NE(problem.find("step "), std::string::npos);
  EXPECT_NE(problem.find("particle"), std::string::npos);
  EXPECT_NE(problem.find("time step"), std::string::npos);
}
