// Stage laws, stop conditions and instability windows as plain functions, without a specimen
// (lab/stage_laws.hpp, lab/stop_conditions.hpp, lab/instability.hpp; the laws are those of
// docs/physics.md §4.3 and docs/protocol-reference.md).
//
// Tolerance: the targets are a few additions and multiplications of stresses of ~1e5 Pa, whose
// round-off is ~1e-11 Pa; kStressTolerance = 1e-9 Pa is a hundred times that. Modes, strings
// and counters are compared exactly.
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "lab/instability.hpp"
#include "lab/stage_laws.hpp"
#include "lab/stop_conditions.hpp"

using namespace grainlab;

namespace {

constexpr double kStressTolerance = 1e-9;  // Pa
constexpr double kRateTolerance = 1e-15;   // 1/s (rates are copied, not computed)

// Boundary stresses at the stage start: sigma_a = 300 kPa, sigma_r = 150 kPa, so p' = 200 kPa
// and q = 150 kPa.
constexpr double kAxial = 300e3, kLateral = 150e3;  // Pa
constexpr double kMean = 200e3, kDeviator = 150e3;  // Pa

StageSpec stage_of(StageType type) {
  StageSpec s;
  s.name = "test";
  s.type = type;
  s.axial_strain_rate = 5.0;        // 1/s
  s.radial_expansion_rate = 0.8;    // 1/s
  s.mean_stress_rate = 20e6;        // Pa/s
  return s;
}

void expect_stress(const DirectionDrive& d, double target) {
  EXPECT_EQ(d.mode, DriveMode::stress);
  EXPECT_NEAR(d.target_stress, target, kStressTolerance);
}

void expect_strain_rate(const DirectionDrive& d, double rate) {
  EXPECT_EQ(d.mode, DriveMode::strain_rate);
  EXPECT_NEAR(d.strain_rate, rate, kRateTolerance);
}

// The law at `stage_time` s with boundary stresses (axial, lateral), Pa.
AxisymmetricDrive drive_at(const StageSpec& s, const StageReferences& r, double axial, double lateral,
                           double stage_time) {
  BoundaryReading now;
  now.axial_stress = axial, now.lateral_stress = lateral, now.stage_time = stage_time;
  CycleState cycle;
  return stage_drive(s, r, cycle, now);
}

bool exhausted(const StageSpec& s, const StageReferences& r, double stage_time) {
  return !stage_law_stop(s, r, CycleState{}, stage_time).empty();
}

}  // namespace

TEST(StageLaws, ReferencesDefaultToTheStageStart) {
  const StageReferences r = stage_references(stage_of(StageType::csd), kAxial, kLateral);
  EXPECT_NEAR(r.mean_stress, kMean, kStressTolerance);       // (sigma_a + 2 sigma_r)/3
  EXPECT_NEAR(r.confining_stress, kLateral, kStressTolerance);
  EXPECT_NEAR(r.held_q, kDeviator, kStressTolerance);        // sigma_a - sigma_r
  EXPECT_NEAR(r.mean_target, kMean, kStressTolerance);
}

TEST(StageLaws, ExplicitKeysOverrideTheDefaultsButNotTheRampOrigin) {
  StageSpec s = stage_of(StageType::csd);
  s.mean_stress = 250e3;
  s.confining_stress = 100e3;
  s.held_q = 120e3;
  const StageReferences r = stage_references(s, kAxial, kLateral);
  EXPECT_NEAR(r.mean_stress, kMean, kStressTolerance);  // always p' at the start
  EXPECT_NEAR(r.confining_stress, 100e3, kStressTolerance);
  EXPECT_NEAR(r.held_q, 120e3, kStressTolerance);
  EXPECT_NEAR(r.mean_target, 250e3, kStressTolerance);
}

