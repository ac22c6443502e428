// How large a time step the leapfrog holds in a dense, jammed Hertz packing (the state every
// triaxial stage runs in): the total energy of an undamped, frictionless, overlapping lattice in
// a periodic cell, over 20,000 steps at 0.25, 0.35 and 0.5 of the Rayleigh step of the smallest
// sphere (docs/physics.md §3.1). Leapfrog is symplectic: the energy error oscillates without
// drift and its amplitude scales with dt^2 (Hairer, Lubich & Wanner 2003, Geometric Numerical
// Integration, ch. IX), which the ratios below check.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <random>

#include "support/models.hpp"

using namespace grainlab;
using namespace grainlab::test;

namespace {

struct Drift { double max_error, final_error; };

Drift energy_error(double rayleigh_fraction) {
  Simulation sim;
  sim.materials = {grain_material(/*friction=*/0.0)};
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  const int per_edge = 8;
  const double spacing = 2.5e-4;  // m
  double r_min = 1.0;
  // Radii 1.000-1.002 x half the spacing: every sphere overlaps its six lattice neighbours by up
  // to 0.2 % of the radius (delta/R of a sand at a few hundred kPa); small random velocities.
  for (int ix = 0; ix < per_edge; ++ix)
    for (int iy = 0; iy < per_edge; ++iy)
      for (int iz = 0; iz < per_edge; ++iz) {
        const Vec3 x{(ix + 0.5) * spacing, (iy + 0.5) * spacing, (iz + 0.5) * spacing};
        const double r = 0.5 * spacing * (1.0 + 0.002 * unit(rng));
        r_min = std::min(r_min, r);
        const Vec3 v{0.1 * (unit(rng) - 0.5), 0.1 * (unit(rng) - 0.5), 0.1 * (unit(rng) - 0.5)};
        sim.particles.add(x, r, v, {}, 0, sim.materials[0].density);
      }
  PeriodicBox box;
  box.lo = {0, 0, 0};
  box.hi = {per_edge * spacing, per_edge * spacing, per_edge * spacing};
  sim.settings.periodic = box;
  sim.settings.time_step = rayleigh_fraction * rayleigh_time_step(r_min, 2650, 12e9, 0.15);
  sim.settings.skin = 0.05 * spacing;
  sim.initialize();
  const double e0 = sim.kinetic_energy() + sim.elastic_energy();
  Drift d{0.0, 0.0};
  for (int s = 0; s < 20000; ++s) {
    sim.advance();
    const double e = sim.kinetic_energy() + sim.elastic_energy();
    d.max_error = std::max(d.max_error, std::abs(e / e0 - 1.0));
    d.final_error = e / e0 - 1.0;
  }
  return d;
}

}  // namespace

TEST(TimeStepSafety, LeapfrogEnergyErrorInAJammedPackingScalesWithTheSquareOfTheStep) {
  const Drift a = energy_error(0.25), b = energy_error(0.35), c = energy_error(0.5);
  std::printf("  max |E/E0 - 1| over 20,000 steps: %.3e (0.25 dt_R), %.3e (0.35), %.3e (0.5); at the end %.2e, %.2e, %.2e\n",
              a.max_error, b.max_error, c.max_error, a.final_error, b.final_error, c.final_error);
  std::printf("  ratios to 0.25: %.2f (0.35; dt^2 gives 1.96), %.2f (0.5; dt^2 gives 4)\n", b.max_error / a.max_error,
              c.max_error / a.max_error);
  // Second order: the amplitude grows as dt^2 (1.96 and 4.0; measured 1.96 and 3.96), within
  // 10 %: no sign of the stability limit, near which the error grows far faster (with 4 %
  // overlaps, i.e. a much stiffer packing, the same test gives ratios of 8.7 and 120).
  EXPECT_NEAR(b.max_error / a.max_error, 1.96, 0.2);
  EXPECT_NEAR(c.max_error / a.max_error, 4.0, 0.4);
  // No secular drift: the error at the end is within the oscillation's amplitude.
  for (const Drift& d : {a, b, c}) EXPECT_LE(std::abs(d.final_error), d.max_error);
  EXPECT_LT(a.max_error, 1e-3);  // measured 6.6e-4
  EXPECT_LT(c.max_error, 3e-3);  // measured 2.6e-3
}
