// Periodic cell: a contact across a face is the same contact as in the interior (minimum
// image branch vector), positions stay inside the cell, and the skin still never changes
// the result.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "support/models.hpp"

using namespace grainlab;
using namespace grainlab::test;

namespace {

constexpr double kRadius = 1e-4;  // m
constexpr double kEdge = 1e-3;    // m, cell edge
constexpr double kOverlap = 2e-6; // m

PeriodicBox unit_cell() {
  PeriodicBox box;
  box.lo = {0, 0, 0};
  box.hi = {kEdge, kEdge, kEdge};
  return box;
}

// Two equal spheres at x_a and x_a + offset (offset of length 2R - delta), forces at t = 0.
Simulation pair_at(const Vec3& x_a, const Vec3& offset, const std::optional<PeriodicBox>& box) {
  Simulation sim;
  sim.materials = {grain_material(0.3)};
  sim.particles.add(x_a, kRadius, {}, {}, 0, sim.materials[0].density);
  sim.particles.add(x_a + offset, kRadius, {}, {}, 0, sim.materials[0].density);
  sim.settings.time_step = 1e-8;
  sim.settings.skin = 1e-5;
  sim.settings.periodic = box;
  sim.initialize();
  return sim;
}

}  // namespace

TEST(PeriodicBoundary, ContactAcrossEachFaceEqualsInteriorContact) {
  const Material m = grain_material(0.3);
  // Hertz: F = 4/3 E* sqrt(R*) delta^{3/2}, R* = R/2, E* = G/(1-nu) (docs/physics.md §1.2).
  const double analytic = (4.0 / 3.0) * same_material_effective_youngs(m) * std::sqrt(0.5 * kRadius) * std::pow(kOverlap, 1.5);
  const Vec3 directions[] = {{1, 0, 0}, {0, 1, 0}, {0, 0, 1}, {1, 1, 1}, {1, -1, 0}};
  for (Vec3 direction : directions) {
    direction = direction * (1.0 / norm(direction));
    const Vec3 offset = direction * (2 * kRadius - kOverlap);
    // Interior pair around the cell centre.
    const Vec3 centre{0.5 * kEdge, 0.5 * kEdge, 0.5 * kEdge};
    Simulation interior = pair_at(centre - 0.5 * offset, offset, unit_cell());
    // The same pair straddling the faces: first sphere near the upper faces, the second one's
    // centre lies beyond them and is wrapped to the lower side of the cell.
    const Vec3 near_face = Vec3{kEdge, kEdge, kEdge} - direction * (0.3 * kRadius) - Vec3{1e-9, 1e-9, 1e-9};
    Simulation across = pair_at(near_face, offset, unit_cell());
    const Vec3 x_b = across.particles.position[1];
    for (int k = 0; k < 3; ++k) {
      EXPECT_GE(x_b[k], 0.0);
      EXPECT_LT(x_b[k], kEdge);
    }
    ASSERT_EQ(across.contact_count(), 1u);
    ASSERT_EQ(interior.contact_count(), 1u);
    const Vec3 f_interior = interior.particles.force[1];
    const Vec3 f_across = across.particles.force[1];
    std::printf("  direction (%.3f %.3f %.3f): |F| interior %.9e N, across %.9e N, Hertz %.9e N\n", direction.x,
                direction.y, direction.z, norm(f_interior), norm(f_across), analytic);
    EXPECT_NEAR(norm(f_interior), analytic, 1e-6 * analytic);
    EXPECT_NEAR(norm(f_across), analytic, 1e-6 * analytic);
    // Repulsive along the minimum-image direction, on both bodies.
    EXPECT_NEAR(dot(f_across, direction), analytic, 1e-6 * analytic);
    EXPECT_NEAR(norm(f_across + across.particles.force[0]), 0.0, 1e-12 * analytic);
    // Without the periodic cell, the two spheres are a cell apart and do not touch.
    Simulation open = pair_at(near_face, offset, std::nullopt);
    open.particles.position[1] = across.particles.position[1];
    open.invalidate_neighbors();
    open.advance();
    EXPECT_EQ(open.contact_count(), 0u);
  }
}

TEST(PeriodicBoundary, NonPeriodicAxisHasNoImage) {
  PeriodicBox box = unit_cell();
  box.periodic = {true, true, false};
  // Across the z faces only: no contact when z is not periodic.
  const Vec3 offset{0, 0, 2 * kRadius - kOverlap};
  Simulation sim = pair_at({0.5 * kEdge, 0.5 * kEdge, kEdge - 0.3 * kRadius}, offset, box);
  EXPECT_GT(sim.particles.position[1].z, kEdge);  // not wrapped
  EXPECT_EQ(sim.contact_count(), 1u);             // touching directly, no image needed
  Simulation far = pair_at({0.5 * kEdge, 0.5 * kEdge, 0.3 * kRadius}, {0, 0, kEdge - 2 * kRadius + kOverlap}, box);
  EXPECT_EQ(far.contact_count(), 0u);
}

