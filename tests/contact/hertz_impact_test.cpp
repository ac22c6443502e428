// Head-on elastic impacts against Hertz theory (docs/physics.md §9, Chung & Ooi 2011 tests 1–2).
#include <gtest/gtest.h>

#include <cstdio>

#include "support/models.hpp"

using namespace grainlab;
using namespace grainlab::test;

namespace {

struct ImpactRecord {
  double max_overlap = 0, max_force = 0, duration = 0, rebound_speed = 0;
};

// Runs until the contact has opened again; overlap/force sampled every step.
template <class OverlapFn, class ForceFn, class SpeedFn>
ImpactRecord record_impact(Simulation& sim, OverlapFn overlap, ForceFn force, SpeedFn speed) {
  ImpactRecord r;
  bool started = false;
  std::uint64_t touching_steps = 0;
  for (int s = 0; s < 2000000; ++s) {
    sim.advance();
    const double d = overlap();
    if (d > 0) {
      started = true;
      ++touching_steps;
      r.max_overlap = std::max(r.max_overlap, d);
      r.max_force = std::max(r.max_force, force());
    } else if (started) {
      break;
    }
  }
  // The contact is active for touching_steps force evaluations, each standing for one dt.
  r.duration = touching_steps * sim.settings.time_step;
  r.rebound_speed = speed();
  return r;
}

void report(const char* what, const ImpactRecord& r, const HertzImpact& t, double speed) {
  std::printf("  %s: delta_max %.5g (Hertz %.5g, %+.3f%%), F_max %.5g N (%.5g, %+.3f%%), t_c %.5g s (%.5g, %+.3f%%), "
              "rebound/impact speed - 1 = %+.2e\n",
              what, r.max_overlap, t.max_overlap, 100 * (r.max_overlap / t.max_overlap - 1), r.max_force, t.max_force,
              100 * (r.max_force / t.max_force - 1), r.duration, t.duration, 100 * (r.duration / t.duration - 1),
              r.rebound_speed / speed - 1);
}

}  // namespace

TEST(HertzImpact, TwoIdenticalSpheresHeadOn) {
  Simulation sim;
  sim.materials = {grain_material(0.3)};
  const double radius = 1e-3, speed = 1.0;  // each sphere at 0.5 m/s: closing speed 1 m/s
  const double density = sim.materials[0].density;
  sim.particles.add({-radius - 1e-6, 0, 0}, radius, {0.5 * speed, 0, 0}, {}, 0, density);
  sim.particles.add({radius + 1e-6, 0, 0}, radius, {-0.5 * speed, 0, 0}, {}, 0, density);
  const double mass = sim.particles.mass[0];
  const HertzImpact theory = hertz_impact(0.5 * mass, 0.5 * radius, same_material_effective_youngs(sim.materials[0]), speed);
  // 1/2000 of the contact time: discretisation error of the duration well below 0.1 %.
  sim.settings.time_step = theory.duration / 2000.0;
  sim.settings.skin = 0.1 * radius;
  sim.initialize();
  ASSERT_LT(sim.settings.time_step, rayleigh_time_step(radius, density, 12e9, 0.15));

  const ImpactRecord r = record_impact(
      sim, [&] { return sim.pair_results().touching.empty() || !sim.pair_results().touching[0] ? 0.0 : sim.pair_results().overlap[0]; },
      [&] { return sim.pair_results().normal_force[0]; },
      [&] { return sim.particles.velocity[1].x - sim.particles.velocity[0].x; });
  report("sphere-sphere", r, theory, speed);

  // Analytic (Hertz): delta_max, F_max, t_c; tolerance 1 %.
  EXPECT_NEAR(r.max_overlap / theory.max_overlap, 1.0, 1e-3);  // issue asks 1 %; we hold 0.1 %
  EXPECT_NEAR(r.max_force / theory.max_force, 1.0, 1e-3);
  EXPECT_NEAR(r.duration / theory.duration, 1.0, 2e-3);  // dt = t_c/2000 and the 4-digit constant 2.868
  // Elastic: rebound (separation) speed equals the impact speed within 0.1 %.
  EXPECT_NEAR(r.rebound_speed / speed, 1.0, 1e-6);  // issue asks 0.1 %
}

