#pragma once
// The triaxial cell: a bottom and a top platen (planes normal to z) and a lateral cylinder
// (axis z), the rigid-wall boundary of Allulakshmi et al. (2021).
#include <cmath>

#include "engine/simulation.hpp"

namespace grainlab {

struct TriaxialCell {
  std::size_t bottom = 0, top = 1, lateral = 2;  // indices into Simulation::walls

  static TriaxialCell create(Simulation& sim, double radius, double z_bottom, double z_top, std::uint16_t wall_material);

  double height(const Simulation& s) const { return s.walls[top].point.z - s.walls[bottom].point.z; }
  double radius(const Simulation& s) const { return s.walls[lateral].radius; }
  double volume(const Simulation& s) const { const double r = radius(s); return M_PI * r * r * height(s); }
  double platen_area(const Simulation& s) const { const double r = radius(s); return M_PI * r * r; }
  double lateral_area(const Simulation& s) const { return 2.0 * M_PI * radius(s) * height(s); }
  // Boundary stresses from wall forces, Pa, compression positive.
  double axial_stress_top(const Simulation& s) const { return s.walls[top].normal_force_sum / platen_area(s); }
  double axial_stress_bottom(const Simulation& s) const { return s.walls[bottom].normal_force_sum / platen_area(s); }
  double axial_stress(const Simulation& s) const { return 0.5 * (axial_stress_top(s) + axial_stress_bottom(s)); }
  double radial_stress(const Simulation& s) const { return s.walls[lateral].normal_force_sum / lateral_area(s); }
};

inline TriaxialCell TriaxialCell::create(Simulation& sim, double radius, double z_bottom, double z_top,
                                         std::uint16_t wall_material) {
  TriaxialCell cell;
  Wall bottom, top, lateral;
  bottom.name = "bottom_platen";
  bottom.point = {0, 0, z_bottom};
  bottom.normal = {0, 0, 1};
  top.name = "top_platen";
  top.point = {0, 0, z_top};
  top.normal = {0, 0, -1};
  lateral.name = "lateral_wall";
  lateral.type = WallType::cylinder;
  lateral.radius = radius;
  bottom.material = top.material = lateral.material = wall_material;
  cell.bottom = sim.walls.size();
  sim.walls.push_back(bottom);
  cell.top = sim.walls.size();
  sim.walls.push_back(top);
  cell.lateral = sim.walls.size();
  sim.walls.push_back(lateral);
  return cell;
}

}  // namespace grainlab
