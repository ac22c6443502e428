#include "contact/pair_forces.hpp"

#include <algorithm>
#include <cmath>

#include "contact/contact_kernel.hpp"
#include "util/parallel.hpp"

namespace grainlab {

void PairContactResults::resize(std::size_t n) {
  force_on_j.resize(n); torque_i.resize(n); torque_j.resize(n); overlap.resize(n);
  normal_force.resize(n); normal_stiffness.resize(n); touching.resize(n);
}

void CrossPairForces::resize(std::size_t n) {
  force_on_j.resize(n); torque_j.resize(n); touching.resize(n);
}

namespace {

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

// Geometry and relative motion of the listed pair (i, j); false if the spheres do not touch.
template <bool Periodic, bool Dashpot>
inline bool pair_kinematics(const ParticleView& p, std::size_t i, std::uint32_t j, const PeriodicBox& box, double dt,
                            PairKinematics& out) {
  const Vec3 xi = p.position[i];
  const double ri = p.radius[i];
  const double rj = p.radius[j];
  // l = x_j - x_i (its minimum image in a periodic cell)
  const Vec3 branch = Periodic ? box.minimum_image(p.position[j] - xi) : p.position[j] - xi;
  const double distance2 = norm2(branch);
  const double contact_distance = ri + rj;
  if (distance2 >= contact_distance * contact_distance) return false;
  const double distance = std::sqrt(distance2);
  const double overlap = contact_distance - distance;          // delta = R_i + R_j - d
  const Vec3 normal = branch * (1.0 / distance);               // n, i -> j
  out.lever_i = ri - 0.5 * overlap;                            // contact point mid-lens (physics.md §1.1)
  out.lever_j = rj - 0.5 * overlap;
  const Vec3 wi = p.spin[i], wj = p.spin[j];
  ContactGeometry& g = out.geometry;
  g.overlap = overlap;
  g.normal = normal;
  // v_rel = (v_j + w_j x r_j) - (v_i + w_i x r_i), r_i = lever_i n, r_j = -lever_j n
  g.relative_velocity = (p.velocity[j] - p.velocity[i]) - cross(wj, normal) * out.lever_j - cross(wi, normal) * out.lever_i;
  g.twist_angle = 0.5 * dt * dot(normal, wi + wj);
  g.effective_radius = ri * rj / contact_distance;  // 1/R* = 1/R_i + 1/R_j
  g.effective_mass = Dashpot ? p.mass[i] * p.mass[j] / (p.mass[i] + p.mass[j]) : 0.0;
  return true;
}

template <class Law, bool Dashpot, bool Periodic>
void accumulate(Particles& particles, const ContactPropertyTable& table, double dt, NeighborList& list,
                CrossPairForces& deferred) {
  const std::size_t n = particles.size();
  const ParticleView p(particles);
  Vec3* __restrict force = particles.force.data();
  Vec3* __restrict torque = particles.torque.data();
  const std::uint32_t* __restrict row_start = list.row_start.data();
  const std::uint32_t* __restrict partner = list.partner.data();
  Vec3* __restrict shear = list.shear_force.data();
  Vec3* __restrict deferred_force = deferred.force_on_j.data();
  Vec3* __restrict deferred_torque = deferred.torque_j.data();
  std::uint8_t* __restrict deferred_touching = deferred.touching.data();
  const PeriodicBox box = list.periodic_box.value_or(PeriodicBox{});
  const std::size_t block = list.block_size;

  auto block_pass = [&](std::size_t b) {
    const std::size_t lo = b * block, hi = std::min(n, lo + block);
    std::fill(force + lo, force + hi, Vec3{});
    std::fill(torque + lo, torque + hi, Vec3{});
    std::uint32_t slot = list.block_first_cross[b];
    for (std::size_t i = lo; i < hi; ++i) {
      Vec3 row_force, row_torque;
      for (std::uint32_t k = row_start[i]; k < row_start[i + 1]; ++k) {
        const std::uint32_t j = partner[k];
        const bool crossing = j >= hi;
        PairKinematics c;
        if (!pair_kinematics<Periodic, Dashpot>(p, i, j, box, dt, c)) {
          // Open contact: its tangential history is dropped (YADE requestErase; LAMMPS touch = 0).
          shear[k] = Vec3{};
          if (crossing) deferred_touching[slot++] = 0;
          continue;
        }
        const ContactProperties& props = table(p.material[i], p.material[j]);
        const ContactResult r = resolve_contact<Law, Dashpot>(props, c.geometry, shear[k], dt);
        // Torques: tau_i = r_i x F_i = -lever_i n x F_j ; tau_j = r_j x F_j = -lever_j n x F_j.
        const Vec3 n_cross_f = cross(c.geometry.normal, r.force_on_j);
        const Vec3 torque_j = n_cross_f * (-c.lever_j);
        row_force -= r.force_on_j;
        row_torque += n_cross_f * (-c.lever_i);
        if (crossing) {
          deferred_force[slot] = r.force_on_j;
          deferred_torque[slot] = torque_j;
          deferred_touching[slot++] = 1;
        } else {
          force[j] += r.force_on_j;
          torque[j] += torque_j;
        }
      }
      force[i] += row_force;
      torque[i] += row_torque;
    }
  };
  const std::size_t blocks = list.block_count();
  if (blocks > 1 && n >= kParallelThreshold) {
#pragma omp parallel for schedule(dynamic, 1)
    for (std::size_t b = 0; b < blocks; ++b) block_pass(b);
  } else {
    for (std::size_t b = 0; b < blocks; ++b) block_pass(b);
  }

  // Cross pairs last, in ascending first member.
  if (list.cross_pair_count() == 0) return;
  const std::uint32_t* __restrict cross_start = list.cross_start.data();
  const std::uint32_t* __restrict cross_slot = list.cross_slot.data();
  for_each_index(n, [=](std::size_t q) {
    for (std::uint32_t c = cross_start[q]; c < cross_start[q + 1]; ++c) {
      const std::uint32_t s = cross_slot[c];
      if (!deferred_touching[s]) continue;
      force[q] += deferred_force[s];
      torque[q] += deferred_torque[s];
    }
  });
}

template <class Law, bool Dashpot, bool Periodic>
void evaluate(const Particles& particles, const ContactPropertyTable& table, const NeighborList& list,
              PairContactResults& out) {
  const ParticleView p(particles);
  const PeriodicBox box = list.periodic_box.value_or(PeriodicBox{});
  for_each_index(particles.size(), [&](std::size_t i) {
    for (std::uint32_t k = list.row_start[i]; k < list.row_start[i + 1]; ++k) {
      const std::uint32_t j = list.partner[k];
      PairKinematics c;
      if (!pair_kinematics<Periodic, Dashpot>(p, i, j, box, 0.0, c)) {
        out.touching[k] = 0;
        out.force_on_j[k] = out.torque_i[k] = out.torque_j[k] = Vec3{};
        out.overlap[k] = out.normal_force[k] = out.normal_stiffness[k] = 0.0;
        continue;
      }
      const ContactProperties& props = table(p.material[i], p.material[j]);
      const ContactGeometry& g = c.geometry;
      const ElasticResponse el = Law::elastic(props, g.effective_radius, g.overlap);
      const double normal_force = contact_normal_force<Dashpot>(props, el, g);
      // The stored history is the tangential force of the last step, after the Coulomb cap.
      out.force_on_j[k] = normal_force * g.normal + list.shear_force[k];
      const Vec3 n_cross_f = cross(g.normal, out.force_on_j[k]);
      out.torque_i[k] = n_cross_f * (-c.lever_i);
      out.torque_j[k] = n_cross_f * (-c.lever_j);
      out.overlap[k] = g.overlap;
      out.normal_force[k] = normal_force;
      out.normal_stiffness[k] = el.normal_stiffness;
      out.touching[k] = 1;
    }
  });
}

bool has_dashpot(const ContactPropertyTable& table) {
  for (const auto& c : table.pair)
    if (c.damping_beta != 0.0) return true;
  return false;
}

// Calls f.template operator()<Law, Dashpot, Periodic>() for the run-time choices.
template <class F>
void dispatch(ContactLaw law, bool dashpot, bool periodic, F&& f) {
  auto by_law = [&]<bool D, bool P>() {
    if (law == ContactLaw::hertz_mindlin) f.template operator()<HertzMindlin, D, P>();
    else f.template operator()<LinearSpring, D, P>();
  };
  if (dashpot) periodic ? by_law.template operator()<true, true>() : by_law.template operator()<true, false>();
  else periodic ? by_law.template operator()<false, true>() : by_law.template operator()<false, false>();
}

}  // namespace

void accumulate_pair_forces(Particles& particles, const ContactPropertyTable& table, ContactLaw law, double shear_dt,
                            NeighborList& list, CrossPairForces& cross_forces) {
  cross_forces.resize(list.cross_pair_count());
  dispatch(law, has_dashpot(table), list.periodic_box.has_value(), [&]<class Law, bool D, bool P>() {
    accumulate<Law, D, P>(particles, table, shear_dt, list, cross_forces);
  });
}

void evaluate_pair_contacts(const Particles& particles, const ContactPropertyTable& table, ContactLaw law,
                            const NeighborList& list, PairContactResults& out) {
  out.resize(list.pair_count());
  dispatch(law, has_dashpot(table), list.periodic_box.has_value(), [&]<class Law, bool D, bool P>() {
    evaluate<Law, D, P>(particles, table, list, out);
  });
}

}  // namespace grainlab
