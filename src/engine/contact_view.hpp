#pragma once
// The one way to read a model's contacts (as LAMMPS computes share one neighbour list and its
// history, and Box2D exposes one contact iterator): every measurement, output and state file
// visits grain–grain and grain–wall contacts through this view, never by walking the list's
// rows. It owns the conventions, so that no reader can get them wrong:
//   pair (i, j), i < j by array index: branch l = x_j - x_i by minimum image in a periodic
//   cell, unit normal n = l / |l| (from i to j), force_on_j = force on j by i (force on i is
//   its negative; f.n > 0 in compression: the force pushes j away from i);
//   wall contact: the normal points from the wall surface to the particle centre, the contact
//   point lies at R - delta/2 from the centre along -n (walls/wall_forces.hpp, the geometry the
//   force used), force_on_particle is the force on the particle by the wall.
// Visiting order is fixed (pairs in list order: ascending i, then ascending j; walls in index
// order, each wall's contacts in ascending particle index), so sums over a view are
// reproducible and independent of the thread count.
#include <cstdint>

#include "engine/simulation.hpp"
#include "walls/wall_forces.hpp"

namespace grainlab {

struct PairContact {
  std::uint32_t i = 0, j = 0;  // array indices, i < j
  std::uint32_t slot = 0;      // position in the pair list (aligned with its tangential history)
  Vec3 branch;                 // m, l = x_j - x_i (minimum image)
  Vec3 force_on_j;             // N
  Vec3 torque_i, torque_j;     // N m, contact torques on i and j about their centres
  Vec3 shear_force;            // N, stored (capped) tangential force on j: the contact's history
  RollingHistory rolling;      // N m, stored rolling and twisting moments on j (zero without the moment law)
  double overlap = 0.0;        // m, > 0 when touching
  double normal_force = 0.0;   // N, magnitude of the normal part (>= 0 in compression)
  double normal_stiffness = 0.0;  // N/m, tangent stiffness dF_n/d(delta)
  bool touching = false;
  Vec3 normal() const { return branch * (1.0 / norm(branch)); }
  // The part of force_on_j in the contact plane.
  Vec3 tangential_force() const {
    const Vec3 n = normal();
    return force_on_j - n * dot(force_on_j, n);
  }
};

struct WallContact {
  std::uint32_t particle = 0;  // array index
  std::uint32_t wall = 0;      // index into Simulation::walls
  std::uint32_t slot = 0;      // position in the wall's candidate list
  Vec3 normal;                 // unit, wall surface -> particle centre
  Vec3 lever;                  // m, contact point - particle centre = -(R - delta/2) n
  Vec3 point;                  // m, contact point
  Vec3 force_on_particle;      // N
  Vec3 shear_force;            // N, stored tangential force (history)
  RollingHistory rolling;      // N m, stored moments on the particle (normal: wall -> particle)
  double overlap = 0.0, normal_force = 0.0, normal_stiffness = 0.0;  // m, N, N/m
  bool touching = false;
};

class ContactView {
 public:
  explicit ContactView(const Simulation& sim) : sim_(sim) {}

  // Touching particle pairs, list order.
  template <class Visit>
  void for_each_pair(Visit&& visit) const { visit_pairs(visit, false); }
  // Touching pairs and pairs that hold a tangential or moment history without touching (state files).
  template <class Visit>
  void for_each_held_pair(Visit&& visit) const { visit_pairs(visit, true); }
  // Touching grain–wall contacts, wall order then candidate order.
  template <class Visit>
  void for_each_wall_contact(Visit&& visit) const { visit_walls(visit, false); }
  template <class Visit>
  void for_each_held_wall_contact(Visit&& visit) const { visit_walls(visit, true); }

  // Touching pairs, list order, for a reader at every step that needs only the branch, the force
  // on j and the normal stiffness: visit(branch, force_on_j, normal_stiffness), the values
  // for_each_pair gives, without assembling the rest.
  template <class Visit>
  void for_each_pair_force(Visit&& visit) const {
    const Particles& p = sim_.particles;
    const NeighborList& nl = sim_.neighbors;
    if (nl.row_start.size() != p.size() + 1) return;  // no list yet
    const PairContactResults& r = sim_.pair_results();
    const std::uint32_t* partner = nl.partner.data();
    const std::uint8_t* touching = r.touching.data();
    const std::uint32_t pairs = static_cast<std::uint32_t>(r.touching.size());
    for (std::uint32_t i = 0; i < p.size(); ++i)
      for (std::uint32_t k = nl.row_start[i]; k < nl.row_start[i + 1]; ++k) {
        if (k >= pairs || !touching[k]) continue;
        const Vec3 branch = branch_of(i, partner[k]);
        visit(branch, r.force_on_j[k], r.normal_stiffness[k]);
      }
  }

