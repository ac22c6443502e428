// A sphere pressed on a wall by a constant normal force and driven tangentially
// (docs/physics.md §1.4): Mindlin no-slip stiffness k_t = 8 G* sqrt(R* delta), sliding at mu F_n,
// elastic unloading on reversal, no energy created.
#include <gtest/gtest.h>

#include <cstdio>

#include "contact/contact_properties.hpp"
#include "support/models.hpp"

using namespace grainlab;
using namespace grainlab::test;

namespace {

struct Rig {
  Simulation sim;
  double normal_load = 1.0;  // N
  double radius = 1e-3;
  double tangential_force() const { return sim.walls[0].contact_force.empty() ? 0.0 : sim.walls[0].contact_force[0].x; }
  double normal_force() const { return sim.walls[0].contact_normal_force[0]; }
  double x() const { return sim.particles.position[0].x; }
  void drive(double speed) { sim.particles.velocity[0].x = speed; }
};

// Sphere resting on the plane z = 0 under a dead load, translation in x and y and all spins
// blocked (the x velocity is the drive), z free and damped to rest first.
void build(Rig& rig, double friction) {
  Simulation& sim = rig.sim;
  sim.materials = {grain_material(friction)};
  const Material& m = sim.materials[0];
  const double e_star = same_material_effective_youngs(m);
  const double delta = std::pow(3 * rig.normal_load / (4 * e_star * std::sqrt(rig.radius)), 2.0 / 3.0);
  sim.particles.add({0, 0, rig.radius - delta}, rig.radius, {}, {}, 0, m.density, {0, 0, -rig.normal_load},
                    kBlockX | kBlockY | kBlockSpinX | kBlockSpinY | kBlockSpinZ);
  sim.walls = {plane_wall({0, 0, 0}, {0, 0, 1})};
  sim.settings.time_step = 0.1 * rayleigh_time_step(rig.radius, m.density, m.shear_modulus, m.poisson_ratio);
  sim.settings.local_damping = 0.7;
  sim.settings.skin = 0.1 * rig.radius;
  sim.initialize();
  for (int s = 0; s < 2000; ++s) sim.advance();
}

}  // namespace

TEST(MindlinTangential, StiffnessSlidingAndElasticUnloading) {
  Rig rig;
  const double mu = 0.3;
  build(rig, mu);
  Simulation& sim = rig.sim;
  const Material& m = sim.materials[0];
  ASSERT_NEAR(rig.normal_force() / rig.normal_load, 1.0, 1e-9);  // at rest under the dead load

  // Mindlin: k_t = 8 G* a, a = sqrt(R* delta), G* = G / (2 (2 - nu)) for the same-material half-space.
  const double e_star = same_material_effective_youngs(m);
  const double delta = std::pow(3 * rig.normal_load / (4 * e_star * std::sqrt(rig.radius)), 2.0 / 3.0);
  const double g_star = m.shear_modulus / (2 * (2 - m.poisson_ratio));
  const double k_t = 8 * g_star * std::sqrt(rig.radius * delta);
  const double slip_force = mu * rig.normal_load;
  const double slip_displacement = slip_force / k_t;

  // 1. Small displacement (20 % of the slip displacement): F_t = -k_t u exactly (no slip).
  const double speed = slip_displacement / (2000 * sim.settings.time_step);  // 2000 steps to slip
  const double x0 = rig.x();
  double work = 0.0;  // work done on the sphere by the tangential contact force
  auto step = [&] {
    const double before = rig.x();
    const double f = rig.tangential_force();
    sim.advance();
    work += 0.5 * (f + rig.tangential_force()) * (rig.x() - before);  // trapezoid: exact for a linear spring
  };
  rig.drive(speed);
  while (rig.x() - x0 < 0.2 * slip_displacement) step();
  const double u = rig.x() - x0;
  const double measured_stiffness = -rig.tangential_force() / u;
  std::printf("  k_t measured %.6e N/m, Mindlin 8 G* a = %.6e N/m (%+.2e)\n", measured_stiffness, k_t,
              measured_stiffness / k_t - 1);
  EXPECT_NEAR(measured_stiffness / k_t, 1.0, 1e-6);  // constant normal force: the law is linear here

  // 2. Reverse before slip: unloads along the same line back to zero force at the start, no
  // net work (elastic, no energy created or lost).
  rig.drive(-speed);
  while (rig.x() > x0) step();
  std::printf("  back at start: F_t = %.3e N (slip force %.3e N), net work %.3e J (stored at turn %.3e J)\n",
              rig.tangential_force(), slip_force, work, 0.5 * k_t * u * u);
  EXPECT_LT(std::abs(rig.tangential_force()), 1e-3 * slip_force);
  EXPECT_LT(std::abs(work), 1e-6 * 0.5 * k_t * u * u);

  // 3. Drive past the slip displacement: the force saturates at exactly mu F_n.
  rig.drive(speed);
  while (rig.x() - x0 < 3 * slip_displacement) step();
  std::printf("  sliding: |F_t| / (mu F_n) - 1 = %.2e\n", -rig.tangential_force() / (mu * rig.normal_force()) - 1);
  EXPECT_NEAR(-rig.tangential_force() / (mu * rig.normal_force()), 1.0, 1e-12);

  // 4. Reverse: elastic unloading with slope k_t from the cap, then slip the other way.
  const double x_turn = rig.x();
  const double f_turn = rig.tangential_force();
  rig.drive(-speed);
  while (x_turn - rig.x() < slip_displacement) step();  // half of the 2 * slip force swing
  const double unloading_stiffness = (rig.tangential_force() - f_turn) / (rig.x() - x_turn) * -1.0;
  std::printf("  unloading stiffness %.6e N/m (k_t %.6e)\n", unloading_stiffness, k_t);
  EXPECT_NEAR(unloading_stiffness / k_t, 1.0, 1e-6);
  while (x_turn - rig.x() < 4 * slip_displacement) step();
  EXPECT_NEAR(rig.tangential_force() / (mu * rig.normal_force()), 1.0, 1e-12);
  // Frictional sliding only dissipates: the contact force did net negative work on the sphere.
  EXPECT_LT(work, 0.0);
}
