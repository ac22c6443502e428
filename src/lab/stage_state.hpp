#pragma once
// What a stage carries from step to step besides the model: its clock origin, the law's
// references and the bookkeeping of its stop conditions and instability windows. Saved in
// checkpoints field by field (lab/checkpoint.cpp), so that a resumed stage continues exactly.
#include <cstdint>

#include "lab/stage_laws.hpp"

namespace grainlab {

// A specimen state worth reporting (stage start, instability onset), from contact stresses.
struct StatePoint {
  bool found = false;
  double time = 0, p = 0, q = 0, eta = 0, void_ratio = 0, coordination = 0, axial_strain = 0;
  std::uint64_t step = 0;
};

struct StageState {
  double start_time = 0;              // s, model time at the stage start
  std::uint64_t start_step = 0;
  double start_height = 0;            // m, specimen height at the start (stage axial strain)
  double start_volume = 0;            // m^3, kept by the undrained law
  StageReferences references;
  double last_strain = 0, last_time = 0;  // stage axial strain and time at the last series row (strain rate)
  int calm_checks = 0;                // consecutive checks with every stress on target (equilibrium)
  int negative_windows = 0;           // consecutive series windows with W2^P < 0
  bool warned_inertia = false;
  CycleState cycle;                   // the cyclic law's state (lab/cyclic_law.hpp)
  StatePoint start, first_negative, sustained, run_start;
};

}  // namespace grainlab