TEST(StageLaws, IsotropicServoesBothDirectionsToTheMeanTarget) {
  StageSpec s = stage_of(StageType::isotropic);
  s.mean_stress = 400e3;
  const StageReferences r = stage_references(s, kAxial, kLateral);
  const AxisymmetricDrive d = drive_at(s, r, kAxial, kLateral, 1e-3);
  expect_stress(d.axial, 400e3);
  expect_stress(d.lateral, 400e3);
}

TEST(StageLaws, DrainedImposesAxialStrainRateAndHoldsConfiningStress) {
  StageSpec s = stage_of(StageType::drained);
  const AxisymmetricDrive d = drive_at(s, stage_references(s, kAxial, kLateral), 350e3, 140e3, 1e-3);
  expect_strain_rate(d.axial, 5.0);
  expect_stress(d.lateral, kLateral);  // the start's sigma_r, not the current 140 kPa
  s.confining_stress = 100e3;
  expect_stress(drive_at(s, stage_references(s, kAxial, kLateral), kAxial, kLateral, 0).lateral, 100e3);
}

TEST(StageLaws, UndrainedKeepsTheVolume) {
  const StageSpec s = stage_of(StageType::undrained);
  const AxisymmetricDrive d = drive_at(s, stage_references(s, kAxial, kLateral), kAxial, kLateral, 1e-3);
  expect_strain_rate(d.axial, 5.0);
  EXPECT_EQ(d.lateral.mode, DriveMode::constant_volume);
}

TEST(StageLaws, ConstantMeanStressSetsLateralFromTheAxialStress) {
  const StageSpec s = stage_of(StageType::constant_p);
  const StageReferences r = stage_references(s, kAxial, kLateral);  // p' target 200 kPa
  // sigma_r = (3 p' - sigma_a)/2: (600 - 360)/2 = 120 kPa.
  AxisymmetricDrive d = drive_at(s, r, 360e3, 999e3, 1e-3);
  expect_strain_rate(d.axial, 5.0);
  expect_stress(d.lateral, 120e3);
  // sigma_a above 3 p': the target would be negative, it is 0.
  d = drive_at(s, r, 700e3, 0, 1e-3);
  expect_stress(d.lateral, 0.0);
}

TEST(StageLaws, CsdRadialStrainMovesTheCylinderOutAndHoldsQOnThePlatens) {
  StageSpec s = stage_of(StageType::csd);
  s.csd_mode = CsdMode::radial_strain;
  const StageReferences r = stage_references(s, kAxial, kLateral);  // held q = 150 kPa
  const AxisymmetricDrive d = drive_at(s, r, 290e3, 130e3, 2e-3);
  expect_strain_rate(d.lateral, -0.8);   // outward: negative compression strain rate
  expect_stress(d.axial, 130e3 + 150e3);  // sigma_a = sigma_r (now) + q
  EXPECT_FALSE(exhausted(s, r, 1.0));  // this mode never runs out
}

TEST(StageLaws, CsdMeanStressRampLowersPAtConstantQ) {
  StageSpec s = stage_of(StageType::csd);
  s.csd_mode = CsdMode::mean_stress_ramp;
  const StageReferences r = stage_references(s, kAxial, kLateral);  // p0 = 200 kPa, q = 150 kPa
  // t = 2 ms: p' = 200 - 20e6 * 2e-3 / 1e3 = 160 kPa; sigma_r = p' - q/3 = 110 kPa,
  // sigma_a = p' + 2q/3 = 260 kPa.
  AxisymmetricDrive d = drive_at(s, r, 1.0, 2.0, 2e-3);  // independent of the stresses now
  expect_stress(d.lateral, 110e3);
  expect_stress(d.axial, 260e3);
  EXPECT_NEAR(d.axial.target_stress - d.lateral.target_stress, kDeviator, kStressTolerance);
  // The confining target reaches zero at t* = (p0 - q/3)/rate = 150e3 / 20e6 = 7.5 ms.
  EXPECT_FALSE(exhausted(s, r, 7.4e-3));
  EXPECT_TRUE(exhausted(s, r, 7.6e-3));
  d = drive_at(s, r, 0, 0, 7.6e-3);  // p' = 48 kPa: sigma_r = -2 kPa -> 0, sigma_a = 148 kPa
  expect_stress(d.lateral, 0.0);
  expect_stress(d.axial, 148e3);
  d = drive_at(s, r, 0, 0, 20e-3);  // p' = -200 kPa: both targets 0, never negative
  expect_stress(d.lateral, 0.0);
  expect_stress(d.axial, 0.0);
}

