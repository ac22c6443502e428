// The contact view (engine/contact_view.hpp) against brute force: it visits exactly the
// touching pairs, once each, i < j, in list order, with the minimum-image branch vector, a unit
// normal from i to j and the force the engine holds for the pair; wall contacts with the
// contact point R - delta/2 from the centre along -n and a plane wall's own normal; the held
// visits add the pairs and wall candidates that keep a tangential history without touching.
//
// Tolerances: the view and the brute force below do the same arithmetic, so branch vectors and
// forces are compared exactly (tolerance 0). Unit lengths: 1e-15 (a few ulps of 1). Forces
// against Hertz from the same overlap: 1e-14 relative (the formula's round-off, a few ulps).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <map>
#include <random>
#include <utility>
#include <vector>

#include "engine/contact_view.hpp"
#include "support/models.hpp"

using namespace grainlab;
using namespace grainlab::test;

namespace {

constexpr double kUnitTolerance = 1e-15;
constexpr double kForceRelativeTolerance = 1e-14;

constexpr double kEdge = 1e-3;            // m, periodic cell edge
constexpr int kPerEdge = 4;
constexpr double kSpacing = kEdge / kPerEdge;  // 2.5e-4 m, lattice spacing
constexpr double kSkin = 2e-5;            // m

// A jittered 4 x 4 x 4 lattice in a periodic cell with radii 118-132 um: about half of the
// face neighbours touch (R_i + R_j > 250 um), the others are in the list (within the skin)
// without touching, and the lattice rows close across every face.
Simulation periodic_lattice() {
  Simulation sim;
  sim.materials = {grain_material(0.3)};
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  for (int ix = 0; ix < kPerEdge; ++ix)
    for (int iy = 0; iy < kPerEdge; ++iy)
      for (int iz = 0; iz < kPerEdge; ++iz) {
        const Vec3 jitter{unit(rng) - 0.5, unit(rng) - 0.5, unit(rng) - 0.5};
        const Vec3 x = Vec3{ix + 0.5, iy + 0.5, iz + 0.5} * kSpacing + jitter * 4e-6;
        sim.particles.add(x, 1.18e-4 + 1.4e-5 * unit(rng), {}, {}, 0, sim.materials[0].density);
      }
  sim.settings.time_step = 1e-8;
  sim.settings.skin = kSkin;
  PeriodicBox box;
  box.hi = {kEdge, kEdge, kEdge};
  sim.settings.periodic = box;
  sim.initialize();
  return sim;
}

using PairKey = std::pair<std::uint32_t, std::uint32_t>;

// Every touching pair i < j by brute force over all pairs, with its minimum-image branch vector.
std::map<PairKey, Vec3> touching_pairs_brute_force(const Simulation& sim) {
  const Particles& p = sim.particles;
  std::map<PairKey, Vec3> out;
  for (std::uint32_t i = 0; i < p.size(); ++i)
    for (std::uint32_t j = i + 1; j < p.size(); ++j) {
      const Vec3 branch = sim.settings.periodic->minimum_image(p.position[j] - p.position[i]);
      const double contact_distance = p.radius[i] + p.radius[j];
      if (norm2(branch) < contact_distance * contact_distance) out[{i, j}] = branch;
    }
  return out;
}

// F = 4/3 E* sqrt(R*) delta^{3/2} (docs/physics.md §1.3).
double hertz_force(double effective_radius, double overlap, const ContactProperties& c) {
  return (4.0 / 3.0) * c.effective_youngs * std::sqrt(effective_radius) * std::pow(overlap, 1.5);
}

}  // namespace

