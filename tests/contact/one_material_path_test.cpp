// The pair loop takes a faster path when every listed pair has the same contact properties:
// all particles of one material, whatever other materials the model has for its walls
// (contact/pair_forces.cpp, uniform_properties). It must give the bits of the general path,
// which looks up each pair's properties in the table.
#include <gtest/gtest.h>

#include <random>

#include "support/models.hpp"

using namespace grainlab;
using namespace grainlab::test;

namespace {

// A damped, frictional cluster of 125 grains pressed together (radii 5 % above half the
// spacing), with a second material in the table (a wall material: stiffer, rougher). With
// `stranger`, one more particle of that material far from the cluster touches nothing but
// sends every pair through the general path.
Simulation cluster(bool stranger) {
  Simulation sim;
  Material wall = grain_material(0.5);
  wall.name = "wall";
  wall.shear_modulus = 30e9;
  sim.materials = {grain_material(0.3), wall};
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  const double spacing = 2e-4;
  for (int ix = 0; ix < 5; ++ix)
    for (int iy = 0; iy < 5; ++iy)
      for (int iz = 0; iz < 5; ++iz) {
        const Vec3 x{ix * spacing, iy * spacing, iz * spacing};
        const double r = 0.5 * spacing * (1.02 + 0.06 * unit(rng));
        sim.particles.add(x, r, {}, {}, 0, sim.materials[0].density);
      }
  if (stranger) sim.particles.add({1e-2, 1e-2, 1e-2}, 1e-4, {}, {}, 1, sim.materials[1].density);
  sim.settings.local_damping = 0.1;
  sim.settings.time_step = 0.2 * rayleigh_time_step(0.5 * spacing, 2650, 12e9, 0.15);
  sim.settings.skin = 0.05 * spacing;
  sim.initialize();
  return sim;
}

}  // namespace

TEST(OneMaterialPath, GivesTheBitsOfTheGeneralPath) {
  Simulation one = cluster(false), general = cluster(true);
  std::size_t contacts = 0;
  for (int s = 0; s < 400; ++s) {
    one.advance();
    general.advance();
    contacts = std::max(contacts, one.contact_count());
  }
  EXPECT_GT(contacts, 200u);  // the cluster is pressed together: most face neighbours touch
  EXPECT_GT(one.friction_dissipation, 0.0);  // and slides
  for (std::size_t i = 0; i < one.particles.size(); ++i) {
    ASSERT_EQ(one.particles.position[i], general.particles.position[i]) << "particle " << i;
    ASSERT_EQ(one.particles.velocity[i], general.particles.velocity[i]) << "particle " << i;
    ASSERT_EQ(one.particles.angular_velocity[i], general.particles.angular_velocity[i]) << "particle " << i;
    ASSERT_EQ(one.particles.force[i], general.particles.force[i]) << "particle " << i;
  }
}
