#pragma once
// Specimen preparation on any wing (docs/physics.md §4.2, §4.3, §13.5): the particle sizes of the
// specimen plan, the wing's frictionless assembly (the cylinder's random cloud grown affinely to
// full size, the cell's random gas), isotropic compaction to p'0 at a reduced friction (the
// friction search for a target e0, lab/friction_search), then re-equilibration at the test
// friction. What every boundary gets from it: checkpoints after the assembly and after each
// compaction trial, progress checkpoints inside the growth and inside a trial, resume from them
// bit for bit, and the compaction-trial cache shared by preparations (lab/compaction_trial_cache).
// The wing's own steps are its preparation hooks (lab/test_wing.hpp).
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "lab/friction_search.hpp"
#include "lab/specimen_plan.hpp"
#include "lab/stage_runner.hpp"
#include "lab/test_wing.hpp"

namespace grainlab {

class SpecimenPreparation {
 public:
  SpecimenPreparation(const ProtocolSpec& spec, TestWing& wing, StageRunner& runner, bool quiet);
  // Prepares the wing's model and lab state; returns the preparation report (summary.json).
  nlohmann::json run();
  std::vector<PreparationTrial> trials;

  // With a run directory, a checkpoint once the assembly is made (grown) and after each compaction
  // trial (checkpoint.hpp: preparation_checkpoint_path), and a progress checkpoint inside the
  // growth and inside a trial on the stages' schedule and on SIGINT/SIGTERM
  // (preparation_progress_path); `resume`: continue from them (the grown assembly is loaded, the
  // trials already done are taken from it, a stopped growth or trial goes on from its step, the
  // rest is computed), ending exactly as a preparation that never stopped. `checkpoint` is the
  // last one written ("" before the first).
  std::string run_directory;
  bool resume = false;
  // The compaction-trial cache's directory ("": none), shared with other preparations.
  std::string trial_cache;
  std::string checkpoint;

 private:
  struct Saved {  // what a preparation checkpoint holds besides the grown model
    std::uint64_t random_state = 0, growth_total = 0;
    std::vector<PreparationTrial> trials;
    std::size_t best_index = 0;
  };
  // A checkpoint inside the growth or inside a compaction trial: the model then, its lab state.
  struct Progress {
    bool growth = true;
    std::uint64_t random_state = 0, growth_steps_done = 0;
    std::size_t trial = 0;  // index of the trial, its friction, its phase and runtime
    double friction = 0.0;
    int phase = 0;
    StageState runtime;
    std::vector<char> lab_bytes;
    Simulation model;
  };
  bool load_checkpoint(Saved& saved);
  // The progress checkpoint of this run, if any; `grown`: whether the grown assembly's checkpoint
  // was loaded (then a growth progress is stale and ignored).
  std::optional<Progress> load_progress(bool grown);
  void write_progress_growth(std::uint64_t steps_done, std::uint64_t random_state);
  std::string write_progress_trial(std::size_t trial, double friction, int phase, const StageState& runtime);
  void write_progress(const std::vector<char>& block);
  void restore_lab_state(const std::vector<char>& bytes);
  std::vector<char> lab_state_bytes() const;
  void grow(std::uint64_t done, std::uint64_t random_state);
  std::optional<Progress> progress_;
  void write_checkpoint(const Simulation& grown, std::uint64_t random_state, std::uint64_t growth_total,
                        std::size_t best_index, const Simulation* new_best);
  void compaction_trial(const Simulation& grown, double friction, Simulation& out, PreparationTrial& trial);
  const ProtocolSpec& spec_;
  TestWing& wing_;
  StageRunner& runner_;
  Simulation& sim;
  bool quiet_;
};

}  // namespace grainlab
