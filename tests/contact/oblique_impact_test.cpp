// Oblique impacts of a sphere on a frictional plane wall (docs/physics.md §9; Chung & Ooi 2011
// tests 4–6), against rigid-body impulse theory.
#include <gtest/gtest.h>

#include <cstdio>

#include "support/models.hpp"

using namespace grainlab;
using namespace grainlab::test;

namespace {

struct Rebound {
  double normal_speed, tangential_speed, spin_y;  // after the contact has opened
};

// Sphere of radius R moving (V_t, 0, -V_n) onto the plane z = 0; wall of the same material.
Rebound impact(Simulation& sim, double radius, double normal_speed, double tangential_speed, double time_step) {
  sim.particles.add({0, 0, radius + 1e-7}, radius, {tangential_speed, 0, -normal_speed}, {}, 0, sim.materials[0].density);
  sim.walls = {plane_wall({0, 0, 0}, {0, 0, 1})};
  sim.settings.time_step = time_step;
  sim.settings.skin = 0.05 * radius;
  sim.initialize();
  bool touched = false;
  for (int s = 0; s < 1000000; ++s) {
    sim.advance();
    const bool touching = sim.walls[0].contact_count > 0;
    if (touching) touched = true;
    if (touched && !touching) break;
  }
  EXPECT_TRUE(touched);
  return {sim.particles.velocity[0].z, sim.particles.velocity[0].x, sim.particles.angular_velocity[0].y};
}

}  // namespace

// Gross sliding throughout the impact when tan(theta) >= (7/2) mu (1 + e):
// dV_t = -mu (1 + e) V_n, spin = (5/2) mu (1 + e) V_n / R.
TEST(ObliqueImpact, GrossSlidingMatchesRigidBodyImpulseTheory) {
  const double radius = 1e-3, v_n = 1.0, mu = 0.1;
  for (double restitution : {1.0, 0.6}) {
    for (double tan_theta : {1.0, 2.0, 4.0}) {  // all >= 7/2 mu (1 + e) = 0.7
      Simulation sim;
      sim.materials = {grain_material(mu, restitution)};
      const double m = sim.materials[0].density * 4.0 / 3.0 * M_PI * radius * radius * radius;
      const HertzImpact h = hertz_impact(m, radius, same_material_effective_youngs(sim.materials[0]), v_n);
      const Rebound r = impact(sim, radius, v_n, tan_theta * v_n, h.duration / 2000);
      const double e = r.normal_speed / v_n;  // measured normal restitution
      const double vt_theory = tan_theta * v_n - mu * (1 + e) * v_n;
      const double spin_theory = 2.5 * mu * (1 + e) * v_n / radius;
      std::printf("  e_input %.2f e %.4f tan %.1f: V_t' %.5f (theory %.5f, %+.3f%%), w' %.3f (theory %.3f, %+.3f%%)\n",
                  restitution, e, tan_theta, r.tangential_speed, vt_theory,
                  100 * (r.tangential_speed / vt_theory - 1), r.spin_y, spin_theory, 100 * (r.spin_y / spin_theory - 1));
      EXPECT_NEAR(r.tangential_speed / vt_theory, 1.0, 0.01);  // issue asks 2 %
      EXPECT_NEAR(r.spin_y / spin_theory, 1.0, 0.01);
      if (restitution == 1.0) {
        EXPECT_NEAR(e, 1.0, 1e-6);
      }
    }
  }
}

// Sticking: a linear spring law with k_t / k_n = 2/7 makes the tangential motion of the
// contact point a harmonic oscillator with the same period as the normal one (omega_t^2 =
// k_t (1/m + R^2/I) = 7/2 k_t/m = k_n/m). With no slip (tan theta < mu k_n / k_t = 3.5 mu) the
// contact-point velocity is exactly reversed: V_t' = 3/7 V_t and spin = -10/7 V_t / R.
TEST(ObliqueImpact, StickingRegimeReversesContactPointVelocity) {
  const double radius = 1e-3, v_n = 1.0, mu = 0.5, tan_theta = 0.5;
  Simulation sim;
  sim.settings.contact_law = ContactLaw::linear_spring;
  Material m = grain_material(mu);
  m.normal_stiffness = 2e7;                      // per body; wall and sphere in series: k_n = 1e7 N/m
  m.tangential_stiffness = 2.0 / 7.0 * m.normal_stiffness;
  sim.materials = {m};
  const double mass = m.density * 4.0 / 3.0 * M_PI * radius * radius * radius;
  const double contact_time = M_PI * std::sqrt(mass / 1e7);
  const Rebound r = impact(sim, radius, v_n, tan_theta * v_n, contact_time / 4000);
  const double vt_theory = 3.0 / 7.0 * tan_theta * v_n, spin_theory = 10.0 / 7.0 * tan_theta * v_n / radius;
  std::printf("  sticking: e %.5f, V_t' %.5f (theory %.5f, %+.3f%%), w' %.3f (theory %.3f, %+.3f%%)\n",
              r.normal_speed / v_n, r.tangential_speed, vt_theory, 100 * (r.tangential_speed / vt_theory - 1), r.spin_y,
              spin_theory, 100 * (r.spin_y / spin_theory - 1));
  // delta_max / R = 1e-3 shortens the lever arm (R - delta/2) by < 0.05 %; time discretisation adds < 0.1 %.
  EXPECT_NEAR(r.tangential_speed / vt_theory, 1.0, 5e-3);
  EXPECT_NEAR(r.spin_y / spin_theory, 1.0, 5e-3);
  EXPECT_NEAR(r.normal_speed / v_n, 1.0, 1e-6);
}
