// The integrator updates eight consecutive particles at once where it can (integrate/leapfrog.cpp,
// geometry/vec3x8.hpp) and one at a time otherwise: beside a blocked degree of freedom, when a
// particle leaves the periodic cell, for the last few. Every particle must come out bit for bit
// as when it is integrated alone (one particle: always the one-at-a-time path), and the
// rebuild check must say "moved" exactly when one of the particles alone says so.
#include <gtest/gtest.h>

#include <random>

#include "integrate/leapfrog.hpp"

using namespace grainlab;

namespace {

PeriodicBox cell() {
  PeriodicBox box;
  box.lo = {0.0, 0.0, 0.0};
  box.hi = {1e-2, 1.2e-2, 0.9e-2};
  box.periodic = {true, true, false};  // the z axis open, as in a cell with walls
  return box;
}

// 3 full groups of eight and 3 more. Particle 4 has a blocked degree of freedom (its group goes
// one at a time), particle 10 leaves the cell through x = hi (a wrap: its group too), the third
// group goes eight-wide; every third particle has a zero force component (sign(0) = 0 in the
// damping). Particle 19 starts far from its reference: the check says "moved" for it alone.
Particles specimen(std::vector<Vec3>& reference) {
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  const PeriodicBox box = cell();
  Particles p;
  for (int q = 0; q < 27; ++q) {
    const Vec3 x{box.hi.x * u(rng), box.hi.y * u(rng), box.hi.z * u(rng)};
    const double r = 1e-4 * (1.0 + u(rng));
    const Vec3 v{u(rng) - 0.5, u(rng) - 0.5, u(rng) - 0.5}, w{u(rng) - 0.5, u(rng), -u(rng)};
    p.add(x, r, v, w, 0, 2650.0, {}, q == 4 ? kBlockY | kBlockSpinZ : 0);
    p.force.back() = {1e-3 * (u(rng) - 0.5), q % 3 == 0 ? 0.0 : 1e-3 * (u(rng) - 0.5), -1e-3 * u(rng)};
    p.torque.back() = {1e-7 * (u(rng) - 0.5), 1e-7 * (u(rng) - 0.5), 0.0};
    reference.push_back(q == 19 ? Vec3{x.x + 3e-4, x.y, x.z} : x);
  }
  p.position[10].x = box.hi.x - 1e-9;
  p.velocity[10].x = 0.4;
  return p;
}

Particles single(const Particles& p, std::size_t q) {
  Particles one;
  one.add(p.position[q], p.radius[q], p.velocity[q], p.angular_velocity[q], 0, 2650.0, {}, p.blocked[q]);
  one.force[0] = p.force[q];
  one.torque[0] = p.torque[q];
  one.mass[0] = p.mass[q];
  one.inertia[0] = p.inertia[q];
  return one;
}

void expect_same_as_alone(bool deforming) {
  std::vector<Vec3> reference;
  const Particles start = specimen(reference);
  PeriodicBox box = cell();
  if (deforming) box.velocity_gradient = {2.0, -1.0, 0.5};
  const double dt = 1e-4, alpha = 0.1, max_displacement = 2e-4;
  const Vec3 gravity{0.0, 0.0, -9.81};
  const Vec3 reference_length = box.length() * 0.999;
  auto integrate = [&](Particles& p, const std::vector<Vec3>& ref) {
    return deforming ? integrate_leapfrog_in_deforming_cell(p, dt, alpha, gravity, box, ref, reference_length,
                                                             max_displacement, 1)
                     : integrate_leapfrog(p, dt, alpha, gravity, &box, ref, max_displacement, 1);
  };
  Particles all = start;
  const bool moved_all = integrate(all, reference);
  bool moved_any = false;
  for (std::size_t q = 0; q < start.size(); ++q) {
    Particles one = single(start, q);
    const bool moved = integrate(one, {reference[q]});
    moved_any = moved_any || moved;
    EXPECT_EQ(all.position[q], one.position[0]) << "particle " << q;
    EXPECT_EQ(all.velocity[q], one.velocity[0]) << "particle " << q;
    EXPECT_EQ(all.angular_velocity[q], one.angular_velocity[0]) << "particle " << q;
  }
  EXPECT_EQ(moved_all, moved_any);
  // The wrapped particle came back in through x = lo, the blocked one kept its y velocity.
  EXPECT_LT(all.position[10].x, 1e-3);
  EXPECT_EQ(all.velocity[4].y, start.velocity[4].y);
}

}  // namespace

TEST(LeapfrogLanes, EachParticleAsIfIntegratedAloneInAFixedCell) { expect_same_as_alone(false); }

TEST(LeapfrogLanes, EachParticleAsIfIntegratedAloneInADeformingCell) { expect_same_as_alone(true); }

TEST(LeapfrogLanes, TheRebuildCheckSeesOneParticleAmongEight) {
  // Sixteen particles at rest on their references but one, which has moved 1.5x the limit:
  // the check of its group (eight-wide) must report it, wherever it sits in the group.
  for (std::size_t mover = 0; mover < 16; ++mover) {
    Particles p;
    std::vector<Vec3> reference;
    for (int q = 0; q < 16; ++q) {
      const Vec3 x{1e-3 * (q % 4) + 5e-4, 1e-3 * (q / 4) + 5e-4, 5e-4};
      p.add(x, 1e-4, {}, {}, 0, 2650.0);
      reference.push_back(x);
    }
    p.position[mover].x += 3e-4;
    const PeriodicBox box = cell();
    EXPECT_TRUE(integrate_leapfrog(p, 1e-6, 0.0, {}, &box, reference, 2e-4, 1)) << "mover " << mover;
    p.position[mover].x -= 3e-4;
    EXPECT_FALSE(integrate_leapfrog(p, 1e-6, 0.0, {}, &box, reference, 2e-4, 1)) << "mover " << mover;
  }
}
