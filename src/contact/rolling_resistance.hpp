#pragma once
// Rolling and twisting resistance: the moment sub-law of the one contact kernel
// (contact/contact_kernel.hpp), for grain–grain and grain–wall contacts alike
// (docs/physics.md §1.7).
//
// An elastic–plastic spring (and optional dashpot) on the relative rotation, type C of
// Ai et al. (2011, Powder Technol. 206:269, eqs. 12–17):
//   M_r <- rotate(M_r) - k_r (w_rel)_t dt ,  |M_r| <= mu_r R_r F_n ,   k_r = k_t R_r^2
//   M_t <- M_t - k_tw (w_rel . n) dt ,      |M_t| <= mu_tw R_r F_n ,  k_tw = k_t R_r^2
// with w_rel = w_j - w_i, R_r the rolling radius (1/R_r = 1/R_i + 1/R_j; R_r = R for a wall)
// and k_t the tangential stiffness of the contact law (Mindlin's 8 G* a, or the linear k_t).
// Without damping this is PFC's `rrlinear` (k_r = k_s R̄², M* = mu_r R̄ F_n) and LIGGGHTS'
// `rolling_friction epsd2` (k_r = k_t R_eff², no viscous torque). The optional dashpot is that of
// LIGGGHTS' `epsd` and Ai's eq. 16: C_r = 2 eta_r sqrt(I_r k_r), disabled while the spring is at
// its limit (Ai's f = 0).
#include <cmath>

#include "contact/contact_kernel.hpp"
#include "contact/contact_properties.hpp"
#include "geometry/contact_history.hpp"
#include "geometry/vec3.hpp"

