#pragma once
// The friction search of a specimen preparation (docs/physics.md §4.2), shared by every
// boundary: compactions to p'0 at different grain frictions until the void ratio reached is
// within the tolerance of the target e0 — the frictionless compaction first (the densest), then
// the test friction (the loosest), then regula falsi (Illinois variant) on e(mu) = e0.
#include <cstdint>
#include <functional>
#include <string>

#include <nlohmann/json.hpp>

#include "engine/simulation.hpp"
#include "lab/stage_runner.hpp"
#include "lab/protocol.hpp"

namespace grainlab {

// One compaction trial's result, as every boundary's preparation reports it.
struct PreparationTrial {
  double compaction_friction, void_ratio_chamber, void_ratio_interior;
  std::uint64_t steps;
  double wall_seconds;       // this run's (a trial from the cache: the time to load it)
  bool from_cache = false;   // taken from the compaction-trial cache (lab/compaction_trial_cache.hpp)
};

// A trial as the preparation report lists it (summary.json "preparation.trials"): the same keys for
// every boundary (in the periodic cell the chamber and interior void ratios are the cell's).
nlohmann::json trial_json(const PreparationTrial& t);

// `trial(mu)`: one compaction at friction mu, returns the void ratio it reached (the one the
// target refers to); `closest()`: {void ratio, friction} of the best trial so far (messages).
// Without a target, one trial at specimen.compaction_friction (default: the test friction).
// Returns a note when the target is denser than the densest specimen and
// specimen.densest_if_unreachable is set (the densest is used), "" otherwise; throws ConfigError
// for an unreachable target or when max_trials are spent.
std::string search_compaction_friction(const ProtocolSpec& spec, const std::function<double(double)>& trial,
                                       const std::function<std::pair<double, double>()>& closest);

// One compaction trial on the runner's model `sim` (holding the assembly to compact): the grains
// at `friction`, local damping specimen.compaction_damping, an isotropic stage to p'0 with the
// preparation servo and the looser compaction equilibrium criterion; then the test friction
// `test_friction` and the run's damping restored and the specimen re-equilibrated under the same
// stress (the usual practice; YADE's TriaxialTest compacts at compactionFrictionDeg the same way).
// Every boundary's preparer calls it with its own model and measures the result itself.
// `resume`: a trial stopped at a checkpoint inside its compaction (phase 0) or its
// re-equilibration (phase 1), continued from that stage's runtime on the model as loaded.
struct CompactionTrialResume {
  int phase = 0;
  StageState runtime;
};
inline constexpr const char* kCompactionStageName = "compaction";
inline constexpr const char* kReequilibrationStageName = "re-equilibration";
void run_compaction_trial(StageRunner& runner, Simulation& sim, const ProtocolSpec& spec, double friction,
                          double test_friction, const CompactionTrialResume* resume = nullptr);

}  // namespace grainlab
