// The deforming periodic cell (docs/physics.md §13): the cell's edges follow a diagonal
// velocity gradient and carry the particles with the homogeneous flow (velocities relative to
// it), contacts across the moving faces by minimum image, and the Verlet check that accounts
// for the cell's deformation.
//
//   - Affine check: with no contacts and zero velocities every particle moves with the flow
//     exactly: its fractional coordinates (x - lo)/L stay the same to round-off (1e-12), its
//     velocity stays exactly zero, and the cell's edges are L0 prod(1 + dt L_kk).
//   - A pair moving with the flow has the flow's relative velocity at the contact: a sheared
//     contact builds up the tangential force k_t (L l)_t dt per step.
//   - The neighbour list never misses a contact: a dense assembly compressed on one axis gives
//     bit-identical results with a skin of 2 % and of 40 % of the spacing, and with a list
//     rebuilt every step (skin 0).
//   - compression alone (no motion relative to the flow) closing gaps wider than the skin is
//     seen by the Verlet check: the same run as with a list rebuilt every step;
//   - 1 and 2 threads give bit-identical results (above the parallel threshold).
//   - A state file holds the cell's size and velocity gradient: a run saved and reloaded mid-way
//     continues bit for bit.
#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <random>
#include <unistd.h>

#include "io/state_file.hpp"
#include "support/models.hpp"

using namespace grainlab;
using namespace grainlab::test;

namespace {

constexpr double kEdge = 2.0e-3;  // m

// A jittered lattice of per_edge^3 spheres in a cubic cell, with random velocities and spins;
// `radius_fraction` of half the spacing (below 1: no contacts).
Simulation lattice(int per_edge, double radius_fraction, bool moving) {
  Simulation sim;
  sim.materials = {grain_material(0.3)};
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  const double spacing = kEdge / per_edge;
  for (int ix = 0; ix < per_edge; ++ix)
    for (int iy = 0; iy < per_edge; ++iy)
      for (int iz = 0; iz < per_edge; ++iz) {
        const Vec3 x{(ix + 0.5) * spacing, (iy + 0.5) * spacing, (iz + 0.5) * spacing};
        const double r = 0.5 * spacing * radius_fraction * (0.96 + 0.08 * unit(rng));
        const Vec3 v = moving ? Vec3{unit(rng) - 0.5, unit(rng) - 0.5, unit(rng) - 0.5} : Vec3{};
        const Vec3 w = moving ? Vec3{1000 * (unit(rng) - 0.5), 1000 * (unit(rng) - 0.5), 0} : Vec3{};
        sim.particles.add(x, r, v, w, 0, sim.materials[0].density);
      }
  sim.settings.local_damping = 0.1;
  sim.settings.time_step = 0.25 * rayleigh_time_step(0.48 * spacing, 2650, 12e9, 0.15);
  sim.settings.skin = 0.02 * spacing;
  sim.settings.sort_every = 0;
  PeriodicBox box;
  box.hi = {kEdge, kEdge, kEdge};
  // Axial compression at 2000 /s with lateral extension: about 2 % strain over 400 steps.
  box.velocity_gradient = {1000.0, 800.0, -2000.0};
  sim.settings.periodic = box;
  return sim;
}

void expect_identical(const Simulation& a, const Simulation& b) {
  ASSERT_EQ(a.particles.size(), b.particles.size());
  for (std::size_t i = 0; i < a.particles.size(); ++i) {
    ASSERT_EQ(a.particles.position[i], b.particles.position[i]) << "particle " << i;
    ASSERT_EQ(a.particles.velocity[i], b.particles.velocity[i]) << "particle " << i;
    ASSERT_EQ(a.particles.angular_velocity[i], b.particles.angular_velocity[i]) << "particle " << i;
    ASSERT_EQ(a.particles.force[i], b.particles.force[i]) << "particle " << i;
    ASSERT_EQ(a.particles.torque[i], b.particles.torque[i]) << "particle " << i;
  }
  ASSERT_EQ(a.settings.periodic->hi, b.settings.periodic->hi);
}

}  // namespace

