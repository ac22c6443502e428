#pragma once
// Runs a triaxial protocol: prepares a specimen (or loads a saved state), then the stages in
// order, writing series.csv, summary.json, manifest.json and the saved states of a run directory.
#include <functional>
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

struct StageResult {
  std::string name, type, stop_reason;
  std::uint64_t steps = 0;
  double wall_seconds = 0.0, simulated_seconds = 0.0;
  TriaxialMeasures start, end;
  double start_time = 0.0, end_time = 0.0;
  std::uint64_t start_step = 0;
  double held_q = 0.0;  // CSD
  // Instability onset (physics.md §6.2): the first window with W2^P < 0 and the first of
  // kSustainedWindows consecutive negative windows; the values at the end of that window.
  struct Onset {
    bool found = false;
    double time = 0, p = 0, q = 0, eta = 0, void_ratio = 0, coordination = 0, axial_strain = 0;
    std::uint64_t step = 0;
  };
  Onset first_negative, sustained;
};

struct PreparationTrial {
  double compaction_friction, void_ratio_chamber, void_ratio_interior;
  std::uint64_t steps;
  double wall_seconds;
};

class SeriesWriter;

class TriaxialTest {
 public:
  TriaxialTest(ProtocolSpec spec, std::string output_directory);
  ~TriaxialTest();
  TriaxialTest(TriaxialTest&&) noexcept;
  // Prepare or load, run every stage; returns the process exit code.
  int run();

  Simulation sim;
  LabState lab;
  std::vector<StageResult> stage_results;
  std::vector<PreparationTrial> trials;
  bool quiet = false;  // no progress lines (tests)

  // Pieces, public for tests.
  void prepare();
  void load_start_state(const std::string& path);
  StageResult run_stage(const StageSpec& stage, std::size_t index);
  void save(const std::string& path) const;
  TriaxialMeasures measure() const;

 private:
  void build_model();
  double run_compaction_trial(const Simulation& grown, double friction, Simulation& out, PreparationTrial& trial);
  void write_summary(double wall_seconds) const;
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
