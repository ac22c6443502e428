#include "lab/triaxial/triaxial_measures.hpp"

#include <algorithm>
#include <cmath>

namespace grainlab {

namespace {

// Volume of a sphere of radius r on the far side of a plane at signed distance h from its
// centre (cap height r - h for -r < h < r): V_cap = pi t^2 (3r - t)/3, t = r - h.
double cap_beyond(double r, double h) {
  if (h >= r) return 0.0;
  if (h <= -r) return 4.0 / 3.0 * M_PI * r * r * r;
  const double t = r - h;
  return M_PI * t * t * (3 * r - t) / 3.0;
}

}  // namespace

TriaxialMeasures measure_triaxial(const Simulation& sim, const TriaxialCell& cell, double band) {
  TriaxialMeasures m;
  const Particles& p = sim.particles;
  m.height = cell.height(sim);
  m.radius = cell.radius(sim);
  m.volume = cell.volume(sim);

  // Contact stress (paper eq. 1) over the contact view, V = chamber volume.
  const ContactStressSums sums = contact_stress_sums(sim);
  m.particle_contacts = sums.pair_contacts;
  m.wall_contacts = sums.wall_contacts;
  m.stress_contacts = stress_from_sums(sums.pairs, m.volume);
  m.stress_all_contacts = stress_from_sums(sums.pairs + sums.walls, m.volume);
  m.contacts = invariants(m.stress_contacts);
  m.all_contacts = invariants(m.stress_all_contacts);
  m.axial_stress_top = cell.axial_stress_top(sim);
  m.axial_stress_bottom = cell.axial_stress_bottom(sim);
  m.walls.axial = cell.axial_stress(sim);
  m.walls.radial = cell.radial_stress(sim);
  m.walls.mean = (m.walls.axial + 2 * m.walls.radial) / 3.0;
  m.walls.deviator = m.walls.axial - m.walls.radial;

  // Void ratios.
  const double z_bottom = sim.walls[cell.bottom].point.z, z_top = sim.walls[cell.top].point.z;
  const double inner_radius = m.radius - band, inner_bottom = z_bottom + band, inner_top = z_top - band;
  double solid = 0.0, solid_interior = 0.0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    const double r = p.radius[i];
    const double v = 4.0 / 3.0 * M_PI * r * r * r;
    solid += v;
    // Part of the sphere inside the interior region; curved boundary treated as a tangent plane.
    const double rho = std::hypot(p.position[i].x, p.position[i].y);
    double inside = v - cap_beyond(r, inner_radius - rho) - cap_beyond(r, p.position[i].z - inner_bottom) -
                    cap_beyond(r, inner_top - p.position[i].z);
    solid_interior += std::max(inside, 0.0);
  }
  m.solid_volume = solid;
  m.void_ratio_chamber = m.volume / solid - 1.0;
  const double interior_volume = M_PI * inner_radius * inner_radius * (inner_top - inner_bottom);
  m.void_ratio_interior = interior_volume / solid_interior - 1.0;
  const auto in_interior = [&](const Vec3& x) {
    return x.z > inner_bottom && x.z < inner_top && x.x * x.x + x.y * x.y < inner_radius * inner_radius;
  };
  if (inner_radius > 0 && inner_top > inner_bottom) {
    m.stress_interior = stress_from_sums(region_stress_sums(sim, in_interior), interior_volume);
    m.interior = invariants(m.stress_interior);
  }
  m.unbalanced_force_ratio = unbalanced_force_ratio(sim);
  m.kinetic_energy = sim.kinetic_energy();
  m.coordination = p.size() > 0 ? 2.0 * m.particle_contacts / p.size() : 0.0;
  return m;
}

}  // namespace grainlab
