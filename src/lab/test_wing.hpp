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
#include <cstdint>
#include <string>

#include <nlohmann/json.hpp>

#include "engine/simulation.hpp"
#include "io/binary_io.hpp"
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
};

}  // namespace grainlab