TEST(StageLaws, OnlyTheCsdRampIsEverExhausted) {
  for (StageType t : {StageType::isotropic, StageType::drained, StageType::undrained, StageType::constant_p}) {
    const StageSpec s = stage_of(t);
    EXPECT_FALSE(exhausted(s, stage_references(s, kAxial, kLateral), 1e3)) << stage_type_name(t);
  }
}

// ---------------------------------------------------------------------------------------------
// Stop conditions over a boundary sample.

namespace {

// Counts the calls of the unbalanced-force function and returns `value`.
struct UnbalancedForce {
  double value = 0.0;
  int calls = 0;
  std::function<double()> function() {
    return [this] { ++calls; return value; };
  }
};

constexpr double kUnbalancedLimit = 0.01;

}  // namespace

TEST(StopConditions, EachConditionInItsOrderOfPrecedence) {
  // A CSD ramp stage with every condition set and every one met by the sample; removing the
  // reason found uncovers the next one in the order the runner checks them.
  StageSpec s = stage_of(StageType::csd);
  s.csd_mode = CsdMode::mean_stress_ramp;
  StageState state;
  state.references = stage_references(s, kAxial, kLateral);  // held q = 150 kPa
  state.onset.sustained.found = true;
  state.calm_checks = 100;
  StageSample sample;
  sample.deviator_stress = 100e3;      // >= q_at_least 90 kPa and < 0.8 * 150 kPa
  sample.mean_stress = 40e3;           // < 50 kPa
  sample.stage_axial_strain = 0.05;    // >= 0.04
  sample.stage_time = 8e-3;            // >= 5 ms, and past t* = 7.5 ms of the ramp
  sample.stage_steps = 1000;           // >= 500
  sample.stress_on_target = true;
  s.stop.q_at_least = 90e3;
  s.stop.q_below_fraction = 0.8;
  s.stop.axial_strain = 0.04;
  s.stop.mean_stress_below = 50e3;
  s.stop.time = 5e-3;
  s.stop.max_steps = 500;
  s.stop.instability = true;
  s.stop.equilibrium = true;
  UnbalancedForce unbalanced;  // 0 < limit
  auto reason = [&] { return stop_reason(s, state, sample, kUnbalancedLimit, unbalanced.function()); };

  EXPECT_EQ(reason(), "q reached 100.00 kPa");
  s.stop.q_at_least.reset();
  EXPECT_EQ(reason(), "q fell below 0.8 of the held 150.00 kPa");
  s.stop.q_below_fraction.reset();
  EXPECT_EQ(reason(), "axial strain reached");
  s.stop.axial_strain.reset();
  EXPECT_EQ(reason(), "p' fell below 50.00 kPa");
  s.stop.mean_stress_below.reset();
  EXPECT_EQ(reason(), "stage time reached");
  s.stop.time.reset();
  EXPECT_EQ(reason(), "step limit reached");
  s.stop.max_steps.reset();
  EXPECT_EQ(reason(), "confining stress target reached zero");  // the law, always on
  s.csd_mode = CsdMode::radial_strain;
  EXPECT_EQ(reason(), "instability (sustained negative W2^P)");
  s.stop.instability = false;
  EXPECT_EQ(unbalanced.calls, 0) << "the unbalanced force is computed only when equilibrium decides";
  EXPECT_EQ(reason(), "equilibrium");
  EXPECT_EQ(unbalanced.calls, 1);
  s.stop.equilibrium = false;
  EXPECT_EQ(reason(), "");
}

