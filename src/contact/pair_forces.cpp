#include "contact/pair_forces.hpp"

#include <cmath>

#include "contact/contact_kernel.hpp"
#include "engine/simulation.hpp"
#include "util/parallel.hpp"

namespace grainlab {

namespace {

template <class Law, bool Dashpot, bool Periodic>
void pair_loop(const Particles& p, const ContactPropertyTable& table, double dt, NeighborList& list,
               PairContactResults& out) {
  const std::size_t n = p.size();
  const PeriodicBox box = list.periodic_box.value_or(PeriodicBox{});
  for_each_index(n, [&](std::size_t i) {
    const Vec3 xi = p.position[i];
    const double ri = p.radius[i];
    for (std::uint32_t k = list.row_start[i]; k < list.row_start[i + 1]; ++k) {
      const std::uint32_t j = list.partner[k];
      // l = x_j - x_i (its minimum image in a periodic cell)
      const Vec3 branch = Periodic ? box.minimum_image(p.position[j] - xi) : p.position[j] - xi;
      const double distance2 = norm2(branch);
      const double contact_distance = ri + p.radius[j];
      if (distance2 >= contact_distance * contact_distance) {
        // Open contact: its tangential history is dropped (YADE requestErase; LAMMPS touch = 0).
        list.shear_force[k] = Vec3{};
        out.touching[k] = 0;
        out.overlap[k] = 0.0;
        out.normal_force[k] = 0.0;
        out.normal_stiffness[k] = 0.0;
        continue;
      }
      const double distance = std::sqrt(distance2);
      const double overlap = contact_distance - distance;          // delta = R_i + R_j - d
      const Vec3 normal = branch * (1.0 / distance);               // n, i -> j
      const double lever_i = ri - 0.5 * overlap;                   // contact point mid-lens (physics.md §1.1)
      const double lever_j = p.radius[j] - 0.5 * overlap;
      // v_rel = (v_j + w_j x r_j) - (v_i + w_i x r_i), r_i = lever_i n, r_j = -lever_j n
      const Vec3 relative_velocity = (p.velocity[j] - p.velocity[i]) -
                                     cross(p.angular_velocity[j], normal) * lever_j -
                                     cross(p.angular_velocity[i], normal) * lever_i;
      ContactGeometry g;
      g.overlap = overlap;
      g.normal = normal;
      g.relative_velocity = relative_velocity;
      g.twist_angle = 0.5 * dt * dot(normal, p.angular_velocity[i] + p.angular_velocity[j]);
      g.effective_radius = ri * p.radius[j] / contact_distance;  // 1/R* = 1/R_i + 1/R_j
      g.effective_mass = Dashpot ? p.mass[i] * p.mass[j] / (p.mass[i] + p.mass[j]) : 0.0;
      const ContactProperties& props = table(p.material[i], p.material[j]);
      const ContactResult r = resolve_contact<Law, Dashpot>(props, g, list.shear_force[k], dt);
      // Torques: tau_i = r_i x F_i = -lever_i n x F_j ; tau_j = r_j x F_j = -lever_j n x F_j.
      const Vec3 n_cross_f = cross(normal, r.force_on_j);
      out.force_on_j[k] = r.force_on_j;
      out.torque_i[k] = n_cross_f * (-lever_i);
      out.torque_j[k] = n_cross_f * (-lever_j);
      out.overlap[k] = overlap;
      out.normal_force[k] = r.normal_force;
      out.normal_stiffness[k] = r.normal_stiffness;
      out.touching[k] = 1;
    }
  });
}

template <class Law>
void dispatch_dashpot(bool dashpot, const Particles& p, const ContactPropertyTable& t, double dt, NeighborList& l,
                      PairContactResults& o) {
  const bool periodic = l.periodic_box.has_value();
  if (dashpot)
    periodic ? pair_loop<Law, true, true>(p, t, dt, l, o) : pair_loop<Law, true, false>(p, t, dt, l, o);
  else
    periodic ? pair_loop<Law, false, true>(p, t, dt, l, o) : pair_loop<Law, false, false>(p, t, dt, l, o);
}

}  // namespace

void compute_pair_forces(const Particles& particles, const ContactPropertyTable& table, ContactLaw law,
                         double shear_dt, NeighborList& list, PairContactResults& out) {
  out.resize(list.pair_count());
  bool dashpot = false;
  for (const auto& c : table.pair) dashpot = dashpot || c.damping_beta != 0.0;
  if (law == ContactLaw::hertz_mindlin)
    dispatch_dashpot<HertzMindlin>(dashpot, particles, table, shear_dt, list, out);
  else
    dispatch_dashpot<LinearSpring>(dashpot, particles, table, shear_dt, list, out);
}

void gather_pair_forces(const NeighborList& list, const PairContactResults& results, Particles& particles) {
  const std::size_t n = particles.size();
  for_each_index(n, [&](std::size_t p) {
    Vec3 force, torque;
    // Pairs (i, p) with i < p, ascending i: p is the second member and receives +F.
    for (std::uint32_t c = list.column_start[p]; c < list.column_start[p + 1]; ++c) {
      const std::uint32_t k = list.column_pair[c];
      if (!results.touching[k]) continue;
      force += results.force_on_j[k];
      torque += results.torque_j[k];
    }
    // Pairs (p, j) with j > p, ascending j: p is the first member and receives -F.
    for (std::uint32_t k = list.row_start[p]; k < list.row_start[p + 1]; ++k) {
      if (!results.touching[k]) continue;
      force -= results.force_on_j[k];
      torque += results.torque_i[k];
    }
    particles.force[p] = force;
    particles.torque[p] = torque;
  });
}

}  // namespace grainlab
