#pragma once
// Instability onsets of a shearing stage from the particle-scale second-order work W2^P (Nicot et
// al. 2012; docs/physics.md §6.2), with windows measured by the fall of p', not by steps:
//   - a window opens at a series row and closes at the first row where p' (the boundary's) has
//     fallen by `window` since it opened; its W2^P is the sum of the rows' W2^P, its work scale the
//     sum of their sum |df||dl| + sum |df^p||dx^p|;
//   - a window is negative when its W2^P < -noise_floor x its work scale (a noise floor relative
//     to the work done in the window: W2^P of +-1e-15 J is no sign);
//   - first_negative: the end of the first negative window; sustained: the end of the first
//     window of the first run of negative windows, none positive between, over which p' fell by
//     at least `sustained`.
// A specimen at rest closes no window, so it is never flagged; the onset converges as the window
// shrinks at a fixed sustained length (convergence in the stage summary). Two macroscopic onsets
// from the same rows (peers' criteria, a check of the W2^P onset): q lost, and the axial strain
// rate jump. One definition for the runner, the summaries, the report and Python.
#include <vector>

#include <nlohmann/json.hpp>

#include "lab/state_point.hpp"

namespace grainlab {

struct OnsetCriterion {
  double window = 2e3;        // Pa: a W2^P window closes once p' has fallen by this
  double sustained = 10e3;    // Pa: the fall of p' over which negative windows make a sustained onset
  double noise_floor = 1e-3;  // a window is negative when W2^P < -noise_floor x its work scale
};

// The macroscopic criteria's thresholds (docs/physics.md §6.2).
constexpr double kQLostFraction = 0.995;     // q lost: q below 99.5 % of the held q, sustained
constexpr double kStrainRateJumpFactor = 10;  // the axial strain rate at 10 x its value at the stage start

// One series row of a shearing stage, as the onset criteria read it.
struct OnsetRow {
  double mean_stress = 0, deviator_stress = 0;  // Pa: the boundary's (the control stresses)
  double axial_strain = 0, time = 0;            // the stage's axial strain (compression +), model time (s)
  double w2 = 0, w2_scale = 0;                  // J: W2^P of the window ending at the row, and its work scale
  StatePoint point;                             // the specimen's state at the row
};

// The W2^P windows of one window size, fed row by row (the stage's first row opens the first window).
struct OnsetTracker {
  OnsetTracker() = default;
  explicit OnsetTracker(const OnsetCriterion& c) : criterion(c) {}

  OnsetCriterion criterion;
  StatePoint first_negative, sustained;

  void add(const OnsetRow& row);

 private:
  bool open_ = false;
  double start_p_ = 0, w2_ = 0, scale_ = 0;
  bool in_run_ = false;
  double run_start_p_ = 0;
  StatePoint run_point_;
};

// The stage's onset report (summary.json "instability"): the criterion, first_negative and
// sustained at its window, the convergence of both over the windows w/4, w/2, w, 2w, 4w at the
// same sustained length, the uncertainty of the sustained onset's eta (half the range over w/2,
// w, 2w), and the macroscopic onsets: q lost (`held_q` > 0: CSD stages) and the strain-rate jump.
nlohmann::json instability_report(const std::vector<OnsetRow>& rows, const OnsetCriterion& criterion, double held_q);

// A state point as the summaries write it (null when not found).
nlohmann::json state_point_json(const StatePoint& point);

}  // namespace grainlab