TEST(ContactView, VisitsEachTouchingPairOnceWithMinimumImageBranchAndEngineForce) {
  const Simulation sim = periodic_lattice();
  const Particles& p = sim.particles;
  const std::map<PairKey, Vec3> expected = touching_pairs_brute_force(sim);
  const PairContactResults& results = sim.pair_results();
  const ContactProperties& props = sim.pair_properties()(0, 0);

  std::map<PairKey, int> visits;
  PairKey previous{0, 0};
  bool first = true;
  std::size_t across_faces = 0;
  double worst_unit = 0, worst_force = 0;
  const ContactView view(sim);
  view.for_each_pair([&](const PairContact& c) {
    ++visits[{c.i, c.j}];
    EXPECT_LT(c.i, c.j);
    EXPECT_TRUE(first || (PairKey{c.i, c.j} > previous)) << "list order: ascending i, then j";
    previous = {c.i, c.j};
    first = false;
    EXPECT_TRUE(c.touching);
    const auto it = expected.find({c.i, c.j});
    ASSERT_NE(it, expected.end()) << c.i << "-" << c.j << " visited but not touching";
    EXPECT_EQ(c.branch, it->second) << "minimum image (exact)";
    const Vec3 raw = p.position[c.j] - p.position[c.i];
    if (std::max({std::abs(raw.x), std::abs(raw.y), std::abs(raw.z)}) > 0.5 * kEdge) ++across_faces;
    worst_unit = std::max(worst_unit, std::abs(norm(c.normal()) - 1.0));
    // The engine's own numbers for this slot (exact).
    ASSERT_LT(c.slot, results.force_on_j.size());
    EXPECT_EQ(c.force_on_j, results.force_on_j[c.slot]);
    EXPECT_EQ(c.torque_i, results.torque_i[c.slot]);
    EXPECT_EQ(c.torque_j, results.torque_j[c.slot]);
    EXPECT_EQ(c.overlap, results.overlap[c.slot]);
    EXPECT_EQ(c.normal_force, results.normal_force[c.slot]);
    // delta = R_i + R_j - |l|; the force on j is repulsive along n (f.n = F_n > 0), Hertz, and
    // has no tangential part (nothing has moved yet).
    const double ri = p.radius[c.i], rj = p.radius[c.j];
    EXPECT_NEAR(c.overlap, ri + rj - norm(c.branch), 1e-18);  // m (round-off of 1e-4 m lengths: 1e-20)
    const double hertz = hertz_force(ri * rj / (ri + rj), c.overlap, props);
    worst_force = std::max(worst_force, std::abs(dot(c.force_on_j, c.normal()) - hertz) / hertz);
    EXPECT_NEAR(c.normal_force, hertz, kForceRelativeTolerance * hertz);
    EXPECT_LE(norm(c.tangential_force()), kForceRelativeTolerance * hertz);
  });
  std::printf("  %zu touching pairs (brute force %zu, Simulation::contact_count %zu, %zu across a face); "
              "max ||n| - 1| = %.1e (tolerance %.0e); max |f.n - Hertz|/Hertz = %.1e (tolerance %.0e)\n",
              visits.size(), expected.size(), sim.contact_count(), across_faces, worst_unit, kUnitTolerance,
              worst_force, kForceRelativeTolerance);
  EXPECT_EQ(visits.size(), expected.size());
  for (const auto& [key, count] : visits) EXPECT_EQ(count, 1) << key.first << "-" << key.second;
  EXPECT_EQ(view.pair_count(), sim.contact_count());
  EXPECT_EQ(visits.size(), sim.contact_count());
  EXPECT_GT(across_faces, 0u) << "the lattice must close across the faces";
  EXPECT_GT(sim.neighbors.pair_count(), expected.size()) << "some listed pairs must not touch";
  EXPECT_LE(worst_unit, kUnitTolerance);
  EXPECT_LE(worst_force, kForceRelativeTolerance);
}

