#pragma once
// Runs a triaxial protocol: prepares a specimen (or loads a saved state), then the stages in
// order, writing series.csv, summary.json, manifest.json and the saved states of a run directory.
#include <chrono>
#include <functional>
#include <optional>
#include <memory>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "control/stress_path.hpp"
#include "engine/simulation.hpp"
#include "io/vtk_output.hpp"
#include "lab/protocol.hpp"
#include "measure/second_order_work.hpp"
#include "measure/triaxial_measures.hpp"

namespace grainlab {

// Protocol-level state saved with the model (the "extra" block of a state file).
struct LabState {
  TriaxialCell cell;
  double reference_height = 0.0, reference_radius = 0.0;  // strain reference: start of the first stage
  double mean_diameter = 0.0, max_diameter = 0.0;          // m
  double density_scaling = 1.0;
  double grain_friction = 0.3;                            // test friction of the grains
  std::uint64_t random_state = 0;
  std::vector<char> serialize() const;
  static LabState deserialize(const std::vector<char>& bytes);
};

// A specimen state worth reporting (stage start, instability onset): contact stresses.
struct StatePoint {
  bool found = false;
  double time = 0, p = 0, q = 0, eta = 0, void_ratio = 0, coordination = 0, axial_strain = 0;
  std::uint64_t step = 0;
};

// Everything a stage carries from step to step besides the model: saved in checkpoints so
// that a resumed stage continues exactly.
struct StageRuntime {
  double t0 = 0, height0 = 0, volume0 = 0, p0 = 0, confining = 0, held_q = 0, mean_target = 0;
  std::uint64_t step0 = 0;
  double last_strain = 0, last_time = 0;
  int calm_checks = 0, negative_run = 0;
  bool warned_inertia = false;
  StatePoint start, first_negative, sustained, run_start;
};

struct StageResult {
  std::string name, type, stop_reason;
  std::uint64_t steps = 0;
  double wall_seconds = 0.0, simulated_seconds = 0.0;
  TriaxialMeasures end;
  double held_q = 0.0;  // CSD
  // start: at the stage start. Instability onset (physics.md §6.2): the first window with
  // W2^P < 0 and the first of 3 consecutive negative windows; values at the end of that window.
  StatePoint start, first_negative, sustained;
};

struct PreparationTrial {
  double compaction_friction, void_ratio_chamber, void_ratio_interior;
  std::uint64_t steps;
  double wall_seconds;
};

class SeriesWriter;
using Clock = std::chrono::steady_clock;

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
  std::string write_checkpoint(std::size_t next_stage, const StageRuntime* runtime);

  Simulation sim;
  LabState lab;
  std::vector<StageResult> stage_results;
  std::vector<PreparationTrial> trials;
  bool quiet = false;  // no progress lines (tests)

  // Pieces, public for tests.
  void prepare();
  void load_start_state(const std::string& path);
  // `resume`: the runtime of a stage interrupted by a checkpoint (nullptr: a fresh stage).
  StageResult run_stage(const StageSpec& stage, std::size_t index, const StageRuntime* resume = nullptr);
  void save(const std::string& path) const;
  TriaxialMeasures measure() const;

 private:
  void build_model();
  void run_compaction_trial(const Simulation& grown, double friction, Simulation& out, PreparationTrial& trial);
  void write_summary(double wall_seconds) const;
  int run_stages(std::size_t first_stage, const StageRuntime* runtime, Clock::time_point start);
  // Restores the run block of a checkpoint; returns the stage to continue with and, when the
  // checkpoint was taken mid-stage, that stage's runtime.
  std::size_t restore_checkpoint(const std::vector<char>& block, std::optional<StageRuntime>& runtime);
  nlohmann::json stage_json(const StageResult& r) const;
  std::vector<nlohmann::json> completed_;   // summaries of finished stages
  Clock::time_point last_checkpoint_ = Clock::now();
  std::uint64_t checkpoint_series_bytes_ = 0;
  void write_manifest(double wall_seconds) const;
  ProtocolSpec spec_;
  std::string dir_;
  std::unique_ptr<SeriesWriter> series_;
  std::unique_ptr<VtkSeries> vtk_;
  nlohmann::json preparation_report_;
  WorkSnapshot last_snapshot_;  // W2 window start (the previous series row)
  bool have_snapshot_ = false;
  TriaxialMeasures last_row_;
  std::vector<std::string> warnings_;
};

}  // namespace grainlab
