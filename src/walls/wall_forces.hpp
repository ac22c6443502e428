#pragma once
#include <cmath>
#include <vector>

#include "contact/contact_properties.hpp"
#include "model/particles.hpp"
#include "walls/walls.hpp"

namespace grainlab {

// Candidates of a wall: particles whose surface is within `skin` of the wall surface.
std::vector<std::uint32_t> find_wall_candidates(const Wall& wall, const Particles& particles, double skin);

// Where a particle centred at x meets a wall: the contact normal (from the surface towards the
// centre), the wall's velocity there and the gap (surface to centre along the normal). The one
// geometry of grain–wall contacts: the force loop and every reader of wall contacts use it.
struct WallContactGeometry {
  Vec3 normal;
  Vec3 wall_velocity;
  double gap;
};
// A plane through `point` with unit `normal` (towards the particles), moving along it.
[[gnu::always_inline]] inline WallContactGeometry plane_contact_geometry(const Vec3& point, const Vec3& normal, double normal_velocity,
                                                  const Vec3& x) {
  return {normal, normal * normal_velocity, dot(x - point, normal)};
}
// The inside of a cylinder about the z-parallel axis through (axis_x, axis_y), radius growing at
// radius_rate; the axial range is the caller's.
[[gnu::always_inline]] inline WallContactGeometry cylinder_contact_geometry(double axis_x, double axis_y, double radius, double radius_rate,
                                                     const Vec3& x) {
  const double dx = x.x - axis_x, dy = x.y - axis_y;
  const double rho = std::sqrt(dx * dx + dy * dy);
  const Vec3 radial = rho > 0 ? Vec3{dx / rho, dy / rho, 0.0} : Vec3{1.0, 0.0, 0.0};
  return {-radial, radial * radius_rate, radius - rho};
}
inline WallContactGeometry wall_contact_geometry(const Wall& w, const Vec3& x) {
  return w.type == WallType::plane ? plane_contact_geometry(w.point, w.normal, w.normal_velocity, x)
                                   : cylinder_contact_geometry(w.axis_x, w.axis_y, w.radius, w.radius_rate, x);
}

// Distance from the particle centre to the contact point, along -normal: the middle of the
// overlap, R - delta/2 (as for two spheres, docs/physics.md §1.1).
[[gnu::always_inline]] inline double wall_contact_lever(double radius, double overlap) { return radius - 0.5 * overlap; }

// Contact forces between one wall and its candidate particles (docs/physics.md §10 step 3), added
// to particles.force/torque; the wall's force, stiffness and contact records are refreshed.
// `properties[m]` are the contact properties of a particle of material m against this wall.
// `threads`: OpenMP threads of the candidate loop (Settings::threads; 0 = OpenMP default).
void compute_wall_forces(Wall& wall, const ContactProperties* properties, std::size_t material_count, ContactLaw law,
                         double shear_dt, Particles& particles, int threads);

}  // namespace grainlab