TEST(ContactView, HeldPairsAddListedPairsWithHistoryThatDoNotTouch) {
  Simulation sim = periodic_lattice();
  // A listed pair that does not touch, given a tangential history.
  const PairContactResults& before = sim.pair_results();
  std::uint32_t i = 0, j = 0;
  bool found = false;
  for (std::uint32_t a = 0; a < sim.particles.size() && !found; ++a)
    for (std::uint32_t k = sim.neighbors.row_start[a]; k < sim.neighbors.row_start[a + 1] && !found; ++k)
      if (!before.touching[k]) i = a, j = sim.neighbors.partner[k], found = true;
  ASSERT_TRUE(found);
  const Vec3 history{1e-3, -2e-3, 0.5e-3};  // N
  ASSERT_TRUE(sim.restore_pair_history(i, j, history));
  sim.invalidate_pair_results();

  const ContactView view(sim);
  std::size_t touching = 0, held = 0;
  view.for_each_pair([&](const PairContact&) { ++touching; });
  view.for_each_held_pair([&](const PairContact& c) {
    ++held;
    if (c.i == i && c.j == j) {
      EXPECT_FALSE(c.touching);
      EXPECT_EQ(c.shear_force, history);
      EXPECT_EQ(c.force_on_j, Vec3{});
      EXPECT_EQ(c.overlap, 0.0);
    } else {
      EXPECT_TRUE(c.touching);
    }
  });
  std::printf("  touching pairs %zu, held pairs %zu (expected touching + 1)\n", touching, held);
  EXPECT_EQ(touching, sim.contact_count());
  EXPECT_EQ(held, touching + 1);
}

namespace {

constexpr double kRadius = 1e-4;          // m
constexpr double kCylinderRadius = 1e-3;  // m

// Five spheres in a cylinder (axis z, radius 1 mm) on a floor (z = 0, normal +z) under an
// inclined plane (through (0, 0, 1.2 mm), normal (0.6, 0, -0.8)): one on the floor, one
// against the cylinder, one in the floor-cylinder corner, one under the inclined plane, one
// 5 um above the floor (a candidate that does not touch). No two spheres touch.
struct WallScene {
  Simulation sim;
  std::vector<std::pair<std::uint32_t, std::uint32_t>> touching;  // (wall, particle)
};

WallScene wall_scene() {
  WallScene s;
  Simulation& sim = s.sim;
  sim.materials = {grain_material(0.3)};
  const double density = sim.materials[0].density;
  const Vec3 inclined_normal{0.6, 0, -0.8};
  const Vec3 inclined_point{0, 0, 1.2e-3};
  auto at_angle = [](double radius, double degrees, double z) {
    const double a = degrees * M_PI / 180;
    return Vec3{radius * std::cos(a), radius * std::sin(a), z};
  };
  sim.particles.add({0, 0, kRadius - 2e-6}, kRadius, {}, {}, 0, density);                                 // floor
  sim.particles.add(at_angle(kCylinderRadius - kRadius + 1.5e-6, 30, 5e-4), kRadius, {}, {}, 0, density);  // cylinder
  sim.particles.add(at_angle(kCylinderRadius - kRadius + 1e-6, 200, kRadius - 3e-6), kRadius, {}, {}, 0, density);
  sim.particles.add(inclined_point + inclined_normal * (kRadius - 2.5e-6), kRadius, {}, {}, 0, density);   // inclined
  sim.particles.add({4e-4, 4e-4, kRadius + 5e-6}, kRadius, {}, {}, 0, density);                          // candidate
  sim.walls.push_back(plane_wall({0, 0, 0}, {0, 0, 1}));
  Wall cylinder;
  cylinder.type = WallType::cylinder;
  cylinder.radius = kCylinderRadius;
  sim.walls.push_back(cylinder);
  sim.walls.push_back(plane_wall(inclined_point, inclined_normal));
  sim.settings.time_step = 1e-8;
  sim.settings.skin = 1e-5;
  sim.initialize();
  s.touching = {{0, 0}, {0, 2}, {1, 1}, {1, 2}, {2, 3}};
  return s;
}

}  // namespace