  std::size_t pair_count() const {
    std::size_t n = 0;
    for_each_pair([&](const PairContact&) { ++n; });
    return n;
  }
  std::size_t wall_contact_count() const {
    std::size_t n = 0;
    for_each_wall_contact([&](const WallContact&) { ++n; });
    return n;
  }

 private:
  // l = x_j - x_i, by minimum image in a periodic cell.
  Vec3 branch_of(std::uint32_t i, std::uint32_t j) const {
    const Vec3 l = sim_.particles.position[j] - sim_.particles.position[i];
    return sim_.neighbors.periodic_box ? sim_.neighbors.periodic_box->minimum_image(l) : l;
  }

  template <class Visit>
  void visit_pairs(Visit& visit, bool held) const {
    const Particles& p = sim_.particles;
    const NeighborList& nl = sim_.neighbors;
    if (nl.row_start.size() != p.size() + 1) return;  // no list yet
    const PairContactResults& r = sim_.pair_results();
    PairContact c;
    for (std::uint32_t i = 0; i < p.size(); ++i)
      for (std::uint32_t k = nl.row_start[i]; k < nl.row_start[i + 1]; ++k) {
        const bool touching = k < r.touching.size() && r.touching[k];
        if (!touching && !(held && (norm2(nl.shear_force[k]) != 0.0 || nl.rolling_history[k].held()))) continue;
        c.i = i;
        c.j = nl.partner[k];
        c.slot = k;
        c.branch = branch_of(i, c.j);
        c.shear_force = nl.shear_force[k];
        c.rolling = nl.rolling_history[k];
        c.touching = touching;
        if (touching) {
          c.force_on_j = r.force_on_j[k], c.torque_i = r.torque_i[k], c.torque_j = r.torque_j[k];
          c.overlap = r.overlap[k], c.normal_force = r.normal_force[k], c.normal_stiffness = r.normal_stiffness[k];
        } else {
          c.force_on_j = c.torque_i = c.torque_j = Vec3{};
          c.overlap = c.normal_force = c.normal_stiffness = 0.0;
        }
        visit(static_cast<const PairContact&>(c));
      }
  }

  template <class Visit>
  void visit_walls(Visit& visit, bool held) const {
    const Particles& p = sim_.particles;
    WallContact c;
    for (std::uint32_t w = 0; w < sim_.walls.size(); ++w) {
      const Wall& wall = sim_.walls[w];
      for (std::uint32_t k = 0; k < wall.candidates.particle.size(); ++k) {
        const bool touching = k < wall.contact_overlap.size() && wall.contact_overlap[k] > 0;
        if (!touching && !(held && (norm2(wall.candidates.shear_force[k]) != 0.0 ||
                                    wall.candidates.rolling_history[k].held())))
          continue;
        const std::uint32_t i = wall.candidates.particle[k];
        c.particle = i;
        c.wall = w;
        c.slot = k;
        c.shear_force = wall.candidates.shear_force[k];
        c.rolling = wall.candidates.rolling_history[k];
        c.touching = touching;
        if (touching) {
          c.overlap = wall.contact_overlap[k];
          c.force_on_particle = wall.contact_force[k];
          c.normal_force = wall.contact_normal_force[k];
          c.normal_stiffness = wall.contact_stiffness[k];
          c.normal = wall_contact_geometry(wall, p.position[i]).normal;
          c.lever = c.normal * -wall_contact_lever(p.radius[i], c.overlap);
          c.point = p.position[i] + c.lever;
        } else {
          c.overlap = c.normal_force = c.normal_stiffness = 0.0;
          c.force_on_particle = c.normal = c.lever = c.point = Vec3{};
        }
        visit(static_cast<const WallContact&>(c));
      }
    }
  }

  const Simulation& sim_;
};

}  // namespace grainlab
