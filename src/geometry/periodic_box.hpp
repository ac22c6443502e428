#pragma once
// Cuboid periodic cell [lo, hi) with per-axis periodicity (LAMMPS `boundary p p p`).
// Positions are kept inside the cell (wrapped every step); branch vectors across the faces
// use the minimum image convention (Allen & Tildesley, Computer Simulation of Liquids, §1.5.3).
//
// The cell may deform with a diagonal velocity gradient L = diag(velocity_gradient) (1/s,
// extension positive): each step every edge stretches about `lo` by 1 + dt L_kk, and every
// particle is carried with that homogeneous flow (docs/physics.md §13.1).
#include <array>
#include <cmath>

#include "geometry/vec3.hpp"

namespace grainlab {

struct PeriodicBox {
  Vec3 lo{0, 0, 0};
  Vec3 hi{0, 0, 0};
  std::array<bool, 3> periodic{true, true, true};
  // Diagonal velocity gradient of the cell, 1/s (extension positive); zero: a fixed cell.
  Vec3 velocity_gradient{0, 0, 0};

  Vec3 length() const { return hi - lo; }
  double volume() const { const Vec3 l = length(); return l.x * l.y * l.z; }
  bool deforming() const { return !(velocity_gradient == Vec3{}); }
  // Per-axis stretch of one step, 1 + dt L_kk (docs/physics.md §13.1).
  Vec3 step_stretch(double dt) const {
    return {1.0 + dt * velocity_gradient.x, 1.0 + dt * velocity_gradient.y, 1.0 + dt * velocity_gradient.z};
  }
  // The cell after one step of its velocity gradient: edges L_k (1 + dt L_kk), `lo` fixed.
  PeriodicBox deformed(double dt) const {
    PeriodicBox next = *this;
    const Vec3 stretch = step_stretch(dt);
    for (int k = 0; k < 3; ++k) next.hi[k] = lo[k] + (hi[k] - lo[k]) * stretch[k];
    return next;
  }
  // The homogeneous flow's image of a position over one step: lo + (x - lo) (1 + dt L_kk).
  Vec3 affine_image(const Vec3& x, const Vec3& stretch) const {
    return {lo.x + (x.x - lo.x) * stretch.x, lo.y + (x.y - lo.y) * stretch.y, lo.z + (x.z - lo.z) * stretch.z};
  }
  // Velocity of the homogeneous flow across a branch vector l: L l (the relative velocity of
  // two points a branch l apart that move with the flow).
  Vec3 flow_velocity(const Vec3& branch) const {
    return {velocity_gradient.x * branch.x, velocity_gradient.y * branch.y, velocity_gradient.z * branch.z};
  }

  // d = x_j - x_i for two positions inside the cell: the shortest image along periodic axes.
  // Valid for |d_k| < 1.5 L_k, which wrapped positions guarantee.
  Vec3 minimum_image(Vec3 d) const {
    for (int k = 0; k < 3; ++k) {
      if (!periodic[k]) continue;
      const double length_k = hi[k] - lo[k];
      if (d[k] > 0.5 * length_k) d[k] -= length_k;
      else if (d[k] < -0.5 * length_k) d[k] += length_k;
    }
    return d;
  }

  // Brings a position back into [lo, hi) along periodic axes.
  Vec3 wrap(Vec3 x) const {
    for (int k = 0; k < 3; ++k) {
      if (!periodic[k]) continue;
      if (x[k] >= hi[k] || x[k] < lo[k]) {
        const double length_k = hi[k] - lo[k];
        x[k] -= length_k * std::floor((x[k] - lo[k]) / length_k);
        if (x[k] >= hi[k]) x[k] = lo[k];  // rounding at the upper face
      }
    }
    return x;
  }
};

}  // namespace grainlab
