#pragma once
// Sphere packings on disk, for importing specimens and benchmark workloads:
//  - LAMMPS data files, `atom_style sphere` (LAMMPS doc "read_data": Atoms lines
//    `atom-ID atom-type diameter density x y z [ix iy iz]`, header `N atoms`, `N atom types`,
//    `xlo xhi`, `ylo yhi`, `zlo zhi`);
//  - the `x y z r` text format: first line the cube edge L (box [0, L]^3), then one particle
//    per line.
// Malformed input is rejected with ConfigError "file:line: reason".
#include <cstdint>
#include <string>
#include <vector>

#include "geometry/periodic_box.hpp"
#include "geometry/vec3.hpp"
#include "io/toml_reader.hpp"

namespace grainlab {

struct SpherePacking {
  PeriodicBox box;                   // bounds of the packing (all axes periodic by default)
  std::vector<std::uint32_t> id;     // LAMMPS atom-ID; 1..N in file order for the text format
  std::vector<int> type;             // LAMMPS atom type; 1 for the text format
  std::vector<Vec3> position;        // m
  std::vector<double> radius;        // m
  std::vector<double> density;       // kg/m^3; empty when the format has none (text)

  std::size_t size() const { return position.size(); }
};

SpherePacking read_lammps_data(const std::string& file);
void write_lammps_data(const std::string& file, const SpherePacking& packing, const std::string& title = "grainlab packing",
                       double default_density = 2650.0);

SpherePacking read_xyzr(const std::string& file);
// The box must be a cube with lo = 0 for this format.
void write_xyzr(const std::string& file, const SpherePacking& packing);

// By extension: `.data` is a LAMMPS data file, anything else the `x y z r` text format.
SpherePacking read_packing(const std::string& file);

// The periodic packing repeated `copies` times along each axis (copies^3 times the particles,
// the box copies times longer on each axis): the same periodic assembly, each copy's particles
// at the same places relative to their neighbours (as LAMMPS `replicate`). Ids run 1..N in copy
// order. Throws ConfigError for copies < 1.
SpherePacking replicate_periodic(const SpherePacking& packing, int copies);

}  // namespace grainlab
