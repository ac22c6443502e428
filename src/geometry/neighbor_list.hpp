#pragma once
// Uniform cell grid + Verlet neighbour list with a skin (LAMMPS `neighbor skin bin`,
// `neigh_modify check yes`): the list holds every pair closer than R_i + R_j + skin and is
// rebuilt only when some particle has moved more than skin/2 since the last build.
//
// The list is a half list in compressed rows: pairs (i, j) with i < j, rows ordered by i and
// each row ordered by j. This canonical order is what makes results independent of the skin,
// of when rebuilds happen and of the thread count: every particle sums its contact forces in
// ascending partner order (see contact/pair_forces.cpp).
#include <cstdint>
#include <optional>
#include <vector>

#include "geometry/periodic_box.hpp"
#include "geometry/vec3.hpp"

namespace grainlab {

struct NeighborList {
  // Compressed rows: partners of i are partner[row_start[i] .. row_start[i+1]).
  std::vector<std::uint32_t> row_start;
  std::vector<std::uint32_t> partner;
  // Reverse index for the force gather: pairs in which particle j is the second member,
  // in ascending order of the first member. column_pair[column_start[j] ..).
  std::vector<std::uint32_t> column_start;
  std::vector<std::uint32_t> column_pair;

  // Contact history aligned with `partner`: the stored (capped) tangential force on j, N.
  std::vector<Vec3> shear_force;

  // Positions at the last build, for the displacement check.
  std::vector<Vec3> position_at_build;
  double skin = 0.0;
  std::uint64_t build_count = 0;
  // The periodic cell of the last build (none: open space). Pair branch vectors and the
  // displacement check use its minimum image.
  std::optional<PeriodicBox> periodic_box;

  std::size_t pair_count() const { return partner.size(); }

  // Build from scratch, carrying the tangential history of pairs present in the old list.
  void build(const std::vector<Vec3>& position, const std::vector<double>& radius, double skin_distance);
  // Same, in a periodic cell (positions inside it): pairs across the faces by minimum image.
  // Needs every cutoff R_i + R_j + skin below half the cell edge along periodic axes.
  void build(const std::vector<Vec3>& position, const std::vector<double>& radius, double skin_distance,
             const std::optional<PeriodicBox>& box);
  // True when some particle has moved more than skin/2 since the last build.
  bool needs_rebuild(const std::vector<Vec3>& position) const;
};

// Candidate particles of one wall: those within the skin of its surface at the last build,
// in ascending particle order, with their tangential history.
struct WallNeighborList {
  std::vector<std::uint32_t> particle;
  std::vector<Vec3> shear_force;
  // Keep the history of particles that stay candidates; new candidates start at zero.
  void assign(std::vector<std::uint32_t>&& new_particles);
};

}  // namespace grainlab
