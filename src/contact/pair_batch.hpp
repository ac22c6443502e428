#pragma once
// One batch of the pair pass (contact/pair_forces.cpp): up to kBatch listed pairs in structure-
// of-arrays form, filled and resolved by the kernels of contact/pair_batch-inl.hpp (one copy
// per SIMD level). Also the geometry of one pair, which the batches and the on-demand per-pair
// results evaluate with the same arithmetic. Internal to the contact layer.
#include <cmath>
#include <cstdint>

#include "contact/contact_kernel.hpp"
#include "contact/contact_properties.hpp"
#include "contact/rolling_resistance.hpp"
#include "geometry/periodic_box.hpp"
#include "model/particles.hpp"

namespace grainlab::pair_batch {

// Raw pointers to the particle arrays the pair loop reads, so that the compiler keeps them in
// registers instead of reloading each std::vector's data pointer after every store.
struct ParticleView {
  const Vec3* __restrict position;
  const Vec3* __restrict velocity;
  const Vec3* __restrict spin;
  const double* __restrict radius;
  const double* __restrict mass;
  const double* __restrict inertia;
  const std::uint16_t* __restrict material;
  explicit ParticleView(const Particles& p)
      : position(p.position.data()), velocity(p.velocity.data()), spin(p.angular_velocity.data()),
        radius(p.radius.data()), mass(p.mass.data()), inertia(p.inertia.data()), material(p.material.data()) {}
};

struct PairKinematics {
  ContactGeometry geometry;
  double lever_i;  // m, distance from the centre of i to the contact point
  double lever_j;
};

// Geometry and relative motion of a pair from its branch vector l = x_j - x_i (the minimum
// image in a periodic cell); true if the spheres touch. Branch-free: an open pair gets a zero
// overlap (and so zero forces) for the caller to discard.
// `velocity_difference` is v_j - v_i.
[[gnu::always_inline]] inline bool contact_kinematics(const Vec3& branch, double ri, double rj, const Vec3& velocity_difference, const Vec3& wi,
                               const Vec3& wj, double mi, double mj, double dt, PairKinematics& out) {
  const double distance2 = norm2(branch);
  const double contact_distance = ri + rj;
  const bool touching = distance2 < contact_distance * contact_distance;
  const double distance = std::sqrt(distance2);
  const double overlap = touching ? contact_distance - distance : 0.0;  // delta = R_i + R_j - d
  const Vec3 normal = branch * (1.0 / distance);                        // n, i -> j
  out.lever_i = ri - 0.5 * overlap;  // contact point mid-lens (docs/physics.md §1.1)
  out.lever_j = rj - 0.5 * overlap;
  ContactGeometry& g = out.geometry;
  g.overlap = overlap;
  g.normal = normal;
  // v_rel = (v_j + w_j x r_j) - (v_i + w_i x r_i), r_i = lever_i n, r_j = -lever_j n
  g.relative_velocity = velocity_difference - cross(wj, normal) * out.lever_j - cross(wi, normal) * out.lever_i;
  g.twist_angle = 0.5 * dt * dot(normal, wi + wj);
  g.effective_radius = ri * rj / contact_distance;  // 1/R* = 1/R_i + 1/R_j
  g.effective_mass = mi * mj / (mi + mj);
  return touching;
}

template <bool Periodic>
inline Vec3 branch_vector(const ParticleView& p, std::size_t i, std::uint32_t j, const PeriodicBox& box) {
  return Periodic ? box.minimum_image(p.position[j] - p.position[i]) : p.position[j] - p.position[i];
}

// A batch of consecutive listed pairs in structure-of-arrays form. The pair loop runs in three
// passes over a batch: gather the particle data (indexed; four or eight records at a time by
// transposes, geometry/vec3x4-inl.hpp and vec3x8-inl.hpp), resolve the contacts (a loop without branches or indexed
// memory access, which the compiler vectorises), then accumulate the forces in list order
// (branch-free; transposes back for the second members). Vectorising across contacts is
// what breaks the long dependency chain of one Hertz–Mindlin contact (three square roots, two
// divisions).
constexpr int kBatch = 64;
struct alignas(64) PairBatch {
  double branch_x[kBatch], branch_y[kBatch], branch_z[kBatch];  // l = x_j - x_i (minimum image)
  double dv_x[kBatch], dv_y[kBatch], dv_z[kBatch];              // v_j - v_i
  double wi_x[kBatch], wi_y[kBatch], wi_z[kBatch], wj_x[kBatch], wj_y[kBatch], wj_z[kBatch];
  double ri[kBatch], rj[kBatch], mi[kBatch], mj[kBatch];        // masses: the dashpots only
  double shear_x[kBatch], shear_y[kBatch], shear_z[kBatch];     // history in, updated history out
  double force_x[kBatch], force_y[kBatch], force_z[kBatch];     // on j; zero for an open pair
  double torque_i_x[kBatch], torque_i_y[kBatch], torque_i_z[kBatch];
  double torque_j_x[kBatch], torque_j_y[kBatch], torque_j_z[kBatch];
  double slip_work[kBatch];                                     // J, the caps' dissipation
  // What the stress sums read (contact/pair_stress_sums.hpp); zero for an open pair.
  double normal_stiffness[kBatch], touching[kBatch];  // N/m, 1 or 0
  // The moment law only (contact/rolling_resistance.hpp): the moments' history in and out, and
  // the moments of inertia of its dashpots.
  double roll_x[kBatch], roll_y[kBatch], roll_z[kBatch], twist[kBatch];
  double inertia_i[kBatch], inertia_j[kBatch];
  // The pairs' contact properties; unused when every pair has the same properties (one material).
  ContactPropertyLanes<kBatch> properties;
};

}  // namespace grainlab::pair_batch