TEST(DeformingCell, ParticlesWithoutContactsMoveWithTheFlowExactly) {
  Simulation sim = lattice(6, 0.5, false);  // radii a quarter of the spacing: no contacts
  const Vec3 gradient{150.0, -300.0, 75.0};
  sim.settings.periodic->velocity_gradient = gradient;
  sim.initialize();
  ASSERT_EQ(sim.contact_count(), 0u);
  const PeriodicBox start = *sim.settings.periodic;
  std::vector<Vec3> fraction;
  for (const Vec3& x : sim.particles.position)
    fraction.push_back({(x.x - start.lo.x) / kEdge, (x.y - start.lo.y) / kEdge, (x.z - start.lo.z) / kEdge});
  const int steps = 2000;
  for (int s = 0; s < steps; ++s) sim.advance();
  const PeriodicBox& box = *sim.settings.periodic;
  const Vec3 length = box.length();
  double worst = 0.0;
  for (std::size_t i = 0; i < sim.particles.size(); ++i) {
    const Vec3& x = sim.particles.position[i];
    for (int k = 0; k < 3; ++k) {
      double d = (x[k] - box.lo[k]) / length[k] - fraction[i][k];
      d -= std::round(d);  // a particle wrapped by round-off at a face is the same point
      worst = std::max(worst, std::abs(d));
    }
    ASSERT_EQ(sim.particles.velocity[i], Vec3{}) << "particle " << i;
  }
  // The edges: L0 prod (1 + dt L_kk) over the steps, to round-off.
  double worst_edge = 0.0;
  for (int k = 0; k < 3; ++k) {
    const double expected = kEdge * std::pow(1.0 + sim.settings.time_step * gradient[k], steps);
    worst_edge = std::max(worst_edge, std::abs(length[k] / expected - 1.0));
  }
  std::printf("  %d steps, strains %.3e %.3e %.3e: largest fractional-coordinate drift %.3e (expected 0, tolerance "
              "1e-12), edge error %.3e (tolerance 1e-12)\n",
              steps, length.x / kEdge - 1, length.y / kEdge - 1, length.z / kEdge - 1, worst, worst_edge);
  EXPECT_LT(worst, 1e-12);
  EXPECT_LT(worst_edge, 1e-12);
  EXPECT_GT(std::abs(length.y / kEdge - 1), 1e-3);  // the cell really deformed
}

TEST(DeformingCell, ContactSeesTheFlowVelocity) {
  // Two touching spheres with their velocities relative to the flow held at zero, branch l
  // along (1, 1, 0)/sqrt 2, in a cell with L = diag(rate, -rate, 0): the flow's relative
  // velocity L l is tangential. After one step the stored tangential force must be the one of
  // the same pair in a fixed cell with the second sphere given that velocity, v = L l (same to
  // first order in dt: tolerance 1e-5 relative), and not zero.
  const double r = 1e-4, overlap = 1e-6, rate = 100.0;
  const Vec3 n = Vec3{1, 1, 0} * (1.0 / std::sqrt(2.0));
  const Vec3 x0{0.5e-3, 0.5e-3, 0.5e-3};
  const Vec3 l = n * (2 * r - overlap);
  const Vec3 flow{rate * l.x, -rate * l.y, 0.0};
  auto pair = [&](const Vec3& gradient, const Vec3& v1) {
    Simulation sim;
    const Material m = grain_material(10.0);  // no sliding
    sim.materials = {m};
    sim.particles.add(x0, r, {}, {}, 0, m.density);
    sim.particles.add(x0 + l, r, v1, {}, 0, m.density);
    const std::uint8_t all = kBlockX | kBlockY | kBlockZ | kBlockSpinX | kBlockSpinY | kBlockSpinZ;
    sim.particles.blocked = {all, all};
    sim.settings.time_step = 1e-8;
    sim.settings.skin = 1e-5;
    PeriodicBox box;
    box.hi = {1e-3, 1e-3, 1e-3};
    box.velocity_gradient = gradient;
    sim.settings.periodic = box;
    sim.initialize();
    sim.advance();
    return sim;
  };
  const Simulation deforming = pair({rate, -rate, 0.0}, {});
  const Simulation fixed = pair({}, flow);
  const Vec3 shear_deforming = deforming.neighbors.shear_force.at(0), shear_fixed = fixed.neighbors.shear_force.at(0);
  std::printf("  tangential force after one step: deforming cell %.9e N, fixed cell with v = L l %.9e N\n",
              norm(shear_deforming), norm(shear_fixed));
  EXPECT_GT(norm(shear_fixed), 0.0);
  EXPECT_LT(norm(shear_deforming - shear_fixed), 1e-5 * norm(shear_fixed));
}

