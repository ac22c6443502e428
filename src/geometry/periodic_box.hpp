#pragma once
// Cuboid periodic cell [lo, hi) with per-axis periodicity (LAMMPS `boundary p p p`).
// Positions are kept inside the cell (wrapped every step); branch vectors across the faces
// use the minimum image convention (Allen & Tildesley, Computer Simulation of Liquids, §1.5.3).
#include <array>
#include <cmath>

#include "geometry/vec3.hpp"

namespace grainlab {

struct PeriodicBox {
  Vec3 lo{0, 0, 0};
  Vec3 hi{0, 0, 0};
  std::array<bool, 3> periodic{true, true, true};

  Vec3 length() const { return hi - lo; }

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