TEST(StopConditions, ThresholdsAreInclusiveForTargetsAndStrictForFalls) {
  StageSpec s = stage_of(StageType::drained);
  StageState state;
  state.references.held_q = 150e3;
  StageSample sample;
  UnbalancedForce unbalanced;
  auto reason = [&] { return stop_reason(s, state, sample, kUnbalancedLimit, unbalanced.function()); };
  s.stop.q_at_least = 80e3;
  sample.deviator_stress = 80e3;  // q >= target
  EXPECT_EQ(reason(), "q reached 80.00 kPa");
  sample.deviator_stress = 79.999e3;
  EXPECT_EQ(reason(), "");
  s.stop = {};
  s.stop.q_below_fraction = 0.8;
  sample.deviator_stress = 120e3;  // = 0.8 * 150 kPa: not below
  EXPECT_EQ(reason(), "");
  s.stop = {};
  s.stop.mean_stress_below = 50e3;
  sample.mean_stress = 50e3;  // not below
  EXPECT_EQ(reason(), "");
  s.stop = {};
  s.stop.time = 1e-3;
  sample.stage_time = 1e-3;
  EXPECT_EQ(reason(), "stage time reached");
  s.stop = {};
  s.stop.max_steps = 200;
  sample.stage_steps = 199;
  EXPECT_EQ(reason(), "");
  sample.stage_steps = 200;
  EXPECT_EQ(reason(), "step limit reached");
  s.stop = {};
  s.stop.instability = true;  // asked for, but no sustained onset yet
  EXPECT_EQ(reason(), "");
}

TEST(StopConditions, EquilibriumNeedsTenConsecutiveChecksOnTargetAndASmallUnbalancedForce) {
  StageSpec s = stage_of(StageType::isotropic);
  s.stop.equilibrium = true;
  StageState state;
  StageSample sample;
  UnbalancedForce unbalanced;
  unbalanced.value = 0.5 * kUnbalancedLimit;
  auto reason = [&] { return stop_reason(s, state, sample, kUnbalancedLimit, unbalanced.function()); };
  sample.stress_on_target = true;
  for (int check = 1; check <= 9; ++check) EXPECT_EQ(reason(), "") << check;
  EXPECT_EQ(state.calm_checks, 9);
  EXPECT_EQ(unbalanced.calls, 0);
  sample.stress_on_target = false;  // one check off target: the count starts again
  EXPECT_EQ(reason(), "");
  EXPECT_EQ(state.calm_checks, 0);
  sample.stress_on_target = true;
  for (int check = 1; check <= 9; ++check) EXPECT_EQ(reason(), "") << check;
  EXPECT_EQ(unbalanced.calls, 0);
  // The tenth: on target, so the unbalanced force decides; too large -> go on, asked again next time.
  unbalanced.value = 2 * kUnbalancedLimit;
  EXPECT_EQ(reason(), "");
  EXPECT_EQ(unbalanced.calls, 1);
  unbalanced.value = kUnbalancedLimit;  // not below the limit
  EXPECT_EQ(reason(), "");
  EXPECT_EQ(unbalanced.calls, 2);
  unbalanced.value = 0.5 * kUnbalancedLimit;
  EXPECT_EQ(reason(), "equilibrium");
  EXPECT_EQ(unbalanced.calls, 3);
  EXPECT_EQ(state.calm_checks, 12);
}

