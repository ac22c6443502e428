// Walls and materials added (or removed) after initialize() are picked up by the step loop: a
// wall added mid-run acts exactly as the same wall present from the start, a material added
// and assigned later acts as if it had been there from the start, and a material index out of
// range is refused with a message that names the particle or the wall.
//
// "Exactly": the same arithmetic on the same state, so the comparisons are bit for bit
// (tolerance 0), step by step.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <functional>
#include <map>
#include <stdexcept>
#include <string>

#include "support/models.hpp"

using namespace grainlab;
using namespace grainlab::test;

namespace {

constexpr double kRadius = 1e-3;  // m

// Two spheres moving down onto the plane z = 0 (0.3 mm above it), one with sideways motion and
// spin so that the wall contact builds tangential history; the spheres do not touch each other.
Simulation spheres_above_floor() {
  Simulation sim;
  sim.materials = {grain_material(0.3)};
  const double density = sim.materials[0].density;
  sim.particles.add({0, 0, kRadius + 0.3e-3}, kRadius, {0, 0, -0.5}, {}, 0, density);
  sim.particles.add({3 * kRadius, 0, kRadius + 0.3e-3}, kRadius, {0.2, 0, -0.5}, {0, 300, 0}, 0, density);
  sim.settings.time_step = 0.2 * rayleigh_time_step(kRadius, density, 12e9, 0.15);
  sim.settings.skin = 0.05e-3;
  return sim;
}

Wall floor_wall() {
  Wall w = plane_wall({0, 0, 0}, {0, 0, 1});
  w.name = "floor";
  return w;
}

// Expected: equal bit for bit (tolerance 0).
void expect_same_particles(const Simulation& a, const Simulation& b, std::uint64_t step) {
  ASSERT_EQ(a.particles.size(), b.particles.size());
  for (std::size_t i = 0; i < a.particles.size(); ++i) {
    ASSERT_EQ(a.particles.position[i], b.particles.position[i]) << "particle " << i << ", step " << step;
    ASSERT_EQ(a.particles.velocity[i], b.particles.velocity[i]) << "particle " << i << ", step " << step;
    ASSERT_EQ(a.particles.angular_velocity[i], b.particles.angular_velocity[i])
        << "particle " << i << ", step " << step;
    ASSERT_EQ(a.particles.force[i], b.particles.force[i]) << "particle " << i << ", step " << step;
    ASSERT_EQ(a.particles.torque[i], b.particles.torque[i]) << "particle " << i << ", step " << step;
  }
}

// Tangential history of a wall's touching contacts, by particle.
std::map<std::uint32_t, Vec3> touching_history(const Wall& w) {
  std::map<std::uint32_t, Vec3> out;
  for (std::size_t c = 0; c < w.candidates.particle.size(); ++c)
    if (w.contact_overlap[c] > 0) out[w.candidates.particle[c]] = w.candidates.shear_force[c];
  return out;
}

std::string error_of(const std::function<void()>& action) {
  try {
    action();
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "(no std::invalid_argument)";
}

}  // namespace

TEST(ModelChanges, WallAddedAfterInitializeActsAsIfPresentFromTheStart) {
  Simulation from_start = spheres_above_floor();
  from_start.walls = {floor_wall()};
  from_start.initialize();
  Simulation added_later = spheres_above_floor();
  added_later.initialize();
  // dt = 0.33 us: the spheres land at about step 1830 and touch the floor for about 36 steps.
  // At step 1650 they are 0.03 mm above it, within the skin (0.05 mm): the new wall's first
  // neighbour build lists them at once.
  const int add_at = 1650;
  const int steps = 3000;
  double max_wall_force = 0.0, max_wall_shear = 0.0;
  std::size_t max_candidates = 0;
  for (int s = 1; s <= steps; ++s) {
    if (s == add_at) added_later.walls.push_back(floor_wall());
    from_start.advance();
    added_later.advance();
    expect_same_particles(from_start, added_later, s);
    if (s < add_at) continue;
    const Wall &a = from_start.walls[0], &b = added_later.walls[0];
    ASSERT_EQ(a.force, b.force) << "step " << s;
    ASSERT_EQ(a.normal_force_sum, b.normal_force_sum) << "step " << s;
    ASSERT_EQ(a.stiffness_sum, b.stiffness_sum) << "step " << s;
    ASSERT_EQ(a.contact_count, b.contact_count) << "step " << s;
    // The candidate lists themselves may differ (they come from neighbour builds at other
    // steps); the tangential history of the touching contacts may not.
    ASSERT_EQ(touching_history(a), touching_history(b)) << "step " << s;
    max_wall_force = std::max(max_wall_force, -a.force.z);  // the force on the floor points down
    max_candidates = std::max(max_candidates, b.candidates.particle.size());
    for (const auto& [particle, shear] : touching_history(b)) max_wall_shear = std::max(max_wall_shear, norm(shear));
  }
  std::printf("  floor force up to %.3g N, tangential up to %.3g N, %zu candidates; rebound speeds %.6f and %.6f "
              "m/s; %llu and %llu neighbour builds\n", max_wall_force, max_wall_shear, max_candidates,
              added_later.particles.velocity[0].z, added_later.particles.velocity[1].z,
              static_cast<unsigned long long>(from_start.neighbors.build_count),
              static_cast<unsigned long long>(added_later.neighbors.build_count));
  // Hertz: about 1.7 N per sphere at 0.5 m/s, both land together; the spheres really hit the
  // floor, and the sliding sphere builds tangential history.
  EXPECT_GT(max_wall_force, 1.0);
  EXPECT_GT(max_wall_shear, 0.01);
  EXPECT_EQ(max_candidates, 2u);
  // Elastic rebound at 0.5 m/s (friction acts sideways only), to 0.2 % (leapfrog, 36 steps of contact).
  EXPECT_NEAR(added_later.particles.velocity[0].z, 0.5, 1e-3);
  EXPECT_NEAR(added_later.particles.velocity[1].z, 0.5, 1e-3);
  EXPECT_EQ(added_later.wall_properties(0, 0).effective_youngs, from_start.wall_properties(0, 0).effective_youngs);
}

TEST(ModelChanges, WallCopiedFromAnotherStartsWithoutItsHistory) {
  // A sphere pressed 1 um into the floor slides along y and builds tangential history there.
  // A copy of the floor turned into a side wall, which the sphere also touches (1 um), brings
  // the floor's lists along: expected, the side contact starts afresh exactly as with a new
  // side wall (bit for bit), not with the floor's tangential force.
  auto sliding_on_floor = [] {
    Simulation sim;
    sim.materials = {grain_material(0.3)};
    sim.particles.add({0, 0, kRadius - 1e-6}, kRadius, {0, 0.1, 0}, {}, 0, sim.materials[0].density);
    sim.walls = {floor_wall()};
    sim.settings.time_step = 0.2 * rayleigh_time_step(kRadius, sim.materials[0].density, 12e9, 0.15);
    sim.settings.skin = 0.05e-3;
    sim.initialize();
    for (int s = 0; s < 20; ++s) sim.advance();
    return sim;
  };
  Simulation copied = sliding_on_floor(), fresh = sliding_on_floor();
  ASSERT_EQ(copied.walls[0].candidates.particle.size(), 1u);
  ASSERT_GT(norm(copied.walls[0].candidates.shear_force[0]), 0.0);
  Wall side = plane_wall({-kRadius + 1e-6, 0, 0}, {1, 0, 0});
  side.name = "side";
  Wall copy = copied.walls[0];
  copy.point = side.point;
  copy.normal = side.normal;
  copy.name = side.name;
  copied.walls.push_back(copy);
  fresh.walls.push_back(side);
  for (int s = 1; s <= 20; ++s) {
    copied.advance();
    fresh.advance();
    expect_same_particles(fresh, copied, s);
    ASSERT_EQ(fresh.walls[1].candidates.shear_force, copied.walls[1].candidates.shear_force) << "step " << s;
    ASSERT_EQ(fresh.walls[1].force, copied.walls[1].force) << "step " << s;
  }
  EXPECT_EQ(fresh.walls[1].contact_count, 1u);
  EXPECT_GT(norm(fresh.walls[1].candidates.shear_force[0]), 0.0);
}

TEST(ModelChanges, WallRemovedAfterInitializeLeavesTheOthersAsTheyWere) {
  // A model with the floor only, against one with a second (untouched) wall removed mid-run.
  Simulation floor_only = spheres_above_floor();
  floor_only.walls = {floor_wall()};
  floor_only.initialize();
  Simulation removed = spheres_above_floor();
  Wall roof = plane_wall({0, 0, 10 * kRadius}, {0, 0, -1});
  roof.name = "roof";
  removed.walls = {floor_wall(), roof};
  removed.initialize();
  double max_wall_force = 0.0;
  for (int s = 1; s <= 2500; ++s) {
    if (s == 50) removed.walls.pop_back();
    floor_only.advance();
    removed.advance();
    expect_same_particles(floor_only, removed, s);
    ASSERT_EQ(floor_only.walls[0].force, removed.walls[0].force) << "step " << s;
    max_wall_force = std::max(max_wall_force, -removed.walls[0].force.z);
  }
  EXPECT_GT(max_wall_force, 1.0);  // the floor contact happened after the removal (Hertz: about 3.4 N)
  EXPECT_EQ(removed.walls.size(), 1u);
  EXPECT_NO_THROW(removed.wall_properties(0, 0));
  EXPECT_THROW(removed.wall_properties(0, 1), std::out_of_range);
}

TEST(ModelChanges, MaterialAddedAndAssignedLaterActsAsIfPresentFromTheStart) {
  // Sphere 1 becomes a softer, less frictional material before it lands (expected: the run in
  // which it had that material from the start, bit for bit).
  Material soft = grain_material(0.1);
  soft.name = "soft";
  soft.shear_modulus = 1e9;
  Simulation from_start = spheres_above_floor();
  from_start.materials.push_back(soft);
  from_start.particles.material[1] = 1;
  from_start.walls = {floor_wall()};
  from_start.initialize();
  Simulation added_later = spheres_above_floor();
  added_later.walls = {floor_wall()};
  added_later.initialize();
  Simulation never = added_later;  // stays of one material: the change must show
  for (int s = 1; s <= 3000; ++s) {
    if (s == 100) {
      // Before compute_forces()/advance() the tables are stale: diagnostics that read them refuse.
      added_later.materials.push_back(soft);
      added_later.particles.material[1] = 1;
      EXPECT_THROW(added_later.elastic_energy(), std::logic_error);
      EXPECT_THROW(added_later.wall_properties(1, 0), std::logic_error);
    }
    from_start.advance();
    added_later.advance();
    never.advance();
    if (s >= 100) expect_same_particles(from_start, added_later, s);
  }
  EXPECT_EQ(added_later.pair_properties().material_count, 2u);
  EXPECT_EQ(added_later.elastic_energy(), from_start.elastic_energy());
  // The soft sphere rebounds differently (longer, softer contact; less friction): the material
  // really took effect. Expected difference well above round-off (> 1e-6 m/s).
  EXPECT_GT(std::abs(added_later.particles.velocity[1].x - never.particles.velocity[1].x), 1e-6);
  EXPECT_EQ(added_later.particles.velocity[0], never.particles.velocity[0]);  // sphere 0 unchanged
}

TEST(ModelChanges, MaterialIndexOutOfRangeIsRefusedWithTheCulprit) {
  Simulation bad_particle = spheres_above_floor();
  bad_particle.particles.material[1] = 1;
  EXPECT_EQ(error_of([&] { bad_particle.initialize(); }),
            "particle 1 (array index 1) has material index 1, but the model has 1 material (indices 0 to 0); add its "
            "material to Simulation::materials first");

  Simulation bad_wall = spheres_above_floor();
  Wall w = floor_wall();
  w.material = 2;
  bad_wall.walls = {w};
  EXPECT_EQ(error_of([&] { bad_wall.initialize(); }),
            "wall 'floor' has material index 2, but the model has 1 material (indices 0 to 0); add its material to "
            "Simulation::materials first");

  // After initialisation: refused before anything moves (the state stays at step 0).
  Simulation later = spheres_above_floor();
  later.walls = {floor_wall()};
  later.initialize();
  const Vec3 position = later.particles.position[0];
  later.particles.material[0] = 3;
  EXPECT_EQ(error_of([&] { later.advance(); }),
            "particle 0 (array index 0) has material index 3, but the model has 1 material (indices 0 to 0); add its "
            "material to Simulation::materials first");
  EXPECT_EQ(later.step, 0u);
  EXPECT_EQ(later.particles.position[0], position);
  EXPECT_THROW(later.compute_forces(), std::invalid_argument);
  later.particles.material[0] = 0;
  later.walls[0].material = 1;
  EXPECT_EQ(error_of([&] { later.compute_forces(); }),
            "wall 'floor' has material index 1, but the model has 1 material (indices 0 to 0); add its material to "
            "Simulation::materials first");

  Simulation no_threads = spheres_above_floor();
  no_threads.settings.threads = -1;
  EXPECT_EQ(error_of([&] { no_threads.initialize(); }),
            "Settings::threads is -1; it must be >= 0 (0 = OpenMP default)");
}
