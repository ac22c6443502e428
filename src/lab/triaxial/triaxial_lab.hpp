#pragma once
// A triaxial test protocol, run end to end: the cylinder wing on the stage runner. Prepares a
// specimen (or loads a saved state), then runs the stages in order, writing series.csv,
// summary.json, manifest.json, checkpoints and the saved states of one run directory.
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "lab/stage_runner.hpp"
#include "lab/triaxial/preparation.hpp"
#include "lab/triaxial/protocol.hpp"
#include "lab/triaxial/triaxial_wing.hpp"

namespace grainlab {

class TriaxialTest {
 public:
  TriaxialTest(ProtocolSpec spec, std::string output_directory);
  ~TriaxialTest();
  TriaxialTest(TriaxialTest&&) noexcept;

  // Prepare or load, run every stage; returns the process exit code. Throws Interrupted after
  // writing a checkpoint when SIGINT/SIGTERM arrived.
  int run();
  // Continue the run in `directory` from its newest valid checkpoint (older ones if the newest
  // is unreadable); outputs after the checkpoint are rewritten.
  static int resume(const std::string& directory, bool quiet = false);

  void load_start_state(const std::string& path);
  // One stage on the model as it is (no series: recording starts with run()).
  StageResult run_stage(const StageSpec& stage, std::size_t index) {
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
  TriaxialMeasures measure() const { return wing_->measure(); }
  Simulation& sim() { return wing_->sim; }
  const LabState& lab() const { return wing_->lab; }
  const std::vector<StageResult>& stage_results() const { return runner_->stage_results(); }
  bool quiet = false;  // no progress lines (tests)

 private:
  std::unique_ptr<ProtocolSpec> spec_;  // stable address: the wing refers to it
  std::string dir_;
  std::unique_ptr<TriaxialWing> wing_;
  std::unique_ptr<StageRunner> runner_;
  std::vector<PreparationTrial> trials_;
};

}  // namespace grainlab
