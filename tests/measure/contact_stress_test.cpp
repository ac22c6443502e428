// The Love–Weber contact stress (docs/physics.md §5.1) in a periodic cell, against the analytic
// sigma = (1/V) sum_c f (x) l with l the minimum-image branch vector, |l| = R_i + R_j - delta,
// and f the Hertz force on j, F = 4/3 E* sqrt(R*) delta^{3/2} (contact/hertz_mindlin.hpp,
// docs/physics.md §1.3); and the unbalanced force ratio on configurations whose forces are known.
//
// Tolerances: the only error is round-off. Positions of about 1e-3 m carry ~1e-19 m of it,
// which is 5e-14 of the 2e-6 m overlap and 1e-13 of the force: 1e-12 relative is ten times that.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <optional>
#include <vector>

#include "measure/contact_stress.hpp"
#include "support/models.hpp"

using namespace grainlab;
using namespace grainlab::test;

namespace {

constexpr double kRadius = 1e-4;           // m
constexpr double kEdge = 1e-3;             // m, cell edge
constexpr double kOverlap = 2e-6;          // m
constexpr double kRelativeTolerance = 1e-12;  // round-off only (see above)

PeriodicBox cell(double edge_x = kEdge) {
  PeriodicBox box;
  box.lo = {0, 0, 0};
  box.hi = {edge_x, kEdge, kEdge};
  return box;
}

// Spheres of radius kRadius at `centres`, forces computed (no motion yet: no tangential force).
Simulation spheres(const std::vector<Vec3>& centres, const std::optional<PeriodicBox>& box,
                   const std::vector<Wall>& walls = {}) {
  Simulation sim;
  sim.materials = {grain_material(0.3)};
  for (const Vec3& x : centres) sim.particles.add(x, kRadius, {}, {}, 0, sim.materials[0].density);
  sim.walls = walls;
  sim.settings.time_step = 1e-8;
  sim.settings.skin = 1e-5;
  sim.settings.periodic = box;
  sim.initialize();
  return sim;
}

// Hertz normal force of two equal spheres of this material: R* = R/2, E* = G/(1-nu)
// (docs/physics.md §1.2), F = 4/3 E* sqrt(R*) delta^{3/2} (§1.3).
double hertz_pair_force(double overlap) {
  return (4.0 / 3.0) * same_material_effective_youngs(grain_material()) * std::sqrt(0.5 * kRadius) *
         std::pow(overlap, 1.5);
}

// sigma = F |l| n (x) n / V for one contact along the unit vector n.
Eigen::Matrix3d one_contact_stress(const Vec3& n, double force, double branch_length, double volume) {
  Eigen::Matrix3d s;
  for (int a = 0; a < 3; ++a)
    for (int b = 0; b < 3; ++b) s(a, b) = force * branch_length * n[a] * n[b] / volume;
  return s;
}

double max_abs_difference(const Eigen::Matrix3d& a, const Eigen::Matrix3d& b) { return (a - b).cwiseAbs().maxCoeff(); }

}  // namespace

TEST(ContactStress, PairAcrossAPeriodicFaceEqualsMinimumImageHertzStress) {
  const double volume = kEdge * kEdge * kEdge;  // m^3
  const double force = hertz_pair_force(kOverlap);
  const double branch_length = 2 * kRadius - kOverlap;  // |l| = R_i + R_j - delta
  const Vec3 directions[] = {{1, 0, 0}, {0, 0, 1}, {1, 2, 0}, {1, 1, 1}, {-1, 2, -3}};
  for (Vec3 n : directions) {
    n = n * (1.0 / norm(n));
    // The pair's midpoint on the cell corner (L, L, L): the centres, wrapped into the cell, lie
    // on opposite sides of every face n crosses; only the minimum image makes them touch.
    const Vec3 corner{kEdge, kEdge, kEdge};
    Simulation across = spheres({corner - n * (0.5 * branch_length), corner + n * (0.5 * branch_length)}, cell());
    const Vec3 raw = across.particles.position[1] - across.particles.position[0];
    ASSERT_GT(std::max({std::abs(raw.x), std::abs(raw.y), std::abs(raw.z)}), 0.5 * kEdge) << "pair not across a face";
    ASSERT_EQ(across.contact_count(), 1u);

    const ContactStressSums sums = contact_stress_sums(across);
    const Eigen::Matrix3d stress = stress_from_sums(sums.pairs, volume);
    const Eigen::Matrix3d expected = one_contact_stress(n, force, branch_length, volume);
    const double scale = expected.cwiseAbs().maxCoeff();
    std::printf("  n = (%.3f %.3f %.3f): |sigma - F|l| n(x)n / V|_max = %.3e Pa of %.6e Pa (tolerance %.1e Pa)\n", n.x,
                n.y, n.z, max_abs_difference(stress, expected), scale, kRelativeTolerance * scale);
    EXPECT_EQ(sums.pair_contacts, 1u);
    EXPECT_EQ(sums.wall_contacts, 0u);
    EXPECT_LE(max_abs_difference(stress, expected), kRelativeTolerance * scale);

    // The same pair inside the cell (translation invariance): the same stress.
    const Vec3 centre{0.5 * kEdge, 0.5 * kEdge, 0.5 * kEdge};
    Simulation inside = spheres({centre - n * (0.5 * branch_length), centre + n * (0.5 * branch_length)}, cell());
    const Eigen::Matrix3d stress_inside = stress_from_sums(contact_stress_sums(inside).pairs, volume);
    std::printf("    inside the cell: |sigma_inside - sigma_across|_max = %.3e Pa (tolerance %.1e Pa)\n",
                max_abs_difference(stress_inside, stress), kRelativeTolerance * scale);
    EXPECT_LE(max_abs_difference(stress_inside, stress), kRelativeTolerance * scale);
  }
}

