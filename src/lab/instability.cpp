#include "lab/instability.hpp"

#include <algorithm>

namespace grainlab {

namespace {
constexpr double kPa = 1e3;
constexpr double kWindowFactors[] = {0.25, 0.5, 1.0, 2.0, 4.0};  // the convergence table's windows, x the criterion's
}  // namespace

void OnsetTracker::add(const OnsetRow& row) {
  if (!open_) {  // the first row opens the first window
    open_ = true, start_p_ = row.mean_stress, w2_ = 0, scale_ = 0;
    return;
  }
  w2_ += row.w2, scale_ += row.w2_scale;
  if (start_p_ - row.mean_stress < criterion.window) return;  // p' has not fallen by a window yet
  const bool negative = w2_ < -criterion.noise_floor * scale_;
  if (negative) {
    if (!first_negative.found) first_negative = row.point;
    if (!in_run_) in_run_ = true, run_start_p_ = start_p_, run_point_ = row.point;
    if (!sustained.found && run_start_p_ - row.mean_stress >= criterion.sustained) sustained = run_point_;
  } else {
    in_run_ = false;
  }
  start_p_ = row.mean_stress, w2_ = 0, scale_ = 0;  // the next window opens here
}

nlohmann::json state_point_json(const StatePoint& o) {
  if (!o.found) return nlohmann::json();
  return nlohmann::json{{"time_s", o.time},       {"step", o.step},
                        {"p_kPa", o.p / kPa},     {"q_kPa", o.q / kPa},
                        {"eta", o.eta},           {"void_ratio", o.void_ratio},
                        {"coordination", o.coordination}, {"axial_strain", o.axial_strain}};
}

namespace {

OnsetTracker replay(const std::vector<OnsetRow>& rows, const OnsetCriterion& c) {
  OnsetTracker t{c};
  for (const OnsetRow& r : rows) t.add(r);
  return t;
}

// q below kQLostFraction of the held q, and still below until p' has fallen by the sustained
// length (or to the stage's end): the first row of that stretch.
StatePoint q_lost(const std::vector<OnsetRow>& rows, const OnsetCriterion& c, double held_q) {
  const double threshold = kQLostFraction * held_q;
  long candidate = -1;
  for (std::size_t j = 0; j < rows.size(); ++j) {
    if (rows[j].deviator_stress >= threshold) {
      candidate = -1;
      continue;
    }
    if (candidate < 0) candidate = static_cast<long>(j);
    if (rows[candidate].mean_stress - rows[j].mean_stress >= c.sustained) return rows[candidate].point;
  }
  return candidate >= 0 ? rows[candidate].point : StatePoint{};  // held to the stage's end
}

// The axial strain rate over each window (the criterion's p' windows) against the first's: the end
// of the first window whose rate is kStrainRateJumpFactor times the first window's.
StatePoint strain_rate_jump(const std::vector<OnsetRow>& rows, const OnsetCriterion& c) {
  if (rows.empty()) return {};
  std::size_t start = 0;
  double reference = -1;
  for (std::size_t j = 1; j < rows.size(); ++j) {
    if (rows[start].mean_stress - rows[j].mean_stress < c.window) continue;
    const double dt = rows[j].time - rows[start].time;
    const double rate = dt > 0 ? std::abs(rows[j].axial_strain - rows[start].axial_strain) / dt : 0.0;
    if (reference < 0) reference = rate;
    else if (reference > 0 && rate >= kStrainRateJumpFactor * reference) return rows[j].point;
    start = j;
  }
  return {};
}

}  // namespace

nlohmann::json instability_report(const std::vector<OnsetRow>& rows, const OnsetCriterion& criterion, double held_q) {
  const OnsetTracker main = replay(rows, criterion);
  nlohmann::json convergence = nlohmann::json::array();
  std::vector<double> near;  // sustained eta at w/2, w, 2w
  for (const double f : kWindowFactors) {
    OnsetCriterion c = criterion;
    c.window = f * criterion.window;
    const OnsetTracker t = replay(rows, c);
    convergence.push_back({{"window_kPa", c.window / kPa},
                           {"first_negative", state_point_json(t.first_negative)},
                           {"sustained", state_point_json(t.sustained)}});
    if (f >= 0.5 && f <= 2.0 && t.sustained.found) near.push_back(t.sustained.eta);
  }
  nlohmann::json uncertainty;
  if (near.size() >= 2)
    uncertainty = 0.5 * (*std::max_element(near.begin(), near.end()) - *std::min_element(near.begin(), near.end()));
  return {{"criterion",
           {{"window_kPa", criterion.window / kPa},
            {"sustained_kPa", criterion.sustained / kPa},
            {"noise_floor", criterion.noise_floor}}},
          {"first_negative", state_point_json(main.first_negative)},
          {"sustained", state_point_json(main.sustained)},
          {"sustained_eta_uncertainty", uncertainty},
          {"convergence", convergence},
          {"q_lost", held_q > 0 ? state_point_json(q_lost(rows, criterion, held_q)) : nlohmann::json()},
          {"strain_rate_jump", state_point_json(strain_rate_jump(rows, criterion))}};
}

}  // namespace grainlab
