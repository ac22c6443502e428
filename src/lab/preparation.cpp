#include "lab/preparation.hpp"

#include <algorithm>
#include <cmath>
#include <fmt/format.h>

#include "io/state_file.hpp"
#include "lab/checkpoint.hpp"
#include "lab/compaction_trial_cache.hpp"
#include "util/interrupt.hpp"

namespace grainlab {

namespace {
double seconds_since(Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); }
}  // namespace

SpecimenPreparation::SpecimenPreparation(const ProtocolSpec& spec, TestWing& wing, StageRunner& runner, bool quiet)
    : spec_(spec), wing_(wing), runner_(runner), sim(wing.model()), quiet_(quiet) {}

nlohmann::json SpecimenPreparation::run() {
  const SpecimenSpec& s = *spec_.specimen;
  const auto start = Clock::now();
  Random random{s.seed};

  // 1. Particle sizes from the grading curve, the specimen they make, the wing's refusals and
  //    the report's keys of sizes.
  const SpecimenPlan plan = plan_specimen(spec_, random);
  nlohmann::json report;
  wing_.begin_preparation(plan, report);

  // 2. The frictionless assembly, grown (the wing's), or its checkpoint.
  Saved saved;
  const bool resumed = resume && load_checkpoint(saved);
  // A checkpoint inside the growth or inside a trial (preparation_checkpoint.cpp).
  if (resume) progress_ = load_progress(resumed);
  Simulation grown;
  std::uint64_t growth_total = 0;
  if (resumed) {
    grown = sim;  // loaded with the lab state
    random.state = saved.random_state;
    growth_total = saved.growth_total;
  } else {
    std::uint64_t growth_done = 0;
    if (progress_ && progress_->growth) {  // stopped while growing: on from its step
      sim = std::move(progress_->model);
      apply_run_settings(sim, spec_.run);
      restore_lab_state(progress_->lab_bytes);
      random.state = progress_->random_state;
      growth_done = progress_->growth_steps_done;
      progress_.reset();
    } else {
      wing_.place_specimen(plan, random);
    }
    grow(growth_done, random.state);
    grown = sim;
    growth_total = sim.step;
    // The grown assembly is checkpointed at once: a stop in the first trial resumes there.
    write_checkpoint(grown, random.state, growth_total, 0, nullptr);
  }

  // 3. Isotropic compaction to p'0 with a compaction friction; friction search for a target e0.
  auto e_of = [&](const PreparationTrial& t) { return s.target_is_interior ? t.void_ratio_interior : t.void_ratio_chamber; };
  Simulation best;
  PreparationTrial best_trial{};
  double best_error = INFINITY;
  std::size_t best_index = 0;
  const std::uint64_t random_state = random.state;
  const CompactionTrialCache cache(trial_cache, runner_.protocol_text(), grown, lab_state_bytes());
  auto trial = [&](double friction) {
    const std::size_t k = trials.size();
    PreparationTrial t{};
    Simulation result;
    const bool replayed = k < saved.trials.size();  // done before the checkpoint: its result as it was
    if (replayed) {
      t = saved.trials[k];
      if (t.compaction_friction != friction)
        throw std::runtime_error(fmt::format("{}: the preparation checkpoint's trial {} used friction {}, the search "
                                             "asks for {}; run again with --overwrite",
                                             preparation_checkpoint_path(run_directory), k + 1, t.compaction_friction,
                                             friction));
    } else if (const auto start = Clock::now(); const auto cached = cache.find(friction, result)) {
      t = *cached;
      t.wall_seconds = seconds_since(start);
    } else {
      compaction_trial(grown, friction, result, t);
      cache.store(t, result);
    }
    trials.push_back(t);
    if (!quiet_)
      fmt::print("  compaction trial {}: friction {:.4f} -> e = {}, {} steps, {:.1f} s{}\n", trials.size(), friction,
                 wing_.void_ratio_text(t.void_ratio_chamber, t.void_ratio_interior), t.steps, t.wall_seconds,
                 replayed ? " (from the checkpoint)" : t.from_cache ? " (from the compaction-trial cache)" : "");
    const double error = s.target_void_ratio ? std::abs(e_of(t) - *s.target_void_ratio) : 0.0;
    const bool better = error < best_error;
    if (better) {
      best_error = error, best_trial = t, best_index = k;
      if (!replayed) {
        best = std::move(result);
      } else if (k == saved.best_index) {  // the best of the replayed trials: its saved end state
        std::vector<char> extra;
        load_state(preparation_trial_path(run_directory, k + 1), best, extra);
      }
    }
    if (!replayed) write_checkpoint(grown, random_state, growth_total, best_index, better ? &best : nullptr);
    return e_of(t);
  };
  const std::string note = search_compaction_friction(
      spec_, trial, [&] { return std::pair<double, double>{e_of(best_trial), best_trial.compaction_friction}; });
  if (!note.empty()) {
    report["target_not_reached"] = note;
    if (!quiet_) fmt::print("  {}\n", note);
  }

  // 4. The best trial's specimen, its strain references and measures (the wing's).
  sim = std::move(best);
  const std::string prepared = wing_.finish_preparation(report, {growth_total, random.state});
  const auto [chamber, interior] = wing_.void_ratios();  // the cell's are equal: no wall layer
  report["void_ratio_chamber"] = chamber;
  report["void_ratio_interior"] = interior;
  report["time_step_s"] = sim.settings.time_step;
  report["trials"] = nlohmann::json::array();
  for (const auto& t : trials) report["trials"].push_back(trial_json(t));
  report["compaction_friction"] = best_trial.compaction_friction;
  report["target_void_ratio"] = s.target_void_ratio ? nlohmann::json(*s.target_void_ratio) : nlohmann::json();
  report["wall_seconds"] = seconds_since(start);
  if (!quiet_) fmt::print("prepared: {}, {} trials, {:.1f} s\n", prepared, trials.size(), seconds_since(start));
  return report;
}

