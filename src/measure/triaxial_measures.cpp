#include "measure/triaxial_measures.hpp"

#include <algorithm>
#include <cmath>

namespace grainlab {

StressInvariants invariants(const Eigen::Matrix3d& s) {
  StressInvariants i;
  i.axial = s(2, 2);
  i.radial = 0.5 * (s(0, 0) + s(1, 1));
  i.mean = s.trace() / 3.0;        // p' = (sigma_a + 2 sigma_r)/3
  i.deviator = i.axial - i.radial;  // q = sigma_a - sigma_r (axisymmetric compression)
  return i;
}

namespace {

// Volume of a sphere of radius r on the far side of a plane at signed distance h from its
// centre (cap height r - h for -r < h < r): V_cap = pi t^2 (3r - t)/3, t = r - h.
double cap_beyond(double r, double h) {
  if (h >= r) return 0.0;
  if (h <= -r) return 4.0 / 3.0 * M_PI * r * r * r;
  const double t = r - h;
  return M_PI * t * t * (3 * r - t) / 3.0;
}

inline Eigen::Matrix3d outer(const Vec3& a, const Vec3& b) {
  Eigen::Matrix3d m;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) m(i, j) = a[i] * b[j];
  return m;
}

}  // namespace

double unbalanced_force_ratio(const Simulation& sim) {
  const Particles& p = sim.particles;
  double normal_force_total = 0.0, force_residual = 0.0;
  std::size_t contacts = 0;
  for (std::size_t k = 0; k < sim.pair_results().touching.size(); ++k)
    if (sim.pair_results().touching[k]) normal_force_total += sim.pair_results().normal_force[k], ++contacts;
  for (const Wall& w : sim.walls)
    for (std::size_t c = 0; c < w.candidates.particle.size(); ++c)
      if (w.contact_overlap[c] > 0) normal_force_total += w.contact_normal_force[c], ++contacts;
  for (std::size_t i = 0; i < p.size(); ++i) force_residual += norm(p.force[i] - p.applied_force[i]);
  return contacts > 0 && normal_force_total > 0 ? (force_residual / p.size()) / (normal_force_total / contacts) : 0.0;
}

TriaxialMeasures measure_triaxial(const Simulation& sim, const TriaxialCell& cell, double band) {
  TriaxialMeasures m;
  const Particles& p = sim.particles;
  m.height = cell.height(sim);
  m.radius = cell.radius(sim);
  m.volume = cell.volume(sim);

  // Contact stress (paper eq. 1): f = force on j by i, l = x_j - x_i.
  Eigen::Matrix3d pp = Eigen::Matrix3d::Zero();
  const NeighborList& nl = sim.neighbors;
  for (std::size_t i = 0; i < p.size(); ++i)
    for (std::uint32_t k = nl.row_start[i]; k < nl.row_start[i + 1]; ++k) {
      if (!sim.pair_results().touching[k]) continue;
      pp += outer(sim.pair_results().force_on_j[k], p.position[nl.partner[k]] - p.position[i]);
      ++m.particle_contacts;
    }
  // Wall contacts: f = force on the wall by the particle, l = contact point - particle centre.
  Eigen::Matrix3d pw = Eigen::Matrix3d::Zero();
  for (const Wall& w : sim.walls)
    for (std::size_t c = 0; c < w.candidates.particle.size(); ++c) {
      if (w.contact_overlap[c] <= 0) continue;
      const std::uint32_t i = w.candidates.particle[c];
      const Vec3 force_on_particle = w.contact_force[c];
      // Lever from the particle centre to the contact point: towards the wall, length R - delta/2.
      const Vec3 x = p.position[i];
      Vec3 towards_wall;
      if (w.type == WallType::plane) {
        towards_wall = -w.normal;
      } else {
        const double rho = std::hypot(x.x - w.axis_x, x.y - w.axis_y);
        towards_wall = rho > 0 ? Vec3{(x.x - w.axis_x) / rho, (x.y - w.axis_y) / rho, 0} : Vec3{1, 0, 0};
      }
      const Vec3 lever = towards_wall * (p.radius[i] - 0.5 * w.contact_overlap[c]);
      pw += outer(-force_on_particle, lever);
      ++m.wall_contacts;
    }
  m.stress_contacts = 0.5 * (pp + pp.transpose()) / m.volume;
  m.stress_all_contacts = 0.5 * ((pp + pw) + (pp + pw).transpose()) / m.volume;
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
  m.unbalanced_force_ratio = unbalanced_force_ratio(sim);
  m.kinetic_energy = sim.kinetic_energy();
  m.coordination = p.size() > 0 ? 2.0 * m.particle_contacts / p.size() : 0.0;
  return m;
}

}  // namespace grainlab