TEST(StopConditions, ProgressTowardsTheNearestMeasurableCondition) {
  constexpr double kFractionTolerance = 1e-15;  // a quotient of two numbers
  StageSpec s = stage_of(StageType::csd);
  StageState state;
  state.references.mean_stress = 200e3;
  state.start.q = 20e3;
  StageSample sample;
  EXPECT_EQ(stage_progress(s, state, sample), 0.0);  // no condition with a distance
  s.stop.axial_strain = 0.04;
  sample.stage_axial_strain = 0.01;
  EXPECT_NEAR(stage_progress(s, state, sample), 0.25, kFractionTolerance);
  s.stop.time = 1e-3;
  sample.stage_time = 0.5e-3;
  EXPECT_NEAR(stage_progress(s, state, sample), 0.5, kFractionTolerance);  // the largest fraction
  s.stop.max_steps = 1000;
  sample.stage_steps = 600;
  EXPECT_NEAR(stage_progress(s, state, sample), 0.6, kFractionTolerance);
  s.stop.q_at_least = 120e3;
  sample.deviator_stress = 90e3;  // (90 - 20)/(120 - 20) from the start's q
  EXPECT_NEAR(stage_progress(s, state, sample), 0.7, kFractionTolerance);
  s.stop.mean_stress_below = 100e3;
  sample.mean_stress = 120e3;  // (200 - 120)/(200 - 100)
  EXPECT_NEAR(stage_progress(s, state, sample), 0.8, kFractionTolerance);
  sample.stage_time = 5e-3;  // beyond: clamped to 1
  EXPECT_EQ(stage_progress(s, state, sample), 1.0);
  // A q target equal to the start's q gives 0/0: ignored, not NaN.
  StageSpec only_q = stage_of(StageType::drained);
  only_q.stop.q_at_least = 20e3;
  sample.deviator_stress = 20e3;
  EXPECT_EQ(stage_progress(only_q, state, sample), 0.0);
}

// ---------------------------------------------------------------------------------------------
// Instability onsets (lab/instability.hpp, docs/physics.md §6.2), on synthetic rows: p' falls by
// 0.5 kPa a row from 200 kPa; W2^P is +1 J a row (work scale 10 J) down to p' = 180 kPa, then
// -1 J. The criterion's windows (2 kPa) are four rows each.

namespace {

constexpr double kStep = 0.5e3;  // Pa of p' a row

std::vector<OnsetRow> csd_rows(double transition_p, double negative_w2, std::size_t rows = 80) {
  std::vector<OnsetRow> out;
  for (std::size_t k = 0; k < rows; ++k) {
    OnsetRow r;
    r.mean_stress = 200e3 - kStep * k;
    r.deviator_stress = 150e3;
    r.time = 1e-4 * k;
    r.axial_strain = 1e-7 * k;
    r.w2 = r.mean_stress >= transition_p ? 1.0 : negative_w2;
    r.w2_scale = 10.0;
    r.point.found = true, r.point.step = k, r.point.p = r.mean_stress, r.point.eta = 0.75;
    out.push_back(r);
  }
  return out;
}

OnsetTracker track(const std::vector<OnsetRow>& rows, OnsetCriterion c = {}) {
  OnsetTracker t{c};
  for (const OnsetRow& r : rows) t.add(r);
  return t;
}

}  // namespace

TEST(Instability, WindowsAreFallsOfPAndTheSustainedOnsetIsTheStartOfANegativeRun) {
  const OnsetTracker t = track(csd_rows(180e3, -1.0));
  ASSERT_TRUE(t.first_negative.found);
  ASSERT_TRUE(t.sustained.found);
  // The window from 180 to 178 kPa is the first negative one (rows 41-44 after the opening row
  // 40): both onsets at its end, row 44 (p' = 178 kPa); sustained once p' fell by 10 kPa from 180.
  EXPECT_EQ(t.first_negative.step, 44u);
  EXPECT_EQ(t.sustained.step, 44u);
  // One positive window inside the run breaks it: the sustained onset moves past it.
  std::vector<OnsetRow> broken = csd_rows(180e3, -1.0);
  for (std::size_t k = 49; k <= 52; ++k) broken[k].w2 = +1.0;  // the window 176 -> 174 kPa
  const OnsetTracker b = track(broken);
  EXPECT_EQ(b.first_negative.step, 44u);
  ASSERT_TRUE(b.sustained.found);
  EXPECT_EQ(b.sustained.step, 56u);  // the next run starts with the window 174 -> 172 kPa
}

