#pragma once
// The periodic cell's specimen (docs/physics.md §13.5): the particle sizes of the specimen plan
// (the cylinder's draw), a random non-overlapping gas in a cubic cell, compacted by the cell's
// servo in the preparation every wing shares (lab/preparation). No wall layer: the cell's void
// ratio is the specimen's, chamber and interior alike. The wing's hooks are in cell_specimen.cpp.
#include "lab/specimen_plan.hpp"

namespace grainlab {

// Solid fraction of the random gas the compaction starts from (random sequential addition
// places spheres without overlap up to about 0.38).
inline constexpr double kCellGasSolidFraction = 0.3;

// The cubic cell's edge at e0, and the smallest edge a cell may have (2.5 times the largest
// cutoff, d_max + skin): the limit the preparation and `grainlab check` share.
double periodic_cell_edge(const ProtocolSpec& spec, const SpecimenPlan& plan);
double smallest_periodic_cell_edge(const ProtocolSpec& spec, const SpecimenPlan& plan);

}  // namespace grainlab
