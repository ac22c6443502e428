// A reader at every step (the periodic cell's servo) takes the pair pass's own sums instead of
// evaluating every contact again (Simulation::keep_pair_stress_sums, contact/pair_stress_sums.hpp):
// the pass sums the touching pairs' f (x) l and k_n (n_k l_k)^2 in list order while it resolves
// them: on one thread all of them, in parallel those of the first thread's blocks, and it stores
// the other blocks' terms to add them after (contact/pair_stress_terms-inl.hpp, four pairs at a
// time above the baseline level). Expected, tolerance 0: the same bits as the contact view's sum
// (scalar) over a fresh evaluation, at every SIMD level this CPU runs, at 1, 2 and 3 threads, on
// both paths of the pass (every listed pair, or the touching ones picked first), with the moment
// law, a dashpot and two materials, in a deforming cell; and the whole run stays the run without it.
#include <gtest/gtest.h>

#include <cstdio>
#include <cstring>
#include <string>

#include "contact/pair_forces.hpp"
#include "engine/contact_view.hpp"
#include "support/assemblies.hpp"
#include "util/simd_level.hpp"

using namespace grainlab;
using namespace grainlab::test;

namespace {

struct Variant {
  const char* name;
  bool rolling, dashpot, two_materials;
};

constexpr Variant kVariants[] = {{"plain", false, false, false},
                                 {"rolling resistance", true, false, false},
                                 {"dashpot, two materials", false, true, true},
                                 {"all three", true, true, true}};

// The 4,096-sphere assembly of the determinism tests (about half its listed pairs touch: the
// pass picks the touching pairs, and resolves every pair at its recounts), squeezed along x.
Simulation deforming_cell(const Variant& v, int threads) {
  Simulation sim = periodic_assembly();
  sim.settings.periodic->velocity_gradient = {-40.0, 20.0, 20.0};  // 1/s
  if (v.dashpot) sim.materials[0] = grain_material(0.3, 0.7);
  if (v.two_materials) {
    Material rough = grain_material(0.6, v.dashpot ? 0.5 : 1.0);
    rough.name = "rough";
    rough.shear_modulus = 20e9;
    sim.materials.push_back(rough);
    for (std::size_t i = 0; i < sim.particles.size(); i += 2) sim.particles.material[i] = 1;
  }
  if (v.rolling) sim = with_rolling_resistance(sim);
  sim.settings.threads = threads;
  return sim;
}

PairStressSums view_sums(const Simulation& sim) {
  PairStressSums s;
  ContactView(sim).for_each_pair_force([&](const Vec3& l, const Vec3& f, double k) { s.add(l, f, k); });
  return s;
}

void expect_same_sums(const PairStressSums& a, const PairStressSums& b, const std::string& where) {
  EXPECT_EQ(a.contacts, b.contacts) << where;
  EXPECT_EQ(std::memcmp(a.force_branch, b.force_branch, sizeof a.force_branch), 0) << where;
  EXPECT_EQ(std::memcmp(a.normal_stiffness, b.normal_stiffness, sizeof a.normal_stiffness), 0) << where;
}

// Restores the level the process had.
struct LevelScope {
  SimdLevel saved = simd_level();
  ~LevelScope() { set_simd_level(saved); }
};

}  // namespace