TEST(ContactView, WallContactPointLiesHalfTheOverlapInsideTheSurface) {
  const WallScene scene = wall_scene();
  const Simulation& sim = scene.sim;
  const Particles& p = sim.particles;
  ASSERT_EQ(sim.contact_count(), 0u);
  std::vector<std::pair<std::uint32_t, std::uint32_t>> visited;
  std::vector<Vec3> force_on_walls(sim.walls.size());
  double worst_lever = 0, worst_normal = 0, worst_force = 0;
  const ContactView view(sim);
  view.for_each_wall_contact([&](const WallContact& c) {
    visited.push_back({c.wall, c.particle});
    const Wall& wall = sim.walls[c.wall];
    const Vec3 x = p.position[c.particle];
    const double radius = p.radius[c.particle];
    EXPECT_TRUE(c.touching);
    EXPECT_NEAR(c.overlap, radius - wall.gap_to_center(x), 1e-18);  // m
    // Contact point = x - (R - delta/2) n.
    const double lever = radius - 0.5 * c.overlap;
    worst_lever = std::max(worst_lever, norm(c.point - (x - c.normal * lever)) / lever);
    worst_lever = std::max(worst_lever, norm(c.lever + c.normal * lever) / lever);
    worst_normal = std::max(worst_normal, std::abs(norm(c.normal) - 1.0));
    if (wall.type == WallType::plane) {
      EXPECT_EQ(c.normal, wall.normal) << "a plane wall's contact normal is the wall's normal";
    } else {
      // Cylinder: horizontal, from the surface towards the axis.
      const Vec3 radial = Vec3{x.x, x.y, 0} * (1.0 / std::hypot(x.x, x.y));
      worst_normal = std::max(worst_normal, norm(c.normal + radial));
    }
    // The engine's record of this candidate (exact), and Hertz with R* = R (elastic half-space).
    EXPECT_EQ(c.force_on_particle, wall.contact_force[c.slot]);
    EXPECT_EQ(c.normal_force, wall.contact_normal_force[c.slot]);
    const double hertz = hertz_force(radius, c.overlap, sim.wall_properties(0, c.wall));
    worst_force = std::max(worst_force, std::abs(dot(c.force_on_particle, c.normal) - hertz) / hertz);
    force_on_walls[c.wall] -= c.force_on_particle;
  });
  std::printf("  %zu wall contacts (expected %zu); max |point - (x - (R - delta/2) n)|/(R - delta/2) = %.1e, "
              "max normal error %.1e (tolerance %.0e); max |f.n - Hertz|/Hertz = %.1e (tolerance %.0e)\n",
              visited.size(), scene.touching.size(), worst_lever, worst_normal, kUnitTolerance, worst_force,
              kForceRelativeTolerance);
  EXPECT_EQ(visited, scene.touching) << "wall order, then ascending particle";
  EXPECT_EQ(view.wall_contact_count(), scene.touching.size());
  EXPECT_LE(worst_lever, kUnitTolerance);
  EXPECT_LE(worst_normal, kUnitTolerance);
  EXPECT_LE(worst_force, kForceRelativeTolerance);
  // The wall's total force is minus the sum of its contacts' forces on the particles.
  for (std::size_t w = 0; w < sim.walls.size(); ++w)
    EXPECT_LE(norm(force_on_walls[w] - sim.walls[w].force), kForceRelativeTolerance * norm(sim.walls[w].force)) << w;
}

TEST(ContactView, HeldWallContactsAddCandidatesWithHistory) {
  WallScene scene = wall_scene();
  Simulation& sim = scene.sim;
  // Particle 4 is a floor candidate 5 um above it: give it a history without a contact.
  WallContactRecord record;
  record.shear_force = {2e-3, 0, 0};  // N
  ASSERT_TRUE(sim.restore_wall_contact(0, 4, record));
  const ContactView view(sim);
  std::size_t touching = 0, held = 0;
  view.for_each_wall_contact([&](const WallContact&) { ++touching; });
  view.for_each_held_wall_contact([&](const WallContact& c) {
    ++held;
    if (c.particle == 4) {
      EXPECT_EQ(c.wall, 0u);
      EXPECT_FALSE(c.touching);
      EXPECT_EQ(c.shear_force, record.shear_force);
      EXPECT_EQ(c.force_on_particle, Vec3{});
    }
  });
  std::printf("  touching wall contacts %zu, held %zu (expected touching + 1)\n", touching, held);
  EXPECT_EQ(touching, scene.touching.size());
  EXPECT_EQ(held, touching + 1);
}
