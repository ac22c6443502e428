#pragma once
// The stage runner: what every element test shares. It runs the stages of a protocol on a
// wing (lab/test_wing.hpp) and owns the run directory's records: series.csv rows on schedule
// with the second-order work of each window, instability onsets, stop conditions, health
// checks, ParaView snapshots, progress with an ETA, checkpoints (periodic, at stage ends and
// on SIGINT/SIGTERM), summary.json and manifest.json.
#include <chrono>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "io/run_output.hpp"
#include "io/vtk_output.hpp"
#include "lab/run_settings.hpp"
#include "lab/test_wing.hpp"

namespace grainlab {

using Clock = std::chrono::steady_clock;

struct StageResult {
  std::string name, type, stop_reason;
  std::uint64_t steps = 0;
  double wall_seconds = 0.0, simulated_seconds = 0.0;
  double held_q = 0.0;  // Pa, CSD
  // At the stage start, and the instability onsets of the run's criterion (lab/instability.hpp,
  // docs/physics.md §6.2): the first negative W2^P window and the sustained onset.
  StatePoint start, first_negative, sustained;
  nlohmann::json end;   // the wing's end-of-stage measures
  std::vector<nlohmann::json> cycles;  // cyclic stages: one row per cycle (lab/cyclic_law.hpp cycle_json)
  nlohmann::json instability;          // shearing stages: the onset report (lab/instability.hpp); null otherwise
};

class StageRunner {
 public:
  // `protocol_file`: named in summary.json and manifest.json.
  StageRunner(TestWing& wing, RunSettings settings, std::string run_directory, std::string protocol_file);
  ~StageRunner();

  bool quiet = false;  // no progress lines (tests)

  // An optional observer of the protocol's stages (e.g. a Python callback): called with the
  // model's step after every observer_every-th step of a stage (after that step's series row),
  // never during specimen preparation (stage index 0). Returning true stops the stage with stop
  // reason "stopped by callback"; the run goes on with the next stage. Not set: no effect.
  std::function<bool(std::uint64_t step)> observer;
  std::uint64_t observer_every = 1000;

  // The preparation's checkpoint inside its stages (stage index 0, before recording starts):
  // called on the stages' checkpoint schedule and on SIGINT/SIGTERM with the stage and its
  // runtime; returns the file written, and a signal then stops the stage (Interrupted naming
  // it). Not set: a signal stops a preparation stage without a checkpoint.
  std::function<std::string(const StageSpec& stage, const StageState& runtime)> preparation_checkpoint;

  // Runs one stage to its stop condition. Recording (series rows, checkpoints) happens once
  // start_recording() was called; before that (specimen preparation) a signal stops the stage
  // without a checkpoint. `resume`: the runtime of a stage interrupted by a checkpoint.
  StageResult run_stage(const StageSpec& stage, std::size_t index, const StageControl& control,
                        const StageState* resume = nullptr);

  // Opens series.csv (and the ParaView series) and writes the row before the first stage.
  void start_recording();
  // Runs stages[first..] and writes the summary, a checkpoint and the stage's saved state
  // after each; returns the exit code (0).
  int run_stages(const std::vector<StageSpec>& stages, const StageControl& control, std::size_t first,
                 const StageState* runtime, Clock::time_point start);
  // Restores the newest readable checkpoint of the run directory (older ones if the newest is
  // unreadable); returns the stage to continue with and, when taken mid-stage, its runtime.
  std::size_t resume_from_checkpoint(std::optional<StageState>& runtime);

  // A state file of the model with the wing's state, e.g. a stage's save_state.
  void save_model_state(const std::string& path) const;
  // Loads a state file into the wing's model and the wing's state.
  void load_model_state(const std::string& path);
  std::string write_checkpoint(std::size_t next_stage, const StageState* runtime);
  void write_manifest(double wall_seconds) const;

  // The run's id (manifest.json and every checkpoint) and the text of its protocol.toml (its
  // hash and text go into every checkpoint). On resume: the values the checkpoints must carry —
  // a checkpoint of another run is skipped, an edited protocol refused with what changed.
  void set_run_identity(std::string run_id, std::string protocol_text) {
    run_id_ = std::move(run_id);
    protocol_text_ = std::move(protocol_text);
  }
  const std::string& run_id() const { return run_id_; }
  const std::string& protocol_text() const { return protocol_text_; }

  void set_preparation_report(nlohmann::json report) { preparation_report_ = std::move(report); }
  void set_start_state(std::string path) { start_state_ = std::move(path); }
  const std::vector<StageResult>& stage_results() const { return stage_results_; }

 private:
  void write_row(const StageSpec* stage, std::size_t index, StageState* state);
  void print_progress(const StageSpec& stage, const StageState& state, const StageSample& sample,
                      double elapsed_seconds, std::uint64_t steps_this_session);
  void write_summary(double wall_seconds) const;
  // cycles.csv: the cycles of the finished stages, then `current` (the stage running).
  void write_cycles(const std::vector<nlohmann::json>& current) const;
  nlohmann::json stage_json(const StageResult& r) const;
  std::size_t restore_run_block(const std::vector<char>& block, const std::optional<nlohmann::json>& record,
                                std::optional<StageState>& runtime);

  TestWing& wing_;
  RunSettings settings_;
  std::string dir_, protocol_file_, start_state_;
  std::unique_ptr<CsvWriter> series_;
  std::unique_ptr<VtkSeries> vtk_;
  WorkSnapshot last_snapshot_;  // W2 window start (the previous series row)
  bool have_snapshot_ = false;
  std::vector<StageResult> stage_results_;
  std::vector<nlohmann::json> completed_;  // summaries of finished stages
  std::vector<std::string> warnings_;
  nlohmann::json preparation_report_;
  std::string run_id_, protocol_text_;
  Clock::time_point run_start_ = Clock::now();
  Clock::time_point last_checkpoint_ = Clock::now();
  std::uint64_t checkpoint_series_bytes_ = 0;
};

}  // namespace grainlab
