// The grain–wall contacts are resolved in batches of 64 candidates, vectorised across the batch
// (walls/wall_forces.cpp). Each contact must come out as if resolved alone: the wall's contact
// geometry (wall_contact_geometry) and the one contact law (resolve_contact), candidate by
// candidate, here computed one at a time as the reference. Bit for bit: the batch evaluates the
// same expressions in the same order, and the build contracts no multiply-adds.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <random>

#include "contact/contact_kernel.hpp"
#include "support/models.hpp"
#include "walls/wall_forces.hpp"

using namespace grainlab;
using namespace grainlab::test;

namespace {

struct Scene {
  Particles particles;
  Wall wall;
  std::vector<ContactProperties> properties;  // per particle material, against the wall
};

// `count` spheres of two materials scattered about a wall's surface: about half overlap it, some
// are just clear of it, and for the cylinder some lie beyond its axial ends. Random velocities,
// spins and tangential histories, a dashpot and friction, so that every term of the law and
// both outcomes of the Coulomb cap occur.
Scene scene(WallType type, std::size_t count, unsigned seed) {
  Scene s;
  Material grain = grain_material(0.3, 0.7), rough = grain_material(0.6, 0.5), wall_material = grain_material(0.2, 0.8);
  rough.shear_modulus = 25e9;
  wall_material.shear_modulus = 70e9;
  s.properties = {make_wall_properties(grain, wall_material, WallConvention::elastic_half_space),
                  make_wall_properties(rough, wall_material, WallConvention::mirror_sphere)};
  if (type == WallType::plane) {
    s.wall = plane_wall({1e-3, -2e-3, 5e-4}, {0.3, -0.2, 1.0});
    s.wall.normal_velocity = 0.02;
  } else {
    s.wall.type = WallType::cylinder;
    s.wall.axis_x = 1e-4, s.wall.axis_y = -2e-4;
    s.wall.radius = 2e-3, s.wall.radius_rate = -0.01;
    s.wall.z_min = 0.0, s.wall.z_max = 4e-3;
  }
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  auto symmetric = [&](double scale) { return scale * (2.0 * unit(rng) - 1.0); };
  for (std::size_t k = 0; k < count; ++k) {
    const double radius = 1e-4 * (0.75 + 0.5 * unit(rng));
    const double gap = radius * (1.0 - 0.004 * unit(rng) + 0.002);  // overlaps up to 0.2 % R, or clear by 0.2 %
    Vec3 x;
    if (type == WallType::plane) {
      const Vec3 n = s.wall.normal;
      const Vec3 t1 = Vec3{1.0, 0.0, 0.0} - n * n.x;
      const Vec3 t2 = cross(n, t1);
      x = s.wall.point + n * gap + t1 * symmetric(2e-3) + t2 * symmetric(2e-3);
    } else {
      const double angle = 2.0 * M_PI * unit(rng), rho = s.wall.radius - gap;
      x = {s.wall.axis_x + rho * std::cos(angle), s.wall.axis_y + rho * std::sin(angle), -2e-4 + 4.4e-3 * unit(rng)};
    }
    Vec3 v, w;
    v.x = symmetric(0.05), v.y = symmetric(0.05), v.z = symmetric(0.05);
    w.x = symmetric(200.0), w.y = symmetric(200.0), w.z = symmetric(200.0);
    const std::uint16_t material = static_cast<std::uint16_t>(k % 3 == 0);
    s.particles.add(x, radius, v, w, material, 2650.0);
  }
  s.wall.candidates.assign(find_wall_candidates(s.wall, s.particles, 1e-6));
  for (Vec3& f : s.wall.candidates.shear_force) {
    f.x = symmetric(1e-3), f.y = symmetric(1e-3), f.z = symmetric(1e-3);
  }
  s.particles.force.assign(s.particles.size(), Vec3{});
  s.particles.torque.assign(s.particles.size(), Vec3{});
  return s;
}

// The reference: one candidate at a time, the wall's geometry and the contact law as written.
void resolve_one_by_one(Scene& s, double dt) {
  Wall& w = s.wall;
  Particles& p = s.particles;
  for (std::size_t c = 0; c < w.candidates.particle.size(); ++c) {
    const std::uint32_t i = w.candidates.particle[c];
    Vec3& shear = w.candidates.shear_force[c];
    const WallContactGeometry wp = wall_contact_geometry(w, p.position[i]);
    const double overlap = p.radius[i] - wp.gap;
    const bool in_axial_range =
        w.type == WallType::plane || (p.position[i].z >= w.z_min && p.position[i].z <= w.z_max);
    if (!in_axial_range || overlap <= 0.0) {
      shear = Vec3{};
      continue;
    }
    const double lever = wall_contact_lever(p.radius[i], overlap);
    const ContactProperties& cp = s.properties[p.material[i]];
    ContactGeometry g;
    g.overlap = overlap;
    g.normal = wp.normal;
    g.relative_velocity = p.velocity[i] - cross(p.angular_velocity[i], wp.normal) * lever - wp.wall_velocity;
    g.twist_angle = 0.5 * dt * dot(wp.normal, p.angular_velocity[i]);
    g.effective_radius = cp.radius_factor * p.radius[i];
    g.effective_mass = p.mass[i];
    const ContactResult r = resolve_contact<HertzMindlin, true>(cp, g, shear, dt);
    p.force[i] += r.force_on_j;
    p.torque[i] += cross(wp.normal, r.force_on_j) * (-lever);
  }
}

void expect_batch_equals_one_by_one(WallType type, std::size_t count, int threads) {
  const double dt = 2e-8;
  Scene batch = scene(type, count, 7), reference = scene(type, count, 7);
  const std::size_t candidates = batch.wall.candidates.particle.size();
  compute_wall_forces(batch.wall, batch.properties.data(), batch.properties.size(), ContactLaw::hertz_mindlin, dt,
                      batch.particles, threads);
  resolve_one_by_one(reference, dt);
  std::size_t touching = 0, sliding = 0;
  for (std::size_t c = 0; c < candidates; ++c) {
    const bool touches = batch.wall.contact_overlap[c] > 0.0;
    touching += touches;
    const Vec3 history = reference.wall.candidates.shear_force[c];
    // Sliding: the Coulomb cap set |F_s| = mu F_n.
    const double cap = batch.properties[batch.particles.material[batch.wall.candidates.particle[c]]].friction *
                       batch.wall.contact_normal_force[c];
    sliding += touches && std::abs(norm(history) - cap) <= 1e-12 * cap;
    ASSERT_EQ(batch.wall.candidates.shear_force[c], history) << "candidate " << c;
  }
  for (std::size_t i = 0; i < batch.particles.size(); ++i) {
    ASSERT_EQ(batch.particles.force[i], reference.particles.force[i]) << "particle " << i;
    ASSERT_EQ(batch.particles.torque[i], reference.particles.torque[i]) << "particle " << i;
  }
  std::printf("  %s, %zu candidates (%zu touching, %zu sliding), %d thread(s): every contact as if resolved alone\n",
              type == WallType::plane ? "plane" : "cylinder", candidates, touching, sliding, threads);
  // The scene covers what it claims: several batches with a remainder, open and closed contacts.
  EXPECT_GT(candidates, 2 * 64u);
  EXPECT_NE(candidates % 64, 0u);
  EXPECT_GT(touching, candidates / 4);
  EXPECT_LT(touching, candidates);
  EXPECT_GT(batch.wall.contact_count, 0u);
  EXPECT_EQ(batch.wall.contact_count, touching);
  EXPECT_GT(sliding, 0u);             // both outcomes of the Coulomb cap
  EXPECT_LT(sliding, touching);
}

}  // namespace

TEST(WallBatch, PlaneContactsAsIfResolvedAlone) { expect_batch_equals_one_by_one(WallType::plane, 301, 1); }

TEST(WallBatch, CylinderContactsAsIfResolvedAloneInsideAndBeyondItsEnds) {
  expect_batch_equals_one_by_one(WallType::cylinder, 301, 1);
}

TEST(WallBatch, ManyCandidatesOnTwoThreadsAsOnOne) {
  // Above the parallel threshold (2,048 candidates): the batches are shared between threads.
  expect_batch_equals_one_by_one(WallType::cylinder, 5000, 2);
}
