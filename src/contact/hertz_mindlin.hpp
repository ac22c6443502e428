#pragma once
// Hertz normal force + Mindlin no-slip tangential stiffness, as PFC's `hertz` model and
// YADE's Law2_ScGeom_MindlinPhys_Mindlin define them (docs/physics.md §1.3–§1.4).
#include <cmath>

#include "contact/contact_properties.hpp"

namespace grainlab {

struct ElasticResponse {
  double normal_force;          // N, elastic part, >= 0
  double normal_stiffness;      // N/m, tangent dF_n/d(overlap)
  double tangential_stiffness;  // N/m
  double dashpot_stiffness;     // N/m, the stiffness the dashpot coefficient is scaled with
  double dashpot_factor;        // 2 sqrt(5/6) (Hertz, Tsuji 1992) or 2 (linear)
};

struct HertzMindlin {
  [[gnu::always_inline]] static ElasticResponse elastic(const ContactProperties& c, double effective_radius, double overlap) {
    const double contact_radius = std::sqrt(effective_radius * overlap);        // a = sqrt(R* delta)
    ElasticResponse r;
    r.normal_force = (4.0 / 3.0) * c.effective_youngs * contact_radius * overlap;  // F_n = 4/3 E* sqrt(R*) delta^{3/2}
    r.normal_stiffness = 2.0 * c.effective_youngs * contact_radius;               // k_n = 2 E* a
    r.tangential_stiffness = 8.0 * c.effective_shear * contact_radius;            // k_t = 8 G* a (Mindlin 1949)
    r.dashpot_stiffness = r.normal_stiffness;
    r.dashpot_factor = 2.0 * std::sqrt(5.0 / 6.0);  // eta_n = -2 sqrt(5/6) beta sqrt(k_n m*) (Tsuji et al. 1992; LIGGGHTS hertz)
    return r;
  }
  // Stored energy of the Hertz normal spring: integral of F_n d(delta) = 8/15 E* sqrt(R*) delta^{5/2}.
  static double normal_energy(const ContactProperties& c, double effective_radius, double overlap) {
    return (8.0 / 15.0) * c.effective_youngs * std::sqrt(effective_radius * overlap) * overlap * overlap;
  }
};

// Linear spring (PFC `linear`, LAMMPS hooke): F_n = k_n delta, constant k_t.
struct LinearSpring {
  [[gnu::always_inline]] static ElasticResponse elastic(const ContactProperties& c, double /*effective_radius*/, double overlap) {
    ElasticResponse r;
    r.normal_force = c.normal_stiffness * overlap;
    r.normal_stiffness = c.normal_stiffness;
    r.tangential_stiffness = c.tangential_stiffness;
    r.dashpot_stiffness = c.normal_stiffness;
    r.dashpot_factor = 2.0;  // eta_n = -2 beta sqrt(k_n m*): exact restitution e for a linear spring-dashpot
    return r;
  }
  static double normal_energy(const ContactProperties& c, double, double overlap) {
    return 0.5 * c.normal_stiffness * overlap * overlap;
  }
};

}  // namespace grainlab