void SpecimenPreparation::compaction_trial(const Simulation& grown, double friction, Simulation& out,
                                           PreparationTrial& trial) {
  const auto start = Clock::now();
  const std::size_t k = trials.size();
  Simulation keep = std::move(sim);
  // A trial stopped at a checkpoint of its own goes on from there (the same bits).
  std::optional<CompactionTrialResume> resumed;
  if (progress_ && !progress_->growth && progress_->trial == k && progress_->friction == friction) {
    sim = std::move(progress_->model);
    apply_run_settings(sim, spec_.run);
    restore_lab_state(progress_->lab_bytes);
    resumed = CompactionTrialResume{progress_->phase, progress_->runtime};
    if (!quiet_) fmt::print("  compaction trial {}: resumed at step {}\n", k + 1, sim.step);
  } else {
    sim = grown;
  }
  progress_.reset();
  const std::uint64_t step0 = grown.step;
  runner_.preparation_checkpoint = [&](const StageSpec& stage, const StageState& runtime) {
    return write_progress_trial(k, friction, stage.name == kReequilibrationStageName ? 1 : 0, runtime);
  };
  struct Unhook {
    StageRunner& runner;
    ~Unhook() { runner.preparation_checkpoint = nullptr; }
  } unhook{runner_};
  run_compaction_trial(runner_, sim, spec_, friction, spec_.grain.friction, resumed ? &*resumed : nullptr);
  const auto [chamber, interior] = wing_.void_ratios();
  trial = {friction, chamber, interior, sim.step - step0, seconds_since(start)};
  out = std::move(sim);
  sim = std::move(keep);
}

// The wing's growth (TestWing::grow), from step `done` on; checkpointed on the stages' schedule
// and on SIGINT/SIGTERM, so that a stop resumes where it was (the same bits as a growth that
// never stopped).
void SpecimenPreparation::grow(std::uint64_t done, std::uint64_t random_state) {
  const std::uint64_t growth_steps = wing_.growth_steps();
  const std::uint64_t every = std::max<std::uint64_t>(1, spec_.run.checkpoint_every);
  const std::uint64_t first = std::max<std::uint64_t>(1, every / 10);
  auto last_checkpoint = Clock::now();
  for (std::uint64_t k = done; k < growth_steps; ++k) {
    const int signal = interrupt_signal().load();
    const bool due = k > done && (k % every == 0 || k == first ||
                                  seconds_since(last_checkpoint) > 60.0 * spec_.run.checkpoint_minutes);
    if (!run_directory.empty() && (signal || due)) {
      write_progress_growth(k, random_state);
      last_checkpoint = Clock::now();
    }
    if (signal)
      throw Interrupted{signal, run_directory.empty() ? "" : checkpoint,
                        fmt::format("while growing the particle cloud (growth step {} of {})", k, growth_steps)};
    wing_.grow(k);
  }
  wing_.end_growth();
}

}  // namespace grainlab