// The pass itself, called on a model after 120 steps, at 1 thread and in parallel at 2 and 3
// (where the first thread's share of the blocks, summed as it goes, changes from call to call),
// at every level: it fills the sums with the view's bits.
TEST(PassStressSums, AreTheViewsBitsAtEveryLevelAndThreadCount) {
  LevelScope scope;
  std::uint64_t stored_anywhere = 0;
  for (const Variant& v : kVariants)
    for (const bool pick_touching : {false, true}) {
      Simulation sim = deforming_cell(v, 1);
      sim.initialize();
      for (int s = 0; s < 120; ++s) sim.advance();
      const std::string where = std::string(v.name) + (pick_touching ? ", touching pairs picked" : ", every pair");
      for (const SimdLevel level : supported_simd_levels())
        for (const int threads : {1, 2, 3}) {
          set_simd_level(level);
          Particles particles = sim.particles;
          NeighborList list = sim.neighbors;
          CrossPairForces cross;
          cross.touching_share = pick_touching ? 0.0 : 1.0;  // the share the path is chosen on
          PairStressSums sums;
          accumulate_pair_forces(particles, sim.pair_properties(), sim.settings.contact_law, sim.settings.time_step,
                                 list, cross, threads, &sums);
          // The fresh evaluation of what the pass left: its positions and its updated history.
          Simulation after = sim;
          after.particles = particles, after.neighbors = list;
          after.invalidate_pair_results();
          const std::string at =
              where + ", " + simd_level_name(level) + ", " + std::to_string(threads) + " thread(s)";
          ASSERT_TRUE(sums.filled) << at;
          expect_same_sums(sums, view_sums(after), at);
          EXPECT_GT(sums.contacts, 3000u) << at;  // 4,096 spheres, about 5 contacts each
          if (threads > 1) {  // it ran in parallel: the blocks past the first thread's share stored their terms
            ASSERT_GT(cross.block_stress_terms.size(), 1u) << at;
            std::uint64_t stored = 0;
            for (const std::uint32_t c : cross.block_stress_terms) stored += c;
            stored_anywhere += stored;
            std::printf("  %s: %llu of %llu contacts' terms stored\n", at.c_str(),
                        static_cast<unsigned long long>(stored), static_cast<unsigned long long>(sums.contacts));
          }
        }
    }
  // Which blocks the first thread takes depends on timing, but over these 48 parallel calls the
  // other threads stored terms (the stored path really ran).
  EXPECT_GT(stored_anywhere, 0u);
}

// In the step loop: the sums a reader gets at each step are those of a fresh evaluation, at 1
// and 2 threads; and keeping them changes nothing of the run (every array, bit for bit).
TEST(PassStressSums, AReaderAtEveryStepGetsTheFreshValuesAndTheRunIsUnchanged) {
  for (const Variant& v : kVariants)
    for (const int threads : {1, 2}) {
      Simulation kept = deforming_cell(v, threads), plain = deforming_cell(v, threads);
      kept.keep_pair_stress_sums = true;
      kept.initialize(), plain.initialize();
      const std::string where = std::string(v.name) + ", " + std::to_string(threads) + " thread(s)";
      for (int s = 0; s < 150; ++s) {
        const PairStressSums from_the_step = kept.pair_stress_sums();
        if (s % 10 == 0) {
          Simulation fresh = kept;
          fresh.invalidate_pair_results();
          expect_same_sums(from_the_step, fresh.pair_stress_sums(), where + ", step " + std::to_string(s));
          expect_same_sums(from_the_step, view_sums(fresh), where + ", step " + std::to_string(s));
        }
        kept.advance(), plain.advance();
      }
      expect_bit_identical(kept, plain);
      std::printf("  %s: %zu contacts, %llu neighbour builds\n", where.c_str(), kept.contact_count(),
                  static_cast<unsigned long long>(kept.neighbors.build_count));
    }
}

// Without the flag the sums are the view's, summed on first use after each step: a reader gets
// the current step's, never those of an earlier one.
TEST(PassStressSums, WithoutTheFlagEachStepsSumsAreFresh) {
  for (const int threads : {1, 2}) {
    Simulation sim = deforming_cell(kVariants[0], threads);
    sim.initialize();
    for (int s = 0; s < 30; ++s) {
      const PairStressSums read = sim.pair_stress_sums();
      if (s % 10 == 0) expect_same_sums(read, view_sums(sim), "step " + std::to_string(s));
      sim.advance();
      const PairStressSums next = sim.pair_stress_sums();
      // The cell deforms at every step: the stress changes.
      EXPECT_NE(std::memcmp(read.force_branch, next.force_branch, sizeof read.force_branch), 0) << "step " << s;
    }
  }
}