namespace grainlab {

struct RollingKinematics {
  Vec3 relative_spin;              // rad/s, w_j - w_i
  double rolling_radius = 0.0;     // m, R_r
  double rolling_inertia = 0.0;    // kg m^2, I_r of the dashpot: 1/I_r = sum 1/(I + m R^2) (Ai eq. 17)
  double twisting_inertia = 0.0;   // kg m^2, of the twisting dashpot: 1/I_t = sum 1/I
};

struct RollingResult {
  Vec3 torque_on_j;     // N m, springs plus dashpots (on i: its negative)
  // J, the energy the two caps dissipated this step: as the Coulomb cap's slip work,
  // (|M_trial| - M_max) M_max / k per spring (docs/physics.md §13.6).
  double plastic_work;
};

// The dashpots' torques on j (Ai et al. 2011 eq. 16): -2 eta_r sqrt(I_r k_r) times the rolling
// rate, and -2 eta_r sqrt(I_t k_tw) times the twist rate about n; each off where its spring is at
// its limit (Ai's f = 0). Branch-free.
struct RollingDashpots {
  Vec3 rolling;     // N m, in the tangent plane
  double twisting;  // N m, about n
};
[[gnu::always_inline]] inline RollingDashpots rolling_dashpots(double damping_ratio, double stiffness,
                                                               const RollingKinematics& k, const Vec3& rolling_rate,
                                                               double twist_rate, bool rolling_at_limit,
                                                               bool twisting_at_limit) {
  const double rolling_damping = 2.0 * damping_ratio * std::sqrt(k.rolling_inertia * stiffness);
  const double twisting_damping = 2.0 * damping_ratio * std::sqrt(k.twisting_inertia * stiffness);
  return {(rolling_at_limit ? 0.0 : -rolling_damping) * rolling_rate,
          twisting_at_limit ? 0.0 : -twisting_damping * twist_rate};
}

// Branch-free (selects), so that a batch of contacts vectorises, as resolve_contact.
// `normal_force` >= 0 and `tangential_stiffness` are those the contact law gave this step. An
// open contact's results are meaningless and the caller discards them (as the force's).
[[gnu::always_inline]] inline RollingResult resolve_rolling(const ContactProperties& props, const Vec3& normal,
                                                            double twist_angle, const RollingKinematics& k,
                                                            double normal_force, double tangential_stiffness,
                                                            RollingHistory& h, double dt) {
  const double radius2 = k.rolling_radius * k.rolling_radius;
  const double stiffness = tangential_stiffness * radius2;  // k_r = k_tw = k_t R_r^2
  const double twist_rate = dot(k.relative_spin, normal);
  const Vec3 rolling_rate = k.relative_spin - twist_rate * normal;

  // Rolling: the stored moment follows the contact plane as the tangential force does.
  rotate_into_tangent_plane(h.rolling_moment, normal, twist_angle);
  h.rolling_moment -= (stiffness * dt) * rolling_rate;
  const double rolling_limit = props.rolling_friction * k.rolling_radius * normal_force;
  const double rolling2 = norm2(h.rolling_moment);
  const bool rolling_capped = rolling2 > rolling_limit * rolling_limit;  // then rolling2 > 0
  const double rolling_trial = std::sqrt(rolling2);
  h.rolling_moment *= rolling_capped ? rolling_limit / rolling_trial : 1.0;

  // Twisting: a scalar about the normal.
  const double twist_trial = h.twisting_moment - stiffness * dt * twist_rate;
  const double twisting_limit = props.twisting_friction * k.rolling_radius * normal_force;
  const double twist_magnitude = std::fabs(twist_trial);
  const bool twisting_capped = twist_magnitude > twisting_limit;
  h.twisting_moment = twisting_capped ? std::copysign(twisting_limit, twist_trial) : twist_trial;

  const double compliance = stiffness > 0.0 ? 1.0 / stiffness : 0.0;  // a linear law may set k_t = 0
  const double plastic_work = ((rolling_capped ? (rolling_trial - rolling_limit) * rolling_limit : 0.0) +
                               (twisting_capped ? (twist_magnitude - twisting_limit) * twisting_limit : 0.0)) *
                              compliance;
  const RollingDashpots d =
      rolling_dashpots(props.rolling_damping, stiffness, k, rolling_rate, twist_rate, rolling_capped, twisting_capped);
  return {h.rolling_moment + d.rolling + (h.twisting_moment + d.twisting) * normal, plastic_work};
}

// The moment law's torque on j for a contact as it is now, without changing its history (the
// on-demand per-contact results, as the tangential force is read back from its history): the
// stored spring moments plus the dashpots at the given relative spin, on while a spring is
// below its limit (a relative 1e-12 below: a capped moment is the limit up to rounding).
template <class Inertias>
inline Vec3 stored_rolling_torque(const ContactProperties& props, const Vec3& normal, double rolling_radius,
                                  const RollingHistory& h, const Vec3& relative_spin, double tangential_stiffness,
                                  double normal_force, Inertias&& inertias) {
  if (!(props.rolling_damping > 0.0)) return h.rolling_moment + h.twisting_moment * normal;
  RollingKinematics k;
  inertias(k);
  const double stiffness = tangential_stiffness * (rolling_radius * rolling_radius);  // as resolve_rolling rounds it
  const double twist_rate = dot(relative_spin, normal);
  const double below = 1.0 - 1e-12;
  const double rolling_limit = props.rolling_friction * rolling_radius * normal_force * below;
  const double twisting_limit = props.twisting_friction * rolling_radius * normal_force * below;
  const RollingDashpots d = rolling_dashpots(props.rolling_damping, stiffness, k, relative_spin - twist_rate * normal,
                                             twist_rate, !(norm2(h.rolling_moment) < rolling_limit * rolling_limit),
                                             !(std::fabs(h.twisting_moment) < twisting_limit));
  return h.rolling_moment + d.rolling + (h.twisting_moment + d.twisting) * normal;
}

// The effective rotational inertias of a pair's dashpots: about the contact point for rolling
// (I + m R^2 of each sphere, Ai et al. 2011 eq. 17), about the centres for twisting. A wall
// contact takes the particle's own: I + m R^2 and I.
[[gnu::always_inline]] inline void pair_rolling_inertias(double inertia_i, double mass_i, double radius_i,
                                                         double inertia_j, double mass_j, double radius_j,
                                                         RollingKinematics& k) {
  const double about_contact_i = inertia_i + mass_i * radius_i * radius_i;
  const double about_contact_j = inertia_j + mass_j * radius_j * radius_j;
  k.rolling_inertia = about_contact_i * about_contact_j / (about_contact_i + about_contact_j);
  k.twisting_inertia = inertia_i * inertia_j / (inertia_i + inertia_j);
}

}  // namespace grainlab