TEST(Instability, NoOnsetAtRestNorBelowTheNoiseFloor) {
  // At rest: p' does not fall, no window closes, however negative W2^P is.
  std::vector<OnsetRow> rest = csd_rows(1e9, -1.0);
  for (OnsetRow& r : rest) r.mean_stress = 150e3 + (r.point.step % 2 ? 1.0 : -1.0);  // +-1 Pa of servo noise
  EXPECT_FALSE(track(rest).first_negative.found);
  // W2^P of -1e-15 J against a work scale of 10 J: below the floor (1e-3 of the scale).
  const OnsetTracker noise = track(csd_rows(180e3, -1e-15));
  EXPECT_FALSE(noise.first_negative.found);
  OnsetCriterion no_floor;
  no_floor.noise_floor = 0.0;
  EXPECT_TRUE(track(csd_rows(180e3, -1e-15), no_floor).sustained.found);  // the floor made the difference
}

TEST(Instability, TheOnsetConvergesToTheSignChangeAsTheWindowShrinks) {
  const std::vector<OnsetRow> rows = csd_rows(180.25e3, -1.0);  // the sign changes between two rows
  for (const double window : {4e3, 2e3, 1e3, 0.5e3}) {
    OnsetCriterion c;
    c.window = window;
    const OnsetTracker t = track(rows, c);
    ASSERT_TRUE(t.sustained.found) << window;
    // The end of the first negative window lies within one window (and one row) below 180.25 kPa.
    EXPECT_LE(180.25e3 - t.sustained.p, window + kStep) << window;
    EXPECT_GE(180.25e3 - t.sustained.p, 0.0) << window;
  }
}

TEST(Instability, TheReportHoldsTheConvergenceAndTheMacroscopicOnsets) {
  std::vector<OnsetRow> rows = csd_rows(180e3, -1.0);
  for (OnsetRow& r : rows) {
    if (r.mean_stress <= 185e3) r.deviator_stress = 149e3;   // q lost below 99.5 % of 150 kPa from 185 kPa on
    if (r.mean_stress <= 175e3) r.axial_strain = 1e-7 * 50 + 2e-6 * (r.point.step - 50.0);  // 20 x the rate
  }
  const nlohmann::json report = instability_report(rows, OnsetCriterion{}, 150e3);
  EXPECT_EQ(report.at("criterion").at("window_kPa").get<double>(), 2.0);
  EXPECT_EQ(report.at("sustained").at("step").get<int>(), 44);
  ASSERT_EQ(report.at("convergence").size(), 5u);
  EXPECT_EQ(report.at("convergence").at(2).at("window_kPa").get<double>(), 2.0);
  EXPECT_EQ(report.at("convergence").at(2).at("sustained"), report.at("sustained"));
  EXPECT_EQ(report.at("q_lost").at("step").get<int>(), 30);  // p' = 185 kPa, below until the end
  // The rate of each 2 kPa window against the first's: the window ending at row 52 (174 kPa) holds
  // two faster rows, (2 x 1e-7 + 2 x 2e-6) / (4 x 1e-7) = 10.5 x the first's.
  EXPECT_EQ(report.at("strain_rate_jump").at("step").get<int>(), 52);
  EXPECT_DOUBLE_EQ(report.at("sustained_eta_uncertainty").get<double>(), 0.0);  // eta is 0.75 at every row
  // Without a held q (a drained stage), no q lost.
  EXPECT_TRUE(instability_report(rows, OnsetCriterion{}, 0.0).at("q_lost").is_null());
}
