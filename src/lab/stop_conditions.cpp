#include "lab/stop_conditions.hpp"

#include <algorithm>
#include <cmath>
#include <fmt/format.h>

namespace grainlab {

std::string stop_reason(const StageSpec& stage, StageState& state, const StageSample& s, double unbalanced_force_limit,
                        const std::function<double()>& unbalanced_force_ratio) {
  constexpr double kPa = 1e3;
  const StopConditions& c = stage.stop;
  const double q = s.deviator_stress, p = s.mean_stress, held_q = state.references.held_q;
  if (c.q_at_least && q >= *c.q_at_least) return fmt::format("q reached {:.2f} kPa", q / kPa);
  if (c.q_below_fraction && q < *c.q_below_fraction * held_q)
    return fmt::format("q fell below {} of the held {:.2f} kPa", *c.q_below_fraction, held_q / kPa);
  if (c.axial_strain && s.stage_axial_strain >= *c.axial_strain) return "axial strain reached";
  if (c.mean_stress_below && p < *c.mean_stress_below)
    return fmt::format("p' fell below {:.2f} kPa", *c.mean_stress_below / kPa);
  if (c.time && s.stage_time >= *c.time) return "stage time reached";
  if (c.max_steps && s.stage_steps >= *c.max_steps) return "step limit reached";
  if (c.mean_stress_below_fraction && p < *c.mean_stress_below_fraction * state.references.mean_stress)
    return fmt::format("liquefaction: p' fell below {} of p'0 = {:.2f} kPa (r_u = {:.3f}) in cycle {}",
                       *c.mean_stress_below_fraction, state.references.mean_stress / kPa,
                       1 - p / state.references.mean_stress, state.cycle.current.cycle);
  if (std::string law = stage_law_stop(stage, state.references, state.cycle, s.stage_time); !law.empty()) return law;
  if (c.instability && state.onset.sustained.found) return "instability (sustained negative W2^P)";
  if (c.equilibrium) {
    state.calm_checks = s.stress_on_target ? state.calm_checks + 1 : 0;
    if (state.calm_checks >= 10 && unbalanced_force_ratio() < unbalanced_force_limit) return "equilibrium";
  }
  return "";
}

double stage_progress(const StageSpec& stage, const StageState& state, const StageSample& s) {
  const StopConditions& c = stage.stop;
  double done = 0.0;
  auto towards = [&](double value) {
    if (std::isfinite(value)) done = std::max(done, std::clamp(value, 0.0, 1.0));
  };
  if (c.axial_strain) towards(s.stage_axial_strain / *c.axial_strain);
  if (c.time) towards(s.stage_time / *c.time);
  if (c.max_steps) towards(static_cast<double>(s.stage_steps) / *c.max_steps);
  if (c.q_at_least) towards((s.deviator_stress - state.start.q) / (*c.q_at_least - state.start.q));
  if (c.cycles) towards(static_cast<double>(state.cycle.done.size()) / *c.cycles);
  if (c.mean_stress_below)
    towards((state.references.mean_stress - s.mean_stress) / (state.references.mean_stress - *c.mean_stress_below));
  return done;
}

}  // namespace grainlab
