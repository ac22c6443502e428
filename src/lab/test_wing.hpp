#pragma once
// The interface between the stage runner (what every element test shares: the step loop,
// stop conditions, series rows on schedule, instability windows, checkpoints, progress,
// summaries) and a wing: one kind of test, its boundary, measures and preparation
// (lab/triaxial/ is the first). The runner calls it a few times per step at most, so a
// virtual call costs nothing here; the hot loops stay in the engine.
//
// A step of a stage, as the runner drives it:
//   wing.drive(stage, state, control)      boundary reading -> motion for the stage law
//   model().advance()                      one DEM step
//   every output_every: wing.series_row()  one series row (the runner adds W2^P's window)
//   every check_every:  wing.sample()      boundary p', q, strain -> stop conditions
//
// A preparation, as lab/preparation.hpp drives it for every wing (the friction search, its
// checkpoints and resume, the compaction-trial cache):
//   wing.begin_preparation(plan, report)   the refusals, the lab state's sizes, the report's
//   wing.place_specimen(plan, random)      the frictionless assembly: model and lab state
//   wing.grow(k) for k < growth_steps()    what the assembly needs before compaction (none: 0)
//   per compaction trial: wing.void_ratios()
//   wing.finish_preparation(report, end)   strain references, the report's measured keys
#include <cstdint>
#include <string>
#include <utility>

#include <nlohmann/json.hpp>

#include "engine/simulation.hpp"
#include "io/binary_io.hpp"
#include "lab/specimen_plan.hpp"
#include "lab/stage.hpp"
#include "lab/stop_conditions.hpp"
#include "measure/second_order_work.hpp"

namespace grainlab {

// A series row as the wing wrote it, and what the runner needs of it.
struct SeriesRecord {
  std::string csv;             // the row, columns as in series_header()
  StatePoint point;            // the specimen's state at the row (instability onsets)
  double inertial_number = 0;  // I = eps_dot d sqrt(rho / p') (MiDi 2004)
  // The boundary's p' and q (the control stresses: walls, or the cell's contact stress), Pa,
  // and the stage's axial strain: what the onset criteria measure windows by (lab/instability.hpp).
  double boundary_mean_stress = 0, boundary_deviator_stress = 0, stage_axial_strain = 0;
};

// What the preparation hands the wing at its end: the steps its growth took, the random state.
struct PreparationEnd {
  std::uint64_t growth_steps = 0, random_state = 0;
};

// The second-order work over the window that ends at a row (none for the first row).
struct WorkWindow {
  bool valid = false;       // false for the first row: no window yet
  SecondOrderWork work;
  std::uint64_t steps = 0;
};

class TestWing {
 public:
  virtual ~TestWing() = default;
  virtual Simulation& model() = 0;

  // A fresh stage: fills the stage's references and start values from the state now.
  virtual void begin_stage(const StageSpec& stage, StageState& state) = 0;
  // Before each step: reads the boundary (lab/boundary_reading.hpp) and sets the motion the
  // stage law asks for (lab/stage_laws.hpp stage_drive, which advances the law's own state).
  virtual void drive(const StageSpec& stage, StageState& state, const StageControl& control) = 0;
  // The boundary now, for stop conditions and progress (cheap: no contact sums).
  virtual StageSample sample(const StageSpec& stage, const StageState& state, const StageControl& control) = 0;

  // Series: the header, and one row. `stage` is nullptr for the row before the first stage.
  virtual std::string series_header() const = 0;
  virtual SeriesRecord series_row(const StageSpec* stage, std::size_t stage_index, StageState* state,
                                  const WorkWindow& window) = 0;
  // The specimen's state (contact stresses), for stage starts.
  virtual StatePoint state_point() = 0;
  // The "end" block of a stage summary, and a one-line description for the console.
  virtual nlohmann::json stage_end_summary() = 0;
  virtual std::string describe_state() = 0;
  // Fields of manifest.json that belong to this kind of test.
  virtual nlohmann::json manifest_fields() = 0;

  // The wing's own state, saved in every state file (the "extra" block): what a protocol
  // starting from that state needs (boundary indices, strain references, sizes).
  virtual void write_lab_state(BinaryWriter& out) const = 0;
  virtual void read_lab_state(BinaryReader& in) = 0;
  // What the next series row needs of earlier rows (increments), saved in checkpoints.
  virtual void write_series_state(BinaryWriter& out) const = 0;
  virtual void read_series_state(BinaryReader& in) = 0;
  // The density scaling the specimen was prepared with (its lab state): what a [start]
  // protocol's simulation.density_scaling must agree with.
  virtual double density_scaling() const = 0;

  // Preparation (the sequence above).
  // Refuses (ConfigError, naming the key) a specimen this boundary cannot hold: what the
  // preparation and `grainlab check` both apply, before any work.
  virtual void refuse_unpreparable(const SpecimenPlan& plan) const = 0;
  // The specimen `grainlab check` reports (one line: its size, the limits it was checked against).
  virtual std::string describe_plan(const SpecimenPlan& plan) const = 0;
  // The refusals, the lab state's sizes and the report's keys of sizes (particles, D/d_max or
  // the cell's edge): also on resume, before the checkpoint's lab state is loaded.
  virtual void begin_preparation(const SpecimenPlan& plan, nlohmann::json& report) = 0;
  // The frictionless assembly of the plan's particles in the model, with its lab state.
  virtual void place_specimen(const SpecimenPlan& plan, Random& random) = 0;
  // Steps of growth before compaction (the cylinder's affine compression of its cloud), one of them.
  virtual std::uint64_t growth_steps() const { return 0; }
  virtual void grow(std::uint64_t /*step*/) {}
  virtual void end_growth() {}
  // The void ratios of the model now: {chamber, interior} (equal where there is no wall layer),
  // and how the console names them.
  virtual std::pair<double, double> void_ratios() const = 0;
  virtual std::string void_ratio_text(double chamber, double interior) const = 0;
  // The prepared specimen (the model holds the chosen trial's end state): strain references and
  // the lab state's random state set, the report's measured keys written (but the void ratios:
  // the preparation writes those); returns the console's description of it.
  virtual std::string finish_preparation(nlohmann::json& report, const PreparationEnd& end) = 0;
};

}  // namespace grainlab
