#pragma once
// Instability onset from the particle-scale second-order work (Nicot et al. 2012;
// docs/physics.md §6.2): the first series window with W2^P < 0, and the first of
// kSustainedWindows consecutive negative windows (the onset reported as the instability point).
#include "lab/stage_state.hpp"

namespace grainlab {

constexpr int kSustainedWindows = 3;

// Updates the stage's onsets with the window ending at `point` (its W2^P in joules).
inline void track_instability(StageState& state, double w2_particle_scale, const StatePoint& point) {
  if (w2_particle_scale < 0) {
    if (!state.first_negative.found) state.first_negative = point;
    if (state.negative_windows == 0) state.run_start = point;
    ++state.negative_windows;
    if (state.negative_windows == kSustainedWindows && !state.sustained.found) state.sustained = state.run_start;
  } else {
    state.negative_windows = 0;
  }
}

}  // namespace grainlab
