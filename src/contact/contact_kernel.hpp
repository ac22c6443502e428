#pragma once
// The one contact resolution used by grain–grain and grain–wall contacts alike.
// Convention (docs/physics.md §1.1): the contact is between body i and body j (j = the particle for
// wall contacts), `normal` is the unit vector from i towards j, `relative_velocity` is the
// velocity of j relative to i at the contact point; the force returned acts on j.
#include <algorithm>
#include <cmath>

#include "contact/contact_properties.hpp"
#include "contact/hertz_mindlin.hpp"
#include "geometry/vec3.hpp"

namespace grainlab {

struct ContactGeometry {
  double overlap;            // delta > 0, m
  Vec3 normal;               // unit, i -> j
  Vec3 relative_velocity;    // m/s, of j w.r.t. i at the contact point
  double twist_angle;        // rad, rotation of the pair about the normal during this step
  double effective_radius;   // R*, m
  double effective_mass;     // m*, kg (used by the dashpot only)
};

struct ContactResult {
  Vec3 force_on_j;             // N, normal + tangential
  double normal_force;         // N, scalar along the normal (elastic + dashpot), > 0 repulsive
  double normal_stiffness;     // N/m, tangent
  double tangential_stiffness; // N/m
  bool sliding;                // Coulomb cap active this step
  // J, the energy the Coulomb cap dissipated this step: the slip (|F_trial| - mu F_n)/k_t along
  // the force times mu F_n (docs/physics.md §13.6); 0 without sliding.
  double slip_work;
};

// Bring the stored tangential force into the current tangent plane (docs/physics.md §1.5):
// twist about the normal as YADE's ScGeom::rotate (F_s += theta n x F_s), then the
// small-rotation "tumbling" correction by projection onto the new tangent plane with the
// magnitude restored (Luding 2008 eq. 17, LAMMPS gk_rotate_rescale_vec). To first order in
// the rotation angle the projection equals YADE's F_s -= F_s x (n_old x n_new).
//
// Branch-free (selects instead of ifs), so that a loop over a batch of contacts vectorises
// (contact/pair_forces.cpp); the results are those of the branching form exactly.
[[gnu::always_inline]] inline void rotate_into_tangent_plane(Vec3& shear_force, const Vec3& normal, double twist_angle) {
  const double magnitude2 = norm2(shear_force);
  Vec3 f = shear_force + twist_angle * cross(normal, shear_force);
  f -= dot(f, normal) * normal;
  const double projected2 = norm2(f);
  // |F_s| = 0 gives f = 0 and projected2 = 0: the history stays zero.
  const double rescale = projected2 > 0.0 ? std::sqrt(magnitude2 / projected2) : 0.0;
  shear_force = f * rescale;
}

// Normal force: the elastic part plus, optionally, the dashpot.
template <bool Dashpot>
[[gnu::always_inline]] inline double contact_normal_force(const ContactProperties& props, const ElasticResponse& el, const ContactGeometry& g) {
  if constexpr (Dashpot) {
    const double normal_speed = dot(g.relative_velocity, g.normal);  // < 0 while approaching
    // F_d = -eta v_n with eta = -factor * beta * sqrt(k m*) (beta < 0): repulsive while approaching.
    const double eta = -el.dashpot_factor * props.damping_beta * std::sqrt(el.dashpot_stiffness * g.effective_mass);
    // No tension: the total normal force is clipped at zero (PFC dashpot "no-tension" mode,
    // dp_mode 1), so a separating pair is never pulled together by the dashpot.
    return std::max(el.normal_force - eta * normal_speed, 0.0);
  }
  return el.normal_force;
}

// Incremental tangential force with Coulomb cap, PFC/YADE form (docs/physics.md §1.4 (A)):
//   F_s <- rotate(F_s) - k_t v_t dt ;  if |F_s| > mu F_n : F_s <- mu F_n F_s/|F_s|.
template <class Law, bool Dashpot>
[[gnu::always_inline]] inline ContactResult resolve_contact(const ContactProperties& props, const ContactGeometry& g, Vec3& shear_force,
                                     double dt) {
  const ElasticResponse el = Law::elastic(props, g.effective_radius, g.overlap);
  const double normal_speed = dot(g.relative_velocity, g.normal);  // < 0 while approaching
  const double normal_force = contact_normal_force<Dashpot>(props, el, g);
  const Vec3 tangential_velocity = g.relative_velocity - normal_speed * g.normal;

  rotate_into_tangent_plane(shear_force, g.normal, g.twist_angle);
  shear_force -= (el.tangential_stiffness * dt) * tangential_velocity;
  const double limit = props.friction * normal_force;
  const double magnitude2 = norm2(shear_force);
  const bool sliding = magnitude2 > limit * limit;  // then magnitude2 > 0
  const double trial_magnitude = std::sqrt(magnitude2);
  shear_force *= sliding ? limit / trial_magnitude : 1.0;
  const double slip_work = sliding ? (trial_magnitude - limit) * limit / el.tangential_stiffness : 0.0;
  return {normal_force * g.normal + shear_force, normal_force, el.normal_stiffness, el.tangential_stiffness, sliding,
          slip_work};
}

}  // namespace grainlab
