#pragma once
// A test protocol, run end to end: the wing the protocol's `boundary` names (lab/run/wing_registry:
// the cylinder or the periodic cell) on the stage runner. Prepares a specimen (lab/preparation,
// the same for every wing) or loads a saved state, then runs the stages in order, writing
// series.csv, summary.json, manifest.json, checkpoints and the saved states of one run directory.
#include <functional>
#include <memory>
#include <stdexcept>
#include <string>
#include <typeinfo>
#include <vector>

#include "io/run_directory.hpp"
#include "lab/friction_search.hpp"
#include "lab/protocol.hpp"
#include "lab/stage_runner.hpp"
#include "lab/test_wing.hpp"

namespace grainlab {

class TriaxialTest {
 public:
  TriaxialTest(ProtocolSpec spec, std::string output_directory);
  ~TriaxialTest();
  TriaxialTest(TriaxialTest&&) noexcept;

  // Prepare or load, run every stage; returns the process exit code. Before any work: the
  // specimen's size is checked, the start state loaded, the output directory created, locked
  // (held until this object dies), refused if it holds an earlier run (unless `overwrite`:
  // that run's files are removed first) and probed for writing (docs/runs.md). Throws
  // Interrupted after writing a checkpoint when SIGINT/SIGTERM arrived.
  int run();
  // Continue the run in `directory` from its newest valid checkpoint of this run (older ones if
  // the newest is unreadable or another run's); outputs after the checkpoint are rewritten. The
  // directory is locked for the call; an edited protocol.toml is refused. `threads` > 0: the run
  // goes on with that many threads instead of the protocol's (results do not depend on it).
  // `trial_cache`: as the member below, for a preparation that goes on.
  static int resume(const std::string& directory, bool quiet = false, int threads = 0, const std::string& trial_cache = "");

  // A saved state into the model: the run's settings and the protocol's model keys applied to it
  // (apply_start_protocol: applied or refused, never ignored).
  void load_start_state(const std::string& path);
  // The protocol's own [start] state, as run() loads it: ConfigError naming start.state when it
  // cannot be read, or naming the key a [start] protocol may not give.
  void load_protocol_start_state();
  // One stage on the model as it is (no series: recording starts with run()).
  // std::logic_error before a specimen is there (run() prepares or loads it, load_start_state).
  StageResult run_stage(const StageSpec& stage, std::size_t index) {
    require_specimen("run_stage");
    return runner_->run_stage(stage, index, spec_->stage_control());
  }
  // The stage observer (StageRunner::observer): called every `every` steps of each protocol
  // stage, true stops the stage. An empty function removes it.
  void set_stage_observer(std::function<bool(std::uint64_t step)> observer, std::uint64_t every) {
    runner_->observer = std::move(observer);
    runner_->observer_every = every;
  }
  const std::string& output_directory() const { return dir_; }
  const ProtocolSpec& protocol() const { return *spec_; }
  const std::vector<PreparationTrial>& trials() const { return trials_; }
  // The wing as its own type (TriaxialWing, PeriodicCellWing: its measures and lab state), for
  // the bindings and tests: std::logic_error before a specimen is there, and when the protocol's
  // boundary is another wing's. `what`: the caller's name, for the message.
  template <class Wing>
  const Wing& wing_as(const char* what) const {
    require_specimen(what);
    if (const auto* w = dynamic_cast<const Wing*>(wing_.get())) return *w;
    throw std::logic_error(std::string("TriaxialTest.") + what + ": not available with boundary = \"" + boundary_key() +
                           "\" (another wing's measure)");
  }
  Simulation& sim() { return wing_->model(); }
  const std::vector<StageResult>& stage_results() const { return runner_->stage_results(); }
  bool quiet = false;      // no progress lines (tests)
  bool overwrite = false;  // run(): remove an earlier run's files from the output directory first
  // The compaction-trial cache's directory (lab/compaction_trial_cache.hpp), "": none. The
  // results are the same with it or without.
  std::string trial_cache;

 private:
  std::unique_ptr<ProtocolSpec> spec_;  // stable address: the wing refers to it
  std::string dir_;
  std::unique_ptr<TestWing> wing_;  // the protocol's boundary's (lab/run/wing_registry)
  std::unique_ptr<StageRunner> runner_;
  void require_specimen(const char* what) const;
  std::string boundary_key() const;
  void adopt_loaded_state();
  // From the preparation (or the start state) on: the stages, their records. `resume_preparation`:
  // the preparation continues from its checkpoint.
  int prepare_and_run(Clock::time_point start, bool resume_preparation);
  std::vector<PreparationTrial> trials_;
  NewRunDirectory directory_;  // the lock on dir_, while this object lives
};

}  // namespace grainlab