TEST(DeformingCell, NeighbourListNeverMissesAContact) {
  auto run = [](double skin_fraction) {
    Simulation sim = lattice(8, 1.0, true);
    sim.settings.skin = skin_fraction * kEdge / 8;
    sim.initialize();
    for (int s = 0; s < 400; ++s) sim.advance();
    return sim;
  };
  const Simulation every_step = run(0.0), small = run(0.02), large = run(0.4);
  std::printf("  neighbour builds over 400 steps: skin 0: %llu, 2 %%: %llu, 40 %%: %llu; contacts %zu\n",
              static_cast<unsigned long long>(every_step.neighbors.build_count),
              static_cast<unsigned long long>(small.neighbors.build_count),
              static_cast<unsigned long long>(large.neighbors.build_count), large.contact_count());
  expect_identical(every_step, small);
  expect_identical(every_step, large);
  EXPECT_LT(large.neighbors.build_count, 100u);  // the skin does save builds
  EXPECT_GT(large.contact_count(), 100u);  // a dense assembly: the list really matters
}

TEST(DeformingCell, CompressionAloneClosesGapsTheSkinMustSee) {
  // A simple cubic lattice at rest, gaps of 2 % of the spacing, skin 1 % (no pair listed across a
  // gap), compressed along z by 5 %: no particle moves relative to the flow, yet the gaps along z
  // close. The Verlet check must rebuild on the cell's compression alone (docs/physics.md §13.2):
  // the run equals the one rebuilt every step (skin 0), bit for bit, and the contacts appear.
  auto run = [](double skin_fraction) {
    Simulation sim;
    sim.materials = {grain_material(0.3)};
    const int per_edge = 6;
    const double spacing = kEdge / per_edge, r = 0.49 * spacing;
    for (int ix = 0; ix < per_edge; ++ix)
      for (int iy = 0; iy < per_edge; ++iy)
        for (int iz = 0; iz < per_edge; ++iz)
          sim.particles.add({(ix + 0.5) * spacing, (iy + 0.5) * spacing, (iz + 0.5) * spacing}, r, {}, {}, 0,
                            sim.materials[0].density);
    sim.settings.time_step = 0.25 * rayleigh_time_step(r, 2650, 12e9, 0.15);
    sim.settings.skin = skin_fraction * spacing;
    sim.settings.sort_every = 0;
    PeriodicBox box;
    box.hi = {kEdge, kEdge, kEdge};
    const int steps = 2000;
    box.velocity_gradient = {0.0, 0.0, -0.05 / (steps * sim.settings.time_step)};  // 5 % over the run
    sim.settings.periodic = box;
    sim.initialize();
    for (int s = 0; s < steps; ++s) sim.advance();
    return sim;
  };
  const Simulation every_step = run(0.0), with_skin = run(0.01);
  std::printf("  contacts after 5 %% compression: %zu (skin 0, %llu builds) and %zu (skin 1 %%, %llu builds); "
              "expected %d\n",
              every_step.contact_count(), static_cast<unsigned long long>(every_step.neighbors.build_count),
              with_skin.contact_count(), static_cast<unsigned long long>(with_skin.neighbors.build_count), 6 * 6 * 6);
  EXPECT_EQ(every_step.contact_count(), 216u);  // one contact along z per particle
  expect_identical(every_step, with_skin);
  EXPECT_LT(with_skin.neighbors.build_count, 1000u);
}

TEST(DeformingCell, ThreadCountDoesNotChangeTheResult) {
  auto run = [](int threads) {
    Simulation sim = lattice(13, 1.0, true);  // 2197 particles: above the loops' parallel threshold
    sim.settings.threads = threads;
    sim.settings.parallel_min_particles = 0;  // and run on the threads asked for
    sim.initialize();
    for (int s = 0; s < 60; ++s) sim.advance();
    return sim;
  };
  const Simulation one = run(1), two = run(2);
  expect_identical(one, two);
}

TEST(DeformingCell, StateFileHoldsTheCell) {
  const std::string path = (std::filesystem::temp_directory_path() /
                            ("grainlab_deforming_cell_" + std::to_string(::getpid()) + ".state")).string();
  Simulation sim = lattice(8, 1.0, true);
  sim.initialize();
  for (int s = 0; s < 150; ++s) sim.advance();
  save_state(path, sim, {});
  Simulation loaded;
  std::vector<char> extra;
  load_state(path, loaded, extra);
  std::filesystem::remove(path);
  ASSERT_TRUE(loaded.settings.periodic.has_value());
  EXPECT_EQ(loaded.settings.periodic->lo, sim.settings.periodic->lo);
  EXPECT_EQ(loaded.settings.periodic->hi, sim.settings.periodic->hi);
  EXPECT_EQ(loaded.settings.periodic->velocity_gradient, sim.settings.periodic->velocity_gradient);
  for (int s = 0; s < 150; ++s) sim.advance(), loaded.advance();
  expect_identical(sim, loaded);
}
