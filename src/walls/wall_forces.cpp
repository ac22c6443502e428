#include "walls/wall_forces.hpp"

#include <cmath>

#include "contact/contact_kernel.hpp"
#include "util/parallel.hpp"

namespace grainlab {

std::vector<std::uint32_t> find_wall_candidates(const Wall& wall, const Particles& particles, double skin) {
  std::vector<std::uint32_t> out;
  for (std::size_t p = 0; p < particles.size(); ++p) {
    const Vec3& x = particles.position[p];
    if (wall.type == WallType::cylinder && (x.z < wall.z_min - particles.radius[p] - skin ||
                                            x.z > wall.z_max + particles.radius[p] + skin))
      continue;
    if (wall.gap_to_center(x) - particles.radius[p] < skin) out.push_back(static_cast<std::uint32_t>(p));
  }
  return out;
}

WallContactGeometry wall_contact_geometry(const Wall& w, const Vec3& x) {
  if (w.type == WallType::plane) return {w.normal, w.normal * w.normal_velocity, dot(x - w.point, w.normal)};
  const double dx = x.x - w.axis_x, dy = x.y - w.axis_y;
  const double rho = std::sqrt(dx * dx + dy * dy);
  const Vec3 radial = rho > 0 ? Vec3{dx / rho, dy / rho, 0.0} : Vec3{1.0, 0.0, 0.0};
  return {-radial, radial * w.radius_rate, w.radius - rho};
}

namespace {

template <class Law, bool Dashpot>
void wall_loop(Wall& w, const ContactProperties* props, double dt, Particles& p, int threads) {
  const std::size_t m = w.candidates.particle.size();
  w.contact_force.assign(m, Vec3{});
  w.contact_normal_force.assign(m, 0.0);
  w.contact_overlap.assign(m, 0.0);
  w.contact_stiffness.assign(m, 0.0);
  std::vector<double>& stiffness = w.contact_stiffness;
  for_each_index(m, threads, [&](std::size_t c) {
    const std::uint32_t i = w.candidates.particle[c];
    const Vec3 x = p.position[i];
    const double radius = p.radius[i];
    Vec3& shear = w.candidates.shear_force[c];
    const bool in_axial_range = w.type == WallType::plane || (x.z >= w.z_min && x.z <= w.z_max);
    const WallContactGeometry wp = wall_contact_geometry(w, x);
    const double overlap = radius - wp.gap;
    if (!in_axial_range || overlap <= 0.0) {
      shear = Vec3{};
      return;
    }
    const double lever = wall_contact_lever(radius, overlap);  // particle centre to contact point, along -n
    // v_rel = (v_p + w_p x r_p) - v_wall, r_p = -lever n
    const Vec3 relative_velocity = p.velocity[i] - cross(p.angular_velocity[i], wp.normal) * lever - wp.wall_velocity;
    const ContactProperties& cp = props[p.material[i]];
    ContactGeometry g;
    g.overlap = overlap;
    g.normal = wp.normal;
    g.relative_velocity = relative_velocity;
    g.twist_angle = 0.5 * dt * dot(wp.normal, p.angular_velocity[i]);  // YADE: (w1 + w2)/2, wall w = 0
    g.effective_radius = cp.radius_factor * radius;                    // R* = R_p (PFC 5, LAMMPS)
    g.effective_mass = p.mass[i];
    const ContactResult r = resolve_contact<Law, Dashpot>(cp, g, shear, dt);
    // Each particle appears once per wall list: no two iterations write the same particle.
    p.force[i] += r.force_on_j;
    p.torque[i] += cross(wp.normal, r.force_on_j) * (-lever);
    w.contact_force[c] = r.force_on_j;
    w.contact_normal_force[c] = r.normal_force;
    w.contact_overlap[c] = overlap;
    stiffness[c] = r.normal_stiffness;
  });
  // Records, summed in candidate order (deterministic).
  w.force = Vec3{};
  w.normal_force_sum = 0.0;
  w.stiffness_sum = 0.0;
  w.contact_count = 0;
  for (std::size_t c = 0; c < m; ++c) {
    if (w.contact_overlap[c] <= 0.0) continue;
    w.force -= w.contact_force[c];
    w.normal_force_sum += w.contact_normal_force[c];
    w.stiffness_sum += stiffness[c];
    ++w.contact_count;
  }
}

}  // namespace

void compute_wall_forces(Wall& wall, const ContactProperties* properties, std::size_t material_count, ContactLaw law,
                         double shear_dt, Particles& particles, int threads) {
  bool dashpot = false;
  for (std::size_t m = 0; m < material_count; ++m) dashpot = dashpot || properties[m].damping_beta != 0.0;
  if (law == ContactLaw::hertz_mindlin) {
    if (dashpot) wall_loop<HertzMindlin, true>(wall, properties, shear_dt, particles, threads);
    else wall_loop<HertzMindlin, false>(wall, properties, shear_dt, particles, threads);
  } else {
    if (dashpot) wall_loop<LinearSpring, true>(wall, properties, shear_dt, particles, threads);
    else wall_loop<LinearSpring, false>(wall, properties, shear_dt, particles, threads);
  }
}

}  // namespace grainlab