namespace {

// A dense, moving gas in a fully periodic cell: particles cross the faces many times and
// contacts live across rebuilds.
Simulation periodic_gas(double skin) {
  Simulation sim;
  sim.materials = {grain_material(0.3)};
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  const int per_edge = 8;
  const double spacing = kEdge / per_edge;  // 1.25 e-4 m
  for (int ix = 0; ix < per_edge; ++ix)
    for (int iy = 0; iy < per_edge; ++iy)
      for (int iz = 0; iz < per_edge; ++iz) {
        const Vec3 x{(ix + 0.5) * spacing, (iy + 0.5) * spacing, (iz + 0.5) * spacing};
        const double r = 0.5 * spacing * (0.95 + 0.1 * unit(rng));
        // Spin drawn before velocity, each in a statement of its own: as function arguments
        // their order of evaluation is up to the compiler (GCC's order kept).
        const Vec3 w{2000 * (unit(rng) - 0.5), 0, 0};
        const Vec3 v{4.0 * (unit(rng) - 0.5), 4.0 * (unit(rng) - 0.5), 4.0 * (unit(rng) - 0.5) + 1.0};
        sim.particles.add(x, r, v, w, 0, sim.materials[0].density);
      }
  sim.settings.local_damping = 0.05;
  sim.settings.time_step = 0.2 * rayleigh_time_step(0.475 * spacing, 2650, 12e9, 0.15);
  sim.settings.skin = skin;
  sim.settings.periodic = unit_cell();
  sim.initialize();
  return sim;
}

}  // namespace

TEST(PeriodicBoundary, ZeroSkinAndDefaultSkinAreBitIdentical) {
  Simulation every_step = periodic_gas(0.0);
  Simulation with_skin = periodic_gas(0.1 * kRadius);
  const Vec3 start = with_skin.particles.position[0];
  const int steps = 4000;
  std::uint64_t contact_steps = 0, wraps = 0;
  std::vector<Vec3> previous = with_skin.particles.position;
  for (int s = 0; s < steps; ++s) {
    every_step.advance();
    with_skin.advance();
    contact_steps += with_skin.contact_count();
    for (std::size_t i = 0; i < previous.size(); ++i) {
      const Vec3 d = with_skin.particles.position[i] - previous[i];
      if (std::abs(d.x) > 0.5 * kEdge || std::abs(d.y) > 0.5 * kEdge || std::abs(d.z) > 0.5 * kEdge) ++wraps;
    }
    previous = with_skin.particles.position;
  }
  std::printf("  %zu particles, %llu contact-steps, %llu face crossings; builds: skin 0 -> %llu, skin 0.01 mm -> %llu\n",
              with_skin.particles.size(), static_cast<unsigned long long>(contact_steps),
              static_cast<unsigned long long>(wraps), static_cast<unsigned long long>(every_step.neighbors.build_count),
              static_cast<unsigned long long>(with_skin.neighbors.build_count));
  EXPECT_NE(with_skin.particles.position[0], start);
  EXPECT_GT(wraps, 20u);
  EXPECT_GT(contact_steps, 50000u);
  EXPECT_GT(with_skin.neighbors.build_count, 10u);
  EXPECT_LT(with_skin.neighbors.build_count, every_step.neighbors.build_count / 4);
  for (std::size_t i = 0; i < with_skin.particles.size(); ++i) {
    for (int k = 0; k < 3; ++k) {
      ASSERT_GE(with_skin.particles.position[i][k], 0.0);
      ASSERT_LT(with_skin.particles.position[i][k], kEdge);
    }
    ASSERT_EQ(every_step.particles.position[i], with_skin.particles.position[i]) << "particle " << i;
    ASSERT_EQ(every_step.particles.velocity[i], with_skin.particles.velocity[i]) << "particle " << i;
    ASSERT_EQ(every_step.particles.angular_velocity[i], with_skin.particles.angular_velocity[i]) << "particle " << i;
    ASSERT_EQ(every_step.particles.force[i], with_skin.particles.force[i]) << "particle " << i;
    ASSERT_EQ(every_step.particles.torque[i], with_skin.particles.torque[i]) << "particle " << i;
  }
}
