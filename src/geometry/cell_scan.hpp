#pragma once
// The inner loop of the neighbour search (geometry/neighbor_list.cpp): which particles of a run
// of consecutive grid cells lie within R_i + R_j + skin of particle i.
//
// The build copies the cloud into cell order, one array per component (structure of arrays), so
// that the three cells of a grid row along x are one contiguous run of candidates. The test is
// then the same arithmetic on every candidate, with no branch on its outcome: eight candidates
// at a time at the AVX-512 level (distance and cutoff compared as a mask, the accepted indices
// packed with a register compress), four at the AVX2 level, one at a time otherwise, written
// unconditionally and kept by advancing the count (geometry/cell_scan-inl.hpp, one copy per
// SIMD level). All paths list a pair when d^2 < (R_i + R_j + skin)^2, with the same
// operations in the same order (no fused multiply-add), so they give the same list. LAMMPS's
// binned half build (npair_half_bin_newton) tests the same condition, one pair at a time.
#include <bit>
#include <cstdint>

#include "geometry/periodic_box.hpp"
#include "geometry/vec3.hpp"

namespace grainlab {

// The cloud in cell order: entry e is particle index[e] at (x[e], y[e], z[e]) with radius r[e].
struct CellOrderedCloud {
  const double* x;
  const double* y;
  const double* z;
  const double* r;
  const std::uint32_t* index;
};

// Room `out` needs past the candidates of a run: the vector path stores eight indices at a time.
inline constexpr std::uint32_t kScanSlack = 8;

}  // namespace grainlab