TEST(HertzImpact, SphereOnPlaneWall) {
  Simulation sim;
  sim.materials = {grain_material(0.3)};
  const double radius = 1e-3, speed = 0.5;
  sim.particles.add({0, 0, radius + 1e-6}, radius, {0, 0, -speed}, {}, 0, sim.materials[0].density);
  sim.walls = {plane_wall({0, 0, 0}, {0, 0, 1})};
  const double mass = sim.particles.mass[0];
  // Wall as an elastic half-space of the same material, R* = R (PFC 5, docs/physics.md §1.3).
  const HertzImpact theory = hertz_impact(mass, radius, same_material_effective_youngs(sim.materials[0]), speed);
  sim.settings.time_step = theory.duration / 2000.0;
  sim.settings.skin = 0.1 * radius;
  sim.initialize();

  const Wall& wall = sim.walls[0];
  const ImpactRecord r = record_impact(
      sim, [&] { return wall.contact_overlap.empty() ? 0.0 : wall.contact_overlap[0]; },
      [&] { return wall.contact_normal_force[0]; }, [&] { return sim.particles.velocity[0].z; });
  report("sphere-wall", r, theory, speed);

  EXPECT_NEAR(r.max_overlap / theory.max_overlap, 1.0, 1e-3);  // issue asks 1 %; we hold 0.1 %
  EXPECT_NEAR(r.max_force / theory.max_force, 1.0, 1e-3);
  EXPECT_NEAR(r.duration / theory.duration, 1.0, 2e-3);  // dt = t_c/2000 and the 4-digit constant 2.868
  EXPECT_NEAR(r.rebound_speed / speed, 1.0, 1e-6);  // issue asks 0.1 %
  // After separation the wall holds no contact and no force.
  EXPECT_EQ(wall.contact_count, 0u);
  EXPECT_EQ(wall.force.z, 0.0);
}

TEST(HertzImpact, RigidAndMirrorWallConventionsChangeStiffnessAsDocumented) {
  // rigid: E* = E/(1-nu^2) = 2 G/(1-nu) (twice the half-space value); mirror sphere: R* = R/2.
  const double radius = 1e-3, speed = 0.5;
  for (WallConvention convention : {WallConvention::rigid, WallConvention::mirror_sphere}) {
    Simulation sim;
    sim.materials = {grain_material(0.3)};
    sim.particles.add({0, 0, radius + 1e-6}, radius, {0, 0, -speed}, {}, 0, sim.materials[0].density);
    sim.walls = {plane_wall({0, 0, 0}, {0, 0, 1})};
    sim.settings.wall_convention = convention;
    const double e_half = same_material_effective_youngs(sim.materials[0]);
    const double e_star = convention == WallConvention::rigid ? 2 * e_half : e_half;
    const double r_star = convention == WallConvention::mirror_sphere ? 0.5 * radius : radius;
    const HertzImpact theory = hertz_impact(sim.particles.mass[0], r_star, e_star, speed);
    sim.settings.time_step = theory.duration / 2000.0;
    sim.settings.skin = 0.1 * radius;
    sim.initialize();
    const Wall& wall = sim.walls[0];
    const ImpactRecord r = record_impact(
        sim, [&] { return wall.contact_overlap.empty() ? 0.0 : wall.contact_overlap[0]; },
        [&] { return wall.contact_normal_force[0]; }, [&] { return sim.particles.velocity[0].z; });
    report(convention == WallConvention::rigid ? "rigid wall" : "mirror-sphere wall", r, theory, speed);
    EXPECT_NEAR(r.max_force / theory.max_force, 1.0, 1e-3);
    EXPECT_NEAR(r.duration / theory.duration, 1.0, 2e-3);  // dt = t_c/2000 and the 4-digit constant 2.868
  }
}