// A closed force chain: five spheres in a row along x fill the periodic length exactly,
// L_x = 5 (2R - delta), so every sphere is squeezed by its two neighbours (one contact across
// the x faces). sigma_xx = 5 F (2R - delta) / V = F / (L_y L_z), the chain's force over the
// cell's cross-section; every other component is zero.
TEST(ContactStress, ClosedChainAcrossThePeriodicCellCarriesForceOverCrossSection) {
  constexpr int kSpheres = 5;
  const double spacing = 2 * kRadius - kOverlap;
  const double length_x = kSpheres * spacing;
  std::vector<Vec3> centres;
  for (int k = 0; k < kSpheres; ++k) centres.push_back({(k + 0.5) * spacing, 0.5 * kEdge, 0.5 * kEdge});
  Simulation chain = spheres(centres, cell(length_x));
  ASSERT_EQ(chain.contact_count(), static_cast<std::size_t>(kSpheres));  // 4 inside + 1 across the x faces

  const double volume = length_x * kEdge * kEdge;
  const Eigen::Matrix3d stress = stress_from_sums(contact_stress_sums(chain).pairs, volume);
  const double expected_xx = hertz_pair_force(kOverlap) / (kEdge * kEdge);  // F / (L_y L_z), Pa
  Eigen::Matrix3d expected = Eigen::Matrix3d::Zero();
  expected(0, 0) = expected_xx;
  std::printf("  chain of %d: sigma_xx = %.9e Pa, F/(L_y L_z) = %.9e Pa; |sigma - expected|_max = %.3e Pa "
              "(tolerance %.1e Pa)\n",
              kSpheres, stress(0, 0), expected_xx, max_abs_difference(stress, expected),
              kRelativeTolerance * expected_xx);
  EXPECT_LE(max_abs_difference(stress, expected), kRelativeTolerance * expected_xx);
  const StressInvariants inv = invariants(stress);  // axis z: sigma_a = 0, sigma_r = sigma_xx / 2
  EXPECT_NEAR(inv.mean, expected_xx / 3, kRelativeTolerance * expected_xx);
  EXPECT_NEAR(inv.deviator, -expected_xx / 2, kRelativeTolerance * expected_xx);
}

// Unbalanced force ratio = mean |resultant| / mean contact normal force (PFC), particle and wall
// contacts alike.
TEST(ContactStress, UnbalancedForceRatioOfKnownConfigurations) {
  // Three spheres in a row in open space, overlaps delta_1 = 2 um (A-B) and delta_2 = 1 um (B-C):
  // resultants F_1 (A), F_1 - F_2 (B), F_2 (C), mean 2 F_1 / 3; mean contact force (F_1 + F_2)/2;
  // ratio (4/3) F_1 / (F_1 + F_2) = (4/3) / (1 + 2^{-3/2}) = 0.98504.
  const double overlap_1 = 2e-6, overlap_2 = 1e-6;
  const Vec3 a{0, 0, 0}, b{2 * kRadius - overlap_1, 0, 0}, c{b.x + 2 * kRadius - overlap_2, 0, 0};
  Simulation row = spheres({a, b, c}, std::nullopt);
  ASSERT_EQ(row.contact_count(), 2u);
  const double f1 = hertz_pair_force(overlap_1), f2 = hertz_pair_force(overlap_2);
  const double expected_row = (4.0 / 3.0) * f1 / (f1 + f2);
  const double ratio_row = unbalanced_force_ratio(row);
  std::printf("  row of 3: ratio %.12f, expected %.12f (tolerance %.0e)\n", ratio_row, expected_row,
              kRelativeTolerance);
  EXPECT_NEAR(ratio_row, expected_row, kRelativeTolerance);

  // The closed periodic chain: every sphere pushed equally from both sides, ratio 0 (round-off
  // of two opposite forces of ~0.4 N, 1e-16 of them).
  constexpr int kSpheres = 5;
  const double spacing = 2 * kRadius - kOverlap;
  std::vector<Vec3> centres;
  for (int k = 0; k < kSpheres; ++k) centres.push_back({(k + 0.5) * spacing, 0.5 * kEdge, 0.5 * kEdge});
  Simulation chain = spheres(centres, cell(kSpheres * spacing));
  const double ratio_chain = unbalanced_force_ratio(chain);
  std::printf("  balanced chain: ratio %.3e, expected 0 (tolerance %.0e)\n", ratio_chain, kRelativeTolerance);
  EXPECT_NEAR(ratio_chain, 0.0, kRelativeTolerance);

  // One sphere pressed onto a plane wall: resultant = the wall force, one contact: ratio 1.
  Simulation on_wall = spheres({{0, 0, kRadius - kOverlap}}, std::nullopt, {plane_wall({0, 0, 0}, {0, 0, 1})});
  const double ratio_wall = unbalanced_force_ratio(on_wall);
  std::printf("  sphere on a wall: ratio %.12f, expected 1 (tolerance %.0e)\n", ratio_wall, kRelativeTolerance);
  EXPECT_NEAR(ratio_wall, 1.0, kRelativeTolerance);

  // No contact at all: defined as 0.
  EXPECT_EQ(unbalanced_force_ratio(spheres({{0, 0, 0}, {3 * kRadius, 0, 0}}, std::nullopt)), 0.0);
}
