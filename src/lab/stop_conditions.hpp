#pragma once
// Stop conditions of a stage, evaluated over a boundary sample (docs/protocol-reference.md).
#include <functional>
#include <string>

#include "lab/stage_state.hpp"

namespace grainlab {

// The boundary's state at a check: cheap, read from the wall or cell records.
struct StageSample {
  double mean_stress = 0, deviator_stress = 0;  // Pa, p' and q on the boundary
  double stage_axial_strain = 0;                // compression +
  double stage_time = 0;                        // s
  std::uint64_t stage_steps = 0;
  bool stress_on_target = false;  // every stress-controlled direction within tolerance of its target
};

// The reason the stage stops now, or "" to go on. Updates state.calm_checks (equilibrium needs
// ten checks in a row on target). `unbalanced_force_ratio` is called only when it decides.
std::string stop_reason(const StageSpec& stage, StageState& state, const StageSample& s, double unbalanced_force_limit,
                        const std::function<double()>& unbalanced_force_ratio);

// Fraction of the stage done, towards the nearest condition with a measurable distance (0..1).
double stage_progress(const StageSpec& stage, const StageState& state, const StageSample& s);

}  // namespace grainlab
