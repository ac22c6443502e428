#pragma once
// Spatial sorting of particles along a Morton (Z-order) curve, so that particles close in space
// are close in memory: the neighbours of a particle share cache lines, and the fixed force
// blocks of contact/pair_forces.cpp become compact clusters with few pairs across their faces.
// LAMMPS does the same (atom_modify sort, every 1000 steps by default, on spatial bins).
#include <cstdint>
#include <vector>

#include "geometry/vec3.hpp"

namespace grainlab {

// The order in which to store the particles: result[new_index] = old_index. Bins of edge
// `bin_size` over the box [lo, hi] (positions outside are clamped to it), keyed by interleaving
// the bits of the three bin coordinates (10 bits each); ties keep the current order, so the
// result depends on the positions only.
std::vector<std::uint32_t> morton_order(const std::vector<Vec3>& position, const Vec3& lo, const Vec3& hi,
                                        double bin_size);

}  // namespace grainlab
