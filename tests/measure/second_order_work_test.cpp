// Nicot's particle-scale second-order work (paper eq. 2, docs/physics.md §6.2).
#include <gtest/gtest.h>

#include <cstdio>

#include "measure/second_order_work.hpp"
#include "support/models.hpp"

using namespace grainlab;
using namespace grainlab::test;

TEST(SecondOrderWork, SingleContactCompressedQuasiStaticallyIsPositive) {
  // Two spheres pushed together by dead loads that grow between the snapshots; heavily damped
  // so that each snapshot is (nearly) static.
  Simulation sim;
  sim.materials = {grain_material(0.3)};
  const double r = 1e-3;
  sim.particles.add({-r, 0, 0}, r, {}, {}, 0, 2650, {1.0, 0, 0});
  sim.particles.add({r, 0, 0}, r, {}, {}, 0, 2650, {-1.0, 0, 0});
  sim.settings.time_step = 0.1 * rayleigh_time_step(r, 2650, 12e9, 0.15);
  sim.settings.local_damping = 0.7;
  sim.settings.skin = 0.1 * r;
  sim.initialize();
  for (int s = 0; s < 20000; ++s) sim.advance();
  const WorkSnapshot before = take_work_snapshot(sim);
  sim.particles.applied_force[0].x = 2.0;
  sim.particles.applied_force[1].x = -2.0;
  for (int s = 0; s < 20000; ++s) sim.advance();
  const WorkSnapshot after = take_work_snapshot(sim);
  const SecondOrderWork w = second_order_work(before, after);
  std::printf("  single contact: W2^P = %.4e J (contact %.4e, particle %.4e), normalised %.4f\n", w.particle_scale,
              w.contact_term, w.particle_term, w.normalized);
  EXPECT_GT(w.particle_scale, 0.0);
  EXPECT_GT(w.contact_term, 0.0);  // df.dl > 0: the contact was loaded
  EXPECT_EQ(w.paired_contacts, 1u);
  EXPECT_EQ(w.negative_fraction, 0.0);
  // The contact force went from 1 N to 2 N; dl is the change of overlap: contact term = dF d(delta).
  const double e_star = same_material_effective_youngs(sim.materials[0]);
  auto overlap = [&](double f) { return std::pow(3 * f / (4 * e_star * std::sqrt(0.5 * r)), 2.0 / 3.0); };
  EXPECT_NEAR(w.contact_term / (1.0 * (overlap(2.0) - overlap(1.0))), 1.0, 1e-3);
}
