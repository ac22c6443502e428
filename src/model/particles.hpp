#pragma once
// The particles of a DEM model as plain data (structure of arrays): with the neighbour list's
// history and the walls, everything the next step depends on.
#include <cstdint>
#include <string>
#include <vector>

#include "geometry/vec3.hpp"
#include "model/material.hpp"

namespace grainlab {

// Bit flags for degrees of freedom whose velocity is held at its current value
// (YADE's blockedDOFs "xyzXYZ"; PFC's "ball fix velocity" / "spin").
enum BlockedDof : std::uint8_t {
  kBlockX = 1, kBlockY = 2, kBlockZ = 4, kBlockSpinX = 8, kBlockSpinY = 16, kBlockSpinZ = 32
};

// Spheres, one entry per array per particle.
struct Particles {
  std::vector<Vec3> position;          // m
  std::vector<Vec3> velocity;          // m/s, leapfrog: v(t - dt/2)
  std::vector<Vec3> angular_velocity;  // rad/s, leapfrog: w(t - dt/2)
  std::vector<Vec3> force;             // N, resultant of contact + applied forces at t (before damping)
  std::vector<Vec3> torque;            // N m
  std::vector<Vec3> applied_force;     // N, constant external force (e.g. a dead load)
  std::vector<double> radius;          // m
  std::vector<double> mass;            // kg
  std::vector<double> inertia;         // kg m^2, solid sphere (2/5) m R^2
  std::vector<std::uint16_t> material; // index into the material table
  std::vector<std::uint8_t> blocked;   // BlockedDof flags
  std::vector<std::uint32_t> id;       // stable identity (input order); array order may change (spatial sorting)

  std::size_t size() const { return radius.size(); }
  void add(const Vec3& x, double r, const Vec3& v, const Vec3& w, std::uint16_t mat, double density,
           const Vec3& f_applied = {}, std::uint8_t blocked_dofs = 0);
  void resize(std::size_t n);
  // Reorders every array: new entry k is old entry order[k].
  void permute(const std::vector<std::uint32_t>& order);
};

}  // namespace grainlab
