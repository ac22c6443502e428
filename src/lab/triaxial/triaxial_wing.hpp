#pragma once
// The triaxial cylinder as a wing of the stage runner (lab/test_wing.hpp): rigid frictionless
// platens and lateral cylinder under servo or strain control (Allulakshmi et al. 2021), its
// stage laws applied through the cell drive, its measures and its series columns.
#include <cstdint>
#include <string>

#include "lab/series_columns.hpp"
#include "lab/test_wing.hpp"
#include "lab/protocol.hpp"
#include "lab/triaxial/triaxial_measures.hpp"

namespace grainlab {

// The triaxial state saved with the model (the "extra" block of a state file).
struct LabState {
  TriaxialCell cell;
  double reference_height = 0.0, reference_radius = 0.0;  // strain reference: start of the first stage
  double mean_diameter = 0.0, max_diameter = 0.0;          // m
  double density_scaling = 1.0;
  double grain_friction = 0.3;                            // test friction of the grains
  std::uint64_t random_state = 0;
};

// The cylinder's series.csv columns, in their order (lab/series_columns.hpp).
const SeriesColumns& triaxial_series_columns();

class TriaxialWing final : public TestWing {
 public:
  explicit TriaxialWing(const ProtocolSpec& spec) : spec_(spec) {}

  Simulation sim;
  LabState lab;
  TriaxialMeasures measure() const { return measure_triaxial(sim, lab.cell, lab.max_diameter); }
  StatePoint state_point(const TriaxialMeasures& m) const;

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

  // Preparation (triaxial_specimen.cpp).
  void refuse_unpreparable(const SpecimenPlan& plan) const override;
  std::string describe_plan(const SpecimenPlan& plan) const override;
  void begin_preparation(const SpecimenPlan& plan, nlohmann::json& report) override;
  void place_specimen(const SpecimenPlan& plan, Random& random) override;
  std::uint64_t growth_steps() const override;
  void grow(std::uint64_t step) override;
  void end_growth() override;
  std::pair<double, double> void_ratios() const override;
  std::string void_ratio_text(double chamber, double interior) const override;
  std::string finish_preparation(nlohmann::json& report, const PreparationEnd& end) override;

 private:
  const ProtocolSpec& spec_;
  TriaxialMeasures last_row_;  // the previous series row (increments of d2W and dq/dp')
};

}  // namespace grainlab
