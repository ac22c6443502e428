// The pair pass has two paths (contact/pair_forces.cpp): every listed pair through the contact
// law, or the touching pairs picked out first (contact/touching_pairs.hpp), for a loose list.
// Both must give the same bits: forces, torques, cross-pair sums, tangential histories (an open
// pair's dropped, a touching pair's updated) and the Coulomb cap's dissipation. Checked on a
// sheared, frictional cloud of 3,000 grains, 28-52 % of its listed pairs touching, in several
// force blocks (so cross pairs occur and the last chunk of a block is short), in open space
// and in a periodic cell, with and without a dashpot, with one material and with two, at 1
// and 2 threads; and the share of touching pairs the picking path counts is the true one.
#include <gtest/gtest.h>

#include <cstdio>
#include <cstring>
#include <random>
#include <tuple>

#include "contact/pair_forces.hpp"
#include "support/models.hpp"

using namespace grainlab;
using namespace grainlab::test;

namespace {

struct Case {
  bool periodic, dashpot, two_materials;
};

// Grains of radii 80-120 um at a solid fraction of ~0.5, moving and spinning at random, run
// 60 steps (damped: in open space the overlaps of the random placement would blow the cloud
// apart) so that the touching pairs carry tangential histories.
Simulation cloud(const Case& c) {
  Simulation sim;
  sim.materials = {grain_material(0.3, c.dashpot ? 0.5 : 1.0)};
  if (c.two_materials) {
    Material rough = grain_material(0.6, c.dashpot ? 0.7 : 1.0);
    rough.name = "rough";
    rough.shear_modulus = 20e9;
    sim.materials.push_back(rough);
  }
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  const std::size_t n = 3000;
  const double mean_volume = 4.0 / 3.0 * M_PI * 1e-12;  // of a 100 um sphere
  const double edge = std::cbrt(n * mean_volume / 0.5);
  for (std::size_t i = 0; i < n; ++i) {
    const Vec3 x{edge * unit(rng), edge * unit(rng), edge * unit(rng)};
    const Vec3 v{unit(rng) - 0.5, unit(rng) - 0.5, unit(rng) - 0.5};
    const Vec3 w{1e3 * (unit(rng) - 0.5), 1e3 * (unit(rng) - 0.5), 1e3 * (unit(rng) - 0.5)};
    const std::uint16_t material = c.two_materials ? static_cast<std::uint16_t>(i % 2) : 0;
    sim.particles.add(x, 80e-6 + 40e-6 * unit(rng), v * 0.2, w, material, sim.materials[material].density);
  }
  if (c.periodic) {
    PeriodicBox box;
    box.hi = {edge, edge, edge};
    sim.settings.periodic = box;
  }
  sim.settings.time_step = 0.2 * rayleigh_time_step(80e-6, 2650, 12e9, 0.15);
  sim.settings.skin = 20e-6;
  sim.settings.local_damping = 0.5;
  sim.settings.threads = 1;
  sim.initialize();
  for (int s = 0; s < 60; ++s) sim.advance();
  // Then every grain moved by up to 2 um (a tenth of the skin: the list still holds), as in
  // a step: some contacts open with a history to drop, others close.
  for (Vec3& x : sim.particles.position) x += 2e-6 * Vec3{unit(rng) - 0.5, unit(rng) - 0.5, unit(rng) - 0.5};
  return sim;
}

struct PassResult {
  Particles particles;
  NeighborList list;
  double slip_work;
  double touching_share;
};

PassResult pair_pass(const Simulation& sim, bool pick_touching, int threads) {
  PassResult r{sim.particles, sim.neighbors, 0.0, 0.0};
  CrossPairForces cross;
  cross.touching_share = pick_touching ? 0.0 : 1.0;  // the share the path is chosen on
  r.slip_work = accumulate_pair_forces(r.particles, sim.pair_properties(), sim.settings.contact_law,
                                       sim.settings.time_step, r.list, cross, threads);
  r.touching_share = cross.touching_share;
  return r;
}

bool same_bits(double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; }
bool same_bits(const Vec3& a, const Vec3& b) { return same_bits(a.x, b.x) && same_bits(a.y, b.y) && same_bits(a.z, b.z); }

class TouchingPairs : public ::testing::TestWithParam<std::tuple<bool, bool, bool>> {};

}  // namespace

TEST_P(TouchingPairs, PickingThemGivesTheBitsOfResolvingEveryPair) {
  const Case c{std::get<0>(GetParam()), std::get<1>(GetParam()), std::get<2>(GetParam())};
  const Simulation sim = cloud(c);
  ASSERT_GE(sim.neighbors.block_count(), 3u);  // several blocks: cross pairs and short last chunks
  ASSERT_GT(sim.neighbors.cross_pair_count(), 100u);

  // The true share: the pairs the contact law finds touching at this configuration.
  PairContactResults contacts;
  evaluate_pair_contacts(sim.particles, sim.pair_properties(), sim.settings.contact_law, sim.neighbors, contacts, 1);
  std::size_t touching = 0, with_history = 0, opened = 0;
  for (std::size_t k = 0; k < contacts.touching.size(); ++k) {
    const bool history = !(sim.neighbors.shear_force[k] == Vec3{});
    touching += contacts.touching[k];
    with_history += contacts.touching[k] && history;
    opened += !contacts.touching[k] && history;
  }
  const double share = static_cast<double>(touching) / static_cast<double>(contacts.touching.size());
  std::printf("touching share %.3f of %zu listed pairs, %zu just opened with a history\n", share,
              contacts.touching.size(), opened);
  ASSERT_GT(share, 0.1);  // a loose list, with contacts enough to test anything
  ASSERT_LT(share, 0.7);
  ASSERT_GT(with_history, touching / 2);  // most contacts carry a history
  ASSERT_GT(opened, 20u);                  // and some that just opened still do

  for (const int threads : {1, 2}) {
    const PassResult every = pair_pass(sim, false, threads), picked = pair_pass(sim, true, threads);
    EXPECT_EQ(picked.touching_share, share);
    EXPECT_TRUE(same_bits(picked.slip_work, every.slip_work)) << picked.slip_work << " vs " << every.slip_work;
    EXPECT_GT(every.slip_work, 0.0);  // some contacts slide: the cap's branch is exercised
    for (std::size_t i = 0; i < sim.particles.size(); ++i) {
      ASSERT_TRUE(same_bits(picked.particles.force[i], every.particles.force[i])) << "force, particle " << i;
      ASSERT_TRUE(same_bits(picked.particles.torque[i], every.particles.torque[i])) << "torque, particle " << i;
    }
    for (std::size_t k = 0; k < sim.neighbors.pair_count(); ++k) {
      ASSERT_TRUE(same_bits(picked.list.shear_force[k], every.list.shear_force[k])) << "history, pair " << k;
      if (!contacts.touching[k]) {
        ASSERT_EQ(picked.list.shear_force[k], Vec3{}) << "open pair " << k;
      }
    }
  }
}

INSTANTIATE_TEST_SUITE_P(Paths, TouchingPairs,
                         ::testing::Combine(::testing::Bool(), ::testing::Bool(), ::testing::Bool()),
                         [](const auto& info) {
                           return std::string(std::get<0>(info.param) ? "Periodic" : "Open") +
                                  (std::get<1>(info.param) ? "Dashpot" : "Elastic") +
                                  (std::get<2>(info.param) ? "TwoMaterials" : "OneMaterial");
                         });
