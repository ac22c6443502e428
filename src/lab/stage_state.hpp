#pragma once
// What a stage carries from step to step besides the model: its clock origin, the law's
// references and the bookkeeping of its stop conditions and instability windows. Saved in
// checkpoints field by field (lab/checkpoint.cpp), so that a resumed stage continues exactly.
#include <cstdint>
#include <vector>

#include "lab/instability.hpp"
#include "lab/stage_laws.hpp"
#include "lab/state_point.hpp"

namespace grainlab {

struct StageState {
  double start_time = 0;              // s, model time at the stage start
  std::uint64_t start_step = 0;
  double start_height = 0;            // m, specimen height at the start (stage axial strain)
  double start_volume = 0;            // m^3, kept by the undrained law
  StageReferences references;
  double last_strain = 0, last_time = 0;  // stage axial strain and time at the last series row (strain rate)
  int calm_checks = 0;                // consecutive checks with every stress on target (equilibrium)
  bool warned_inertia = false;
  CycleState cycle;                   // the cyclic law's state (lab/cyclic_law.hpp)
  StatePoint start;
  // The stage's series rows as the onset criteria read them (lab/instability.hpp), and the
  // tracker of the run's criterion fed with them. Checkpoints save the rows; the tracker is
  // rebuilt from them on resume (the same bits).
  std::vector<OnsetRow> onset_rows;
  OnsetTracker onset;
};

}  // namespace grainlab
