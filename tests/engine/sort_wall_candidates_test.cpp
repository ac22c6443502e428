// A spatial sort rebuilds the pair list and with it every particle's reference position for
// the Verlet check; the walls' candidate lists must be rebuilt with it. Otherwise a particle
// that drifts towards a wall by less than skin/2 between sorts never triggers a rebuild, never
// becomes a candidate of the wall, and sinks into it with no force: what the full-size
// triaxial specimen (33,480 spheres, sorted every 1,000 steps) showed at its lateral wall.
#include <gtest/gtest.h>

#include <cstdio>

#include "support/models.hpp"

using namespace grainlab;
using namespace grainlab::test;

TEST(SortWallCandidates, AParticleDriftingTowardsAWallAcrossSortsHitsIt) {
  Simulation sim;
  sim.materials = {grain_material(/*friction=*/0.0)};
  const double r = 1e-4, spacing = 3e-4;  // m; a lattice of spheres that never touch
  for (int ix = 0; ix < 16; ++ix)
    for (int iy = 0; iy < 16; ++iy)
      for (int iz = 0; iz < 16; ++iz)
        sim.particles.add({1e-3 + ix * spacing, iy * spacing, iz * spacing}, r, {}, {}, 0, sim.materials[0].density);
  ASSERT_GE(sim.particles.size(), kSortMinParticles);
  // One more sphere 2 skins from the wall x = 0, moving at 1 m/s towards it: 1e-8 m per step,
  // a tenth of the skin between two sorts.
  const double skin = 1e-5, gap = 2 * skin;
  sim.particles.add({r + gap, 2.5 * spacing, 2.5 * spacing}, r, {-1.0, 0.0, 0.0}, {}, 0, sim.materials[0].density);
  const std::size_t n = sim.particles.size();
  sim.walls = {plane_wall({0, 0, 0}, {1, 0, 0})};
  sim.settings.time_step = 1e-8;  // 0.06 of the Rayleigh step
  sim.settings.skin = skin;
  sim.settings.sort_every = 100;
  sim.initialize();
  double deepest = 0.0, final_vx = 0.0;
  for (int s = 0; s < 4000; ++s) {
    sim.advance();
    for (std::size_t i = 0; i < n; ++i)
      if (sim.particles.id[i] == n - 1) {
        deepest = std::max(deepest, r - sim.particles.position[i].x);
        final_vx = sim.particles.velocity[i].x;
      }
  }
  // Hertz impact on the wall at 1 m/s: delta_max = (15 m v^2 / (16 E* sqrt(R)))^(2/5), the wall
  // of the grain's own material, E* = G/(1-nu), R* = R (docs/physics.md §1.3); 0.35 um here.
  // Missed, the sphere passes the wall.
  const double m = sim.particles.mass[n - 1];
  const double e_star = 12e9 / (1 - 0.15);
  const double delta_max = std::pow(15.0 * m * 1.0 / (16.0 * e_star * std::sqrt(r)), 0.4);
  std::printf("  %llu sorts; deepest overlap %.3e m (Hertz: %.3e m); velocity after %.4f m/s\n",
              static_cast<unsigned long long>(sim.sort_count), deepest, delta_max, final_vx);
  EXPECT_GE(sim.sort_count, 30u);
  EXPECT_NEAR(deepest, delta_max, 0.02 * delta_max);
  EXPECT_NEAR(final_vx, 1.0, 1e-3);  // elastic rebound
}
