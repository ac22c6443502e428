#pragma once
// The deformable periodic cell as a wing of the stage runner (lab/test_wing.hpp): an element
// test without walls (YADE PeriTriaxController, LAMMPS fix deform), each axis driven by a stress
// target or a strain rate through the cell's velocity gradient (lab/periodic/cell_drive), the
// contact stress over the cell volume as the measured stress (docs/physics.md §13).
#include <cstdint>
#include <string>

#include "lab/periodic/cell_measures.hpp"
#include "lab/series_columns.hpp"
#include "lab/test_wing.hpp"
#include "lab/protocol.hpp"

namespace grainlab {

// The cell's lab state, saved with the model (the "extra" block of a state file).
struct CellLabState {
  Vec3 reference_length{0, 0, 0};              // m, strain reference: the cell at the start of the first stage
  double mean_diameter = 0.0, max_diameter = 0.0;  // m
  double density_scaling = 1.0;
  double grain_friction = 0.3;                  // test friction of the grains
  std::uint64_t random_state = 0;
};

// The periodic cell's series.csv columns, in their order (lab/series_columns.hpp).
const SeriesColumns& cell_series_columns();

class PeriodicCellWing final : public TestWing {
 public:
  explicit PeriodicCellWing(const ProtocolSpec& spec) : spec_(spec) {}

  Simulation sim;
  CellLabState lab;
  CellMeasures measure() const { return measure_cell(sim); }
  StatePoint state_point(const CellMeasures& m) const;

  Simulation& model() override { return sim; }
  void begin_stage(const StageSpec& stage, StageState& state) override;
  void drive(const StageSpec& stage, StageState& state, const StageControl& control) override;
  StageSample sample(const StageSpec& stage, const StageState& state, const StageControl& control) override;
  std::string series_header() const override;
  SeriesRecord series_row(const StageSpec* stage, std::size_t stage_index, StageState* state,
                          const WorkWindow& window) override;
  StatePoint state_point() override { return state_point(measure()); }
  nlohmann::json stage_end_summary() override;
  std::string describe_state() override;
  nlohmann::json manifest_fields() override;
  void write_lab_state(BinaryWriter& out) const override;
  void read_lab_state(BinaryReader& in) override;
  void write_series_state(BinaryWriter& out) const override;
  void read_series_state(BinaryReader& in) override;
  double density_scaling() const override { return lab.density_scaling; }

  // Preparation (cell_specimen.cpp).
  void refuse_unpreparable(const SpecimenPlan& plan) const override;
  std::string describe_plan(const SpecimenPlan& plan) const override;
  void begin_preparation(const SpecimenPlan& plan, nlohmann::json& report) override;
  void place_specimen(const SpecimenPlan& plan, Random& random) override;
  std::pair<double, double> void_ratios() const override;
  std::string void_ratio_text(double chamber, double interior) const override;
  std::string finish_preparation(nlohmann::json& report, const PreparationEnd& end) override;

 private:
  const ProtocolSpec& spec_;
  CellMeasures last_row_;  // the previous series row (increments of d2W and dq/dp')
};

}  // namespace grainlab
