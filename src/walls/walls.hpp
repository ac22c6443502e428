#pragma once
// Rigid walls with prescribed motion: infinite planes and the inside of a finite cylinder
// (axis parallel to z). Particle–wall contacts are resolved by the same contact kernel as
// particle–particle contacts (contact/contact_kernel.hpp), with the wall as body i and the
// wall's surface as a half-space (docs/physics.md §1.3, §4.2).
#include <cstdint>
#include <limits>
#include <string>
#include <vector>

#include "contact/contact_properties.hpp"
#include "geometry/neighbor_list.hpp"
#include "geometry/vec3.hpp"

namespace grainlab {

enum class WallType { plane, cylinder };

struct Wall {
  WallType type = WallType::plane;
  std::string name;
  std::uint16_t material = 0;
  // Plane: a point of the surface and the unit normal pointing to the side where particles are.
  Vec3 point;
  Vec3 normal{0, 0, 1};
  double normal_velocity = 0.0;  // m/s, the plane translates along its normal
  // Cylinder: axis parallel to z through (axis_x, axis_y); particles are inside radius.
  double axis_x = 0.0, axis_y = 0.0;
  double radius = 0.0;       // m
  double radius_rate = 0.0;  // m/s, dR/dt
  double z_min = -std::numeric_limits<double>::infinity();  // m, axial extent of the lateral surface
  double z_max = std::numeric_limits<double>::infinity();

  // Motion since the last neighbour build (for the rebuild criterion), m.
  double travel_since_build = 0.0;

  // What the wall received from the particles during the last force evaluation.
  Vec3 force;                   // N, total force on the wall
  double normal_force_sum = 0;  // N, sum of contact normal forces (scalar)
  double stiffness_sum = 0;     // N/m, sum of normal tangent stiffnesses (servo gain, PFC K^c)
  std::uint32_t contact_count = 0;

  // Candidates within the skin at the last build, and per-candidate results of the last step.
  WallNeighborList candidates;
  std::vector<Vec3> contact_force;   // N, on the particle
  std::vector<double> contact_normal_force;
  std::vector<double> contact_overlap;
  std::vector<double> contact_stiffness;  // N/m, normal tangent stiffness

  // Signed distance from the surface to a particle's centre, positive on the particle side.
  double gap_to_center(const Vec3& x) const;
  // Surface area currently loaded by the particles: cylinder 2 pi R H needs H from outside.
  void move(double dt);
};

}  // namespace grainlab
