#pragma once
// Specimen preparation in the periodic cell (docs/physics.md §13.5): the particle sizes of the
// cylinder's plan (the same grading draw), a random non-overlapping gas in a cubic cell, then
// isotropic compaction to p'0 by the cell's servo at a compaction friction — the same friction
// search for a target e0 (lab/friction_search) — and re-equilibration at the test friction.
// No wall layer: the cell's void ratio is the specimen's, chamber and interior alike.
#include <vector>

#include <nlohmann/json.hpp>

#include "lab/periodic/cell_wing.hpp"
#include "lab/stage_runner.hpp"
#include "lab/friction_search.hpp"
#include "lab/specimen_plan.hpp"

namespace grainlab {

// Solid fraction of the random gas the compaction starts from (random sequential addition
// places spheres without overlap up to about 0.38).
inline constexpr double kCellGasSolidFraction = 0.3;

// The cubic cell's edge at e0, the smallest edge a cell may have (2.5 times the largest
// cutoff, d_max + skin), and the refusal (ConfigError) of a cell below it, returning the edge:
// the limit the preparation and `grainlab check` share.
double periodic_cell_edge(const ProtocolSpec& spec, const SpecimenPlan& plan);
double smallest_periodic_cell_edge(const ProtocolSpec& spec, const SpecimenPlan& plan);
double refuse_small_cell(const ProtocolSpec& spec, const SpecimenPlan& plan);

class CellPreparation {
 public:
  CellPreparation(const ProtocolSpec& spec, PeriodicCellWing& wing, StageRunner& runner, bool quiet);
  // Prepares the wing's model and lab state; returns the preparation report (summary.json).
  nlohmann::json run();
  std::vector<PreparationTrial> trials;

 private:
  void place_gas(const std::vector<double>& diameters, double edge, Random& random);
  PreparationTrial compaction_trial(const Simulation& gas, double friction, Simulation& out);
  const ProtocolSpec& spec_;
  PeriodicCellWing& wing_;
  StageRunner& runner_;
  Simulation& sim;
  bool quiet_;
};

}  // namespace grainlab
