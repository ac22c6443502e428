#pragma once
// One batch of the pair pass (contact/pair_forces.cpp): up to kBatch listed pairs in structure-
// of-arrays form, the gathers that fill it from the particle arrays (indexed; eight records at
// a time by transposes, geometry/vec3x8.hpp) and the vectorised resolution of its contacts by
// the one contact kernel. Also the geometry of one pair, which the on-demand per-pair results
// evaluate with the same arithmetic. Internal to the contact layer.
#include <cmath>
#include <cstdint>

#include "contact/contact_kernel.hpp"
#include "contact/contact_properties.hpp"
#include "geometry/periodic_box.hpp"
#include "geometry/vec3x8.hpp"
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
  const std::uint16_t* __restrict material;
  explicit ParticleView(const Particles& p)
      : position(p.position.data()), velocity(p.velocity.data()), spin(p.angular_velocity.data()),
        radius(p.radius.data()), mass(p.mass.data()), material(p.material.data()) {}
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
inline bool contact_kinematics(const Vec3& branch, double ri, double rj, const Vec3& velocity_difference, const Vec3& wi,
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
// passes over a batch: gather the particle data (indexed; eight records at a time by
// transposes, geometry/vec3x8.hpp), resolve the contacts (a loop without branches or indexed
// memory access, which the compiler vectorises), then accumulate the forces in list order
// (branch-free; transposes back for the second members). Vectorising across contacts is
// what breaks the long dependency chain of one Hertz–Mindlin contact (three square roots, two
// divisions).
constexpr int kBatch = 64;
struct alignas(64) PairBatch {
  double branch_x[kBatch], branch_y[kBatch], branch_z[kBatch];  // l = x_j - x_i (minimum image)
  double dv_x[kBatch], dv_y[kBatch], dv_z[kBatch];              // v_j - v_i
  double wi_x[kBatch], wi_y[kBatch], wi_z[kBatch], wj_x[kBatch], wj_y[kBatch], wj_z[kBatch];
  double ri[kBatch], rj[kBatch], mi[kBatch], mj[kBatch];        // masses: the dashpot only
  double shear_x[kBatch], shear_y[kBatch], shear_z[kBatch];     // history in, updated history out
  double force_x[kBatch], force_y[kBatch], force_z[kBatch];     // on j; zero for an open pair
  double torque_i_x[kBatch], torque_i_y[kBatch], torque_i_z[kBatch];
  double torque_j_x[kBatch], torque_j_y[kBatch], torque_j_z[kBatch];
  double slip_work[kBatch];                                     // J, the Coulomb cap's dissipation
  // The pairs' contact properties; unused when every pair has the same properties (one material).
  ContactPropertyLanes<kBatch> properties;
};

template <class Law, bool Dashpot, bool Uniform>
void resolve_batch(PairBatch& __restrict b, int count, double dt, const ContactProperties& uniform) {
  for (int m = 0; m < count; ++m) {
    PairKinematics c;
    const bool touching = contact_kinematics(
        {b.branch_x[m], b.branch_y[m], b.branch_z[m]}, b.ri[m], b.rj[m], {b.dv_x[m], b.dv_y[m], b.dv_z[m]},
        {b.wi_x[m], b.wi_y[m], b.wi_z[m]}, {b.wj_x[m], b.wj_y[m], b.wj_z[m]}, Dashpot ? b.mi[m] : 1.0,
        Dashpot ? b.mj[m] : 1.0, dt, c);
    ContactProperties props = uniform;
    if constexpr (!Uniform) props = b.properties.get(m, uniform);
    Vec3 shear{b.shear_x[m], b.shear_y[m], b.shear_z[m]};
    const ContactResult r = resolve_contact<Law, Dashpot>(props, c.geometry, shear, dt);
    // Torques: tau_i = r_i x F_i = -lever_i n x F_j ; tau_j = r_j x F_j = -lever_j n x F_j.
    const Vec3 n_cross_f = cross(c.geometry.normal, r.force_on_j);
    const Vec3 torque_i = n_cross_f * (-c.lever_i), torque_j = n_cross_f * (-c.lever_j);
    // Open contact: no force, and its tangential history is dropped (YADE requestErase; LAMMPS touch = 0).
    store_lane(b.shear_x, b.shear_y, b.shear_z, m, touching ? shear : Vec3{});
    store_lane(b.force_x, b.force_y, b.force_z, m, touching ? r.force_on_j : Vec3{});
    store_lane(b.torque_i_x, b.torque_i_y, b.torque_i_z, m, touching ? torque_i : Vec3{});
    store_lane(b.torque_j_x, b.torque_j_y, b.torque_j_z, m, touching ? torque_j : Vec3{});
    b.slip_work[m] = touching ? r.slip_work : 0.0;
  }
}

// The radii (and with a dashpot the masses) of pairs [0, count) whose indices are gathered.
template <bool Dashpot>
inline void gather_scalars(const ParticleView& p, const std::uint32_t* __restrict first,
                           const std::uint32_t* __restrict second, PairBatch& __restrict b, int count) {
  for (int m = 0; m < count; ++m) {
    b.ri[m] = p.radius[first[m]], b.rj[m] = p.radius[second[m]];
    if constexpr (Dashpot) b.mi[m] = p.mass[first[m]], b.mj[m] = p.mass[second[m]];
  }
}

// The contact properties of pairs [0, count) of a batch whose indices are gathered (more than
// one material).
inline void gather_properties(const ParticleView& p, const ContactPropertyTable& table,
                              const std::uint32_t* __restrict first, const std::uint32_t* __restrict second,
                              PairBatch& __restrict b, int count) {
  for (int m = 0; m < count; ++m) b.properties.set(m, table(p.material[first[m]], p.material[second[m]]));
}

// The 3-vectors of pairs [0, count) of a batch whose indices and scalars are gathered: the
// branch vectors (minimum image), the velocity differences (plus the cell's flow), both spins,
// and the tangential histories `shear[0, count)`. Eight pairs at a time by record transposes
// where the instruction set has them (geometry/vec3x8.hpp; the same operations lane by
// lane, so the same values), the rest one by one.
template <bool Periodic>
inline void gather_vectors(const ParticleView& p, const PeriodicBox& box, bool deforming,
                           const std::uint32_t* __restrict first, const std::uint32_t* __restrict second,
                           const Vec3* __restrict shear, PairBatch& __restrict b, int count) {
  int m = 0;
#ifdef GRAINLAB_VEC3X8
  for (; m + 8 <= count; m += 8) {
    const simd::Components8 xi = simd::load_transpose(p.position, first + m);
    const simd::Components8 xj = simd::load_transpose(p.position, second + m);
    simd::Components8 l{_mm512_sub_pd(xj.x, xi.x), _mm512_sub_pd(xj.y, xi.y), _mm512_sub_pd(xj.z, xi.z)};
    if constexpr (Periodic) l = simd::minimum_image(box, l);
    _mm512_store_pd(b.branch_x + m, l.x), _mm512_store_pd(b.branch_y + m, l.y), _mm512_store_pd(b.branch_z + m, l.z);
    const simd::Components8 vi = simd::load_transpose(p.velocity, first + m);
    const simd::Components8 vj = simd::load_transpose(p.velocity, second + m);
    __m512d dv[3] = {_mm512_sub_pd(vj.x, vi.x), _mm512_sub_pd(vj.y, vi.y), _mm512_sub_pd(vj.z, vi.z)};
    if constexpr (Periodic)
      if (deforming)  // + L l, PeriodicBox::flow_velocity
        for (int a = 0; a < 3; ++a) {
          const __m512d la = a == 0 ? l.x : (a == 1 ? l.y : l.z);
          dv[a] = _mm512_add_pd(dv[a], _mm512_mul_pd(_mm512_set1_pd(box.velocity_gradient[a]), la));
        }
    _mm512_store_pd(b.dv_x + m, dv[0]), _mm512_store_pd(b.dv_y + m, dv[1]), _mm512_store_pd(b.dv_z + m, dv[2]);
    const simd::Components8 wi = simd::load_transpose(p.spin, first + m);
    const simd::Components8 wj = simd::load_transpose(p.spin, second + m);
    _mm512_store_pd(b.wi_x + m, wi.x), _mm512_store_pd(b.wi_y + m, wi.y), _mm512_store_pd(b.wi_z + m, wi.z);
    _mm512_store_pd(b.wj_x + m, wj.x), _mm512_store_pd(b.wj_y + m, wj.y), _mm512_store_pd(b.wj_z + m, wj.z);
    const simd::Components8 s = simd::load_consecutive(shear + m);
    _mm512_store_pd(b.shear_x + m, s.x), _mm512_store_pd(b.shear_y + m, s.y), _mm512_store_pd(b.shear_z + m, s.z);
  }
#endif
  for (; m < count; ++m) {
    const std::uint32_t i = first[m], j = second[m];
    const Vec3 l = branch_vector<Periodic>(p, i, j, box);
    b.branch_x[m] = l.x, b.branch_y[m] = l.y, b.branch_z[m] = l.z;
    Vec3 dv = p.velocity[j] - p.velocity[i];
    // Velocities are relative to the cell's homogeneous flow: add the flow's L l
    // (docs/physics.md §13.1). A fixed cell skips it (results as without the term).
    if constexpr (Periodic)
      if (deforming) dv += box.flow_velocity(l);
    b.dv_x[m] = dv.x, b.dv_y[m] = dv.y, b.dv_z[m] = dv.z;
    const Vec3 wi = p.spin[i], wj = p.spin[j];
    b.wi_x[m] = wi.x, b.wi_y[m] = wi.y, b.wi_z[m] = wi.z;
    b.wj_x[m] = wj.x, b.wj_y[m] = wj.y, b.wj_z[m] = wj.z;
    const Vec3 s = shear[m];
    b.shear_x[m] = s.x, b.shear_y[m] = s.y, b.shear_z[m] = s.z;
  }
}

}  // namespace grainlab::pair_batch
