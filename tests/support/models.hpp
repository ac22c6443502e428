#pragma once
// Small programmatic models for the physics tests.
#include <cmath>

#include "engine/simulation.hpp"
#include "integrate/time_step.hpp"

namespace grainlab::test {

// The paper's grain material (Allulakshmi et al. 2021): G = 12 GPa, nu = 0.15, rho = 2650.
inline Material grain_material(double friction = 0.3, double restitution = 1.0) {
  Material m;
  m.name = "grain";
  m.density = 2650.0;
  m.shear_modulus = 12e9;
  m.poisson_ratio = 0.15;
  m.friction = friction;
  m.restitution = restitution;
  return m;
}

inline Wall plane_wall(const Vec3& point, const Vec3& normal, std::uint16_t material = 0) {
  Wall w;
  w.type = WallType::plane;
  w.point = point;
  w.normal = normal * (1.0 / norm(normal));
  w.material = material;
  return w;
}

// E* and R* of identical spheres (docs/physics.md §1.2): E* = G/(1-nu) for two bodies of the same material.
inline double same_material_effective_youngs(const Material& m) { return m.shear_modulus / (1.0 - m.poisson_ratio); }

// Hertz's elastic impact (docs/physics.md §9; Chung & Ooi 2011), v = relative normal speed.
struct HertzImpact {
  double max_overlap, max_force, duration;
};
inline HertzImpact hertz_impact(double effective_mass, double effective_radius, double effective_youngs, double v) {
  HertzImpact h;
  h.max_overlap = std::pow(15.0 * effective_mass * v * v / (16.0 * effective_youngs * std::sqrt(effective_radius)), 0.4);
  h.max_force = (4.0 / 3.0) * effective_youngs * std::sqrt(effective_radius) * std::pow(h.max_overlap, 1.5);
  h.duration = 2.868 * std::pow(effective_mass * effective_mass / (effective_radius * effective_youngs * effective_youngs * v), 0.2);
  return h;
}

}  // namespace grainlab::test
