// The triaxial lab on a small specimen (400 spheres, D/d_max ~ 5 with the override):
// isotropic consolidation, drained shearing, CSD, branching and resuming from saved states.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <fmt/format.h>

#include "io/state_file.hpp"
#include "io/toml_reader.hpp"
#include "lab/preparation.hpp"
#include "lab/triaxial/triaxial_wing.hpp"
#include "lab/protocol.hpp"
#include "lab/run/protocol_run.hpp"
#include "measure/anisotropy.hpp"
#include "measure/second_order_work.hpp"
#include "support/files.hpp"
#include "support/tiny_specimen.hpp"

using namespace grainlab;

namespace {

std::string temp_dir() { return grainlab::test::temp_folder("grainlab-lab-tests"); }
std::string write(const std::string& name, const std::string& text) {
  return grainlab::test::write_file(temp_dir(), name, text);
}

const std::string kSpecimen = grainlab::test::tiny_specimen(3);

// The drained shearing stage most tests start with (the stop conditions follow it).
const std::string kDrainedShear = "\n[[stages]]\nname = \"shear\"\ntype = \"drained\"\naxial_strain_rate = 5.0";

// Prepared once for the whole suite: the consolidated state every test branches from.
class TriaxialLab : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    const std::string file = write("prepare.toml", kSpecimen);
    TriaxialTest test(load_protocol(file), temp_dir() + "/prepared");
    test.quiet = true;
    test.overwrite = true;  // the folder of an earlier test run
    test.run();
    consolidated_ = new std::string(temp_dir() + "/prepared/consolidated.state");
    prepared_ = new TriaxialTest(load_protocol(file), temp_dir() + "/unused");
    prepared_->load_start_state(*consolidated_);
  }
  static void TearDownTestSuite() {
    delete prepared_;
    delete consolidated_;
  }
  // A protocol that starts from the consolidated state.
  static TriaxialTest branch(const std::string& name, const std::string& stages) {
    const std::string file = write(name + ".toml", "[start]\nstate = \"" + *consolidated_ + "\"\n" + stages);
    TriaxialTest t(load_protocol(file), temp_dir() + "/" + name);
    t.quiet = true;
    t.overwrite = true;
    return t;
  }
  static std::string* consolidated_;
  static TriaxialTest* prepared_;
};
std::string* TriaxialLab::consolidated_ = nullptr;
TriaxialTest* TriaxialLab::prepared_ = nullptr;

std::vector<std::map<std::string, double>> read_series(const std::string& path) {
  std::ifstream in(path);
  std::string line;
  std::getline(in, line);
  std::vector<std::string> header;
  for (std::size_t a = 0, b; a <= line.size(); a = b + 1) {
    b = line.find(',', a);
    if (b == std::string::npos) b = line.size();
    header.push_back(line.substr(a, b - a));
  }
  std::vector<std::map<std::string, double>> rows;
  while (std::getline(in, line)) {
    std::map<std::string, double> row;
    std::size_t col = 0;
    for (std::size_t a = 0, b; a <= line.size() && col < header.size(); a = b + 1, ++col) {
      b = line.find(',', a);
      if (b == std::string::npos) b = line.size();
      row[header[col]] = std::atof(line.substr(a, b - a).c_str());
    }
    rows.push_back(row);
  }
  return rows;
}

// q on the walls at the end of stage k, Pa (from its summary).
double q_walls_end(const TriaxialTest& t, std::size_t k) { return t.stage_results()[k].end.at("q_walls_kPa").get<double>() * 1e3; }

void expect_same_state(const Simulation& a, const Simulation& b) {
  ASSERT_EQ(a.particles.size(), b.particles.size());
  EXPECT_EQ(a.step, b.step);
  EXPECT_EQ(a.time, b.time);
  for (std::size_t i = 0; i < a.particles.size(); ++i) {
    ASSERT_EQ(a.particles.position[i], b.particles.position[i]) << i;
    ASSERT_EQ(a.particles.velocity[i], b.particles.velocity[i]) << i;
    ASSERT_EQ(a.particles.angular_velocity[i], b.particles.angular_velocity[i]) << i;
    ASSERT_EQ(a.particles.force[i], b.particles.force[i]) << i;
  }
  for (std::size_t w = 0; w < a.walls.size(); ++w) {
    EXPECT_EQ(a.walls[w].point, b.walls[w].point);
    EXPECT_EQ(a.walls[w].radius, b.walls[w].radius);
    EXPECT_EQ(a.walls[w].force, b.walls[w].force);
  }
}

}  // namespace

TEST_F(TriaxialLab, IsotropicConsolidationHoldsTargetAndContactStressMatchesWalls) {
  const TriaxialMeasures m = prepared_->wing_as<TriaxialWing>("measure").measure();
  const double p0 = 200e3;
  std::printf("  walls: top %.2f bottom %.2f radial %.2f kPa; p from contacts %.2f kPa (particle-particle only), "
              "%.2f kPa (with wall contacts); e = %.4f chamber, %.4f interior\n",
              m.axial_stress_top / 1e3, m.axial_stress_bottom / 1e3, m.walls.radial / 1e3, m.contacts.mean / 1e3,
              m.all_contacts.mean / 1e3, m.void_ratio_chamber, m.void_ratio_interior);
  // p'0 held within 1 % on every wall.
  EXPECT_NEAR(m.axial_stress_top / p0, 1.0, 0.01);
  EXPECT_NEAR(m.axial_stress_bottom / p0, 1.0, 0.01);
  EXPECT_NEAR(m.walls.radial / p0, 1.0, 0.01);
  // At equilibrium the contact stress including the wall contacts equals the boundary stress
  // (docs/physics.md §5.1 identity) within 3 %, component by component.
  EXPECT_NEAR(m.all_contacts.axial / m.walls.axial, 1.0, 0.03);
  EXPECT_NEAR(m.all_contacts.radial / m.walls.radial, 1.0, 0.03);
  // The paper's particle–particle-only stress is lower by the wall boundary layer (about one
  // particle radius over the specimen radius and half-height): less than 20 % here (D/d_max ~ 5).
  EXPECT_LT(m.contacts.mean, m.walls.mean);
  EXPECT_GT(m.contacts.mean / m.walls.mean, 0.8);
}

TEST_F(TriaxialLab, VerletSkinFactorSetsTheSkinOfATestFromAState) {
  // Without the key the skin adapts between 0.01 and 0.1 of the smallest diameter
  // (lab/run_settings.hpp); the state holds the largest.
  const auto& radius = prepared_->sim().particles.radius;
  const double d_min = 2 * *std::min_element(radius.begin(), radius.end());
  EXPECT_DOUBLE_EQ(prepared_->sim().settings.skin, 0.1 * d_min);
  EXPECT_DOUBLE_EQ(prepared_->sim().settings.min_skin, 0.01 * d_min);
  // A test from that state adapts too without the key, and takes a fixed skin with it; the list is
  // then rebuilt at once (the next step builds it again from the new skin).
  const std::string stage = "[[stages]]\nname = \"hold\"\ntype = \"isotropic\"\np_kPa = 200.0\n[stages.stop]\nmax_steps = 10\n";
  TriaxialTest same = branch("skin-same", stage);
  same.load_start_state(*consolidated_);
  EXPECT_DOUBLE_EQ(same.sim().settings.skin, 0.1 * d_min);
  EXPECT_DOUBLE_EQ(same.sim().settings.min_skin, 0.01 * d_min);
  TriaxialTest larger = branch("skin-larger", "[simulation]\nverlet_skin_factor = 0.2\n" + stage);
  larger.load_start_state(*consolidated_);
  EXPECT_DOUBLE_EQ(larger.sim().settings.skin, 0.2 * d_min);
  EXPECT_EQ(larger.sim().settings.min_skin, 0.0);
  const std::uint64_t builds = larger.sim().neighbors.build_count;
  larger.sim().advance();
  EXPECT_EQ(larger.sim().neighbors.build_count, builds + 1);
  EXPECT_DOUBLE_EQ(larger.sim().neighbors.skin, 0.2 * d_min);
  // More pairs within the larger skin, the same touching ones.
  same.sim().advance();
  EXPECT_LE(same.sim().neighbors.skin, 0.1 * d_min);
  EXPECT_GT(larger.sim().neighbors.pair_count(), same.sim().neighbors.pair_count());
  EXPECT_EQ(larger.sim().contact_count(), same.sim().contact_count());
}

TEST_F(TriaxialLab, DrainedCompressionHoldsConfiningStressAndReachesQ) {
  TriaxialTest t = branch("drained", kDrainedShear + R"(
[stages.stop]
q_kPa = 80.0
[output]
every = 100
)");
  t.run();
  const auto rows = read_series(temp_dir() + "/drained/series.csv");
  ASSERT_GT(rows.size(), 5u);
  double worst = 0.0;
  for (const auto& r : rows) worst = std::max(worst, std::abs(r.at("sigma_radial_kPa") / 200.0 - 1.0));
  std::printf("  drained: %zu rows, max |sigma_3/200 kPa - 1| = %.4f, end q = %.2f kPa\n", rows.size(), worst,
              q_walls_end(t, 0) / 1e3);
  EXPECT_LT(worst, 0.01);  // sigma_3 held within 1 %
  EXPECT_GE(q_walls_end(t, 0), 80e3);
  EXPECT_LT(q_walls_end(t, 0), 84e3);
  EXPECT_GT(rows.back().at("axial_strain"), 0.0);
}

TEST_F(TriaxialLab, CsdHoldsQWhilePDecreasesInBothModes) {
  for (const char* mode : {"radial_strain", "mean_stress_ramp"}) {
    const std::string law = std::string(mode) == "radial_strain" ? "radial_expansion_rate = 1.0"
                                                                  : "mean_stress_rate_kPa_s = 20000.0";
    TriaxialTest t = branch(std::string("csd-") + mode, kDrainedShear + R"(
[stages.stop]
q_kPa = 50.0

[[stages]]
name = "csd"
type = "csd"
csd_mode = ")" + std::string(mode) + "\"\n" + law + R"(
[stages.stop]
p_kPa_below = 170.0
q_below_fraction = 0.9
max_steps = 60000
[output]
every = 200
)");
    t.run();
    const double held = t.stage_results()[1].held_q;
    const auto rows = read_series(temp_dir() + "/csd-" + mode + "/series.csv");
    // The first row after the switch carries the handover: the platens stop following the
    // drained stage's strain rate and the grains behind them run on, so the proportional servo
    // (closing a fraction alpha of its error per step) lags by about v dt K / alpha. That lag
    // grows with the time step: measured 0.9-1.0 % at time_step_factor 0.25 and 2.0-2.2 % at
    // 0.5 (docs/performance.md, "The time step"). Every later row is the held state.
    double handover = -1.0, worst = 0.0, p_first = 0.0, p_last = 0.0;
    for (const auto& r : rows) {
      if (r.at("stage_index") != 2) continue;
      const double error = std::abs(r.at("q_walls_kPa") * 1e3 / held - 1.0);
      if (handover < 0.0) {
        handover = error;
        p_first = r.at("p_walls_kPa");
        continue;
      }
      p_last = r.at("p_walls_kPa");
      worst = std::max(worst, error);
    }
    std::printf("  csd %s: held q %.2f kPa, |q/q_held - 1| = %.4f at the handover, max %.4f after it, p' %.1f -> %.1f kPa, stop: %s\n",
                mode, held / 1e3, handover, worst, p_first, p_last, t.stage_results()[1].stop_reason.c_str());
    EXPECT_GE(handover, 0.0);           // the stage wrote rows
    EXPECT_LT(handover, 0.03);          // the handover lag: within 3 % at factor 0.5 ...
    EXPECT_LT(worst, 0.006);            // ... then q held within 0.6 % ...
    EXPECT_LT(p_last, p_first - 20.0);  // ... while p' falls
  }
}

TEST_F(TriaxialLab, BranchesFromOneSavedStateStartIdenticalAndResumeIsBitIdentical) {
  const std::string stages = kDrainedShear + R"(
save_state = "at-q.state"
[stages.stop]
q_kPa = 40.0

[[stages]]
name = "csd"
type = "csd"
csd_mode = "mean_stress_ramp"
mean_stress_rate_kPa_s = 20000.0
[stages.stop]
max_steps = 3000
)";
  // Three branches loaded from the same consolidated state are bit-identical at the branch point.
  TriaxialTest a = branch("branch-a", stages), b = branch("branch-b", stages), c = branch("branch-c", stages);
  a.load_start_state(*consolidated_);
  b.load_start_state(*consolidated_);
  c.load_start_state(*consolidated_);
  expect_same_state(a.sim(), b.sim());
  expect_same_state(a.sim(), c.sim());
  expect_same_state(a.sim(), prepared_->sim());

  // Uninterrupted: drained then CSD. Interrupted: the same run stopped after the drained stage
  // (its saved state), then continued by a protocol that starts from that state.
  TriaxialTest whole = branch("whole", stages);
  whole.run();
  TriaxialTest rest = branch("rest", R"(
[[stages]]
name = "csd"
type = "csd"
csd_mode = "mean_stress_ramp"
mean_stress_rate_kPa_s = 20000.0
[stages.stop]
max_steps = 3000
)");
  rest.load_start_state(temp_dir() + "/whole/at-q.state");
  const StageSpec csd = load_protocol(temp_dir() + "/rest.toml").stages[0];
  // Held q defaults to q at the stage start: the same in both runs, as the states are identical.
  rest.run_stage(csd, 2);
  expect_same_state(whole.sim(), rest.sim());
}

TEST(TriaxialProtocolValidation, BadProtocolsAreRejectedWithFileKeyAndReason) {
  struct Case {
    const char* name;
    std::string text;
    std::string key, reason;
  };
  const std::string spec = kSpecimen;
  auto with_stage = [&](const std::string& stage) { return spec + "\n[[stages]]\n" + stage; };
  const std::vector<Case> cases = {
      {"stage-type", with_stage("type = \"triaxial\"\n[stages.stop]\ntime_s = 1.0\n"), "stages[0].type", "unknown value \"triaxial\""},
      {"no-stop", with_stage("type = \"drained\"\naxial_strain_rate = 1.0\n"), "stages[0].stop", "stop condition"},
      {"impossible-stop", with_stage("type = \"isotropic\"\np_kPa = 100.0\n[stages.stop]\nq_kPa = 50.0\n"),
       "stages[0].stop.q_kPa", "cannot be met"},
      {"impossible-stop-2", with_stage("type = \"drained\"\naxial_strain_rate = 1.0\n[stages.stop]\nq_below_fraction = 0.9\n"),
       "stages[0].stop.q_below_fraction", "cannot be met"},
      {"target-stress", with_stage("type = \"isotropic\"\np_kPa = -100.0\n[stages.stop]\nequilibrium = true\n"),
       "stages[0].p_kPa", "must be > 0"},
      {"p0", "[specimen]\nparticles = 400\np0_kPa = 0.0\n", "specimen.p0_kPa", "must be > 0"},
      {"psd-monotone", "[specimen]\nparticles = 400\np0_kPa = 200.0\ngrading_diameter_mm = [0.1, 0.2, 0.3]\n"
                       "grading_passing_percent = [0.0, 60.0, 50.0]\n", "specimen.grading_passing_percent", "must not decrease"},
      {"psd-end", "[specimen]\nparticles = 400\np0_kPa = 200.0\ngrading_diameter_mm = [0.1, 0.3]\n"
                  "grading_passing_percent = [0.0, 90.0]\n", "specimen.grading_passing_percent", "must end at 100"},
      {"unknown-key", spec + "frobnicate = 1\n", "specimen.frobnicate", "unknown key"},
      // Integers out of range are refused, not truncated to 32 bits (4294967298 -> 2).
      {"max-trials", spec + "max_trials = 4294967298\n", "specimen.max_trials", "must be an integer in [2, 1000]"},
      {"threads", spec + "[simulation]\nthreads = 4294967297\n", "simulation.threads", "must be an integer in [0, 4096]"},
      {"skin", spec + "[simulation]\nverlet_skin_factor = 1.5\n", "simulation.verlet_skin_factor", "must be in (0, 1]"},
      {"checkpoints-kept", spec + "[output]\ncheckpoints_kept = 4294967296\n", "output.checkpoints_kept",
       "must be an integer in [1, 1000000]"},
      // A stress whose value in Pa (and every force derived from it) overflows.
      {"p0-huge", "[specimen]\nparticles = 400\np0_kPa = 1e307\n", "specimen.p0_kPa", "is out of range"},
      {"stage-stress-huge", with_stage("type = \"isotropic\"\np_kPa = 1e20\n[stages.stop]\nequilibrium = true\n"),
       "stages[0].p_kPa", "below the grain's shear modulus"},
      // Stage names go into series.csv: no comma, quote or newline.
      {"stage-name-comma", with_stage("name = \"shear,1\"\ntype = \"drained\"\naxial_strain_rate = 1.0\n"
                                      "[stages.stop]\nmax_steps = 10\n"),
       "stages[0].name", "may use only letters, digits"},
      {"stage-name-quote", with_stage("name = 'a\"b'\ntype = \"drained\"\naxial_strain_rate = 1.0\n"
                                      "[stages.stop]\nmax_steps = 10\n"),
       "stages[0].name", "may use only letters, digits"},
      {"stage-name-newline", with_stage("name = \"a\\nb\"\ntype = \"drained\"\naxial_strain_rate = 1.0\n"
                                        "[stages.stop]\nmax_steps = 10\n"),
       "stages[0].name", "may use only letters, digits"},
      // save_state: a plain *.state file name in the run directory that nothing else uses.
      {"save-series", with_stage("type = \"drained\"\naxial_strain_rate = 1.0\nsave_state = \"series.csv\"\n"
                                 "[stages.stop]\nmax_steps = 10\n"),
       "stages[0].save_state", "clashes with the run's own series.csv"},
      {"save-protocol", with_stage("type = \"drained\"\naxial_strain_rate = 1.0\nsave_state = \"protocol.toml\"\n"
                                   "[stages.stop]\nmax_steps = 10\n"),
       "stages[0].save_state", "clashes with the run's own protocol.toml"},
      {"save-consolidated", with_stage("type = \"drained\"\naxial_strain_rate = 1.0\n"
                                       "save_state = \"consolidated.state\"\n[stages.stop]\nmax_steps = 10\n"),
       "stages[0].save_state", "clashes with the run's own consolidated.state"},
      {"save-parent", with_stage("type = \"drained\"\naxial_strain_rate = 1.0\nsave_state = \"../x.state\"\n"
                                 "[stages.stop]\nmax_steps = 10\n"),
       "stages[0].save_state", "must be a plain file name"},
      {"save-subdir", with_stage("type = \"drained\"\naxial_strain_rate = 1.0\nsave_state = \"nosuchdir/q.state\"\n"
                                 "[stages.stop]\nmax_steps = 10\n"),
       "stages[0].save_state", "must be a plain file name"},
      {"save-empty", with_stage("type = \"drained\"\naxial_strain_rate = 1.0\nsave_state = \"\"\n"
                                "[stages.stop]\nmax_steps = 10\n"),
       "stages[0].save_state", "must not be empty"},
      {"save-suffix", with_stage("type = \"drained\"\naxial_strain_rate = 1.0\nsave_state = \"q.bin\"\n"
                                 "[stages.stop]\nmax_steps = 10\n"),
       "stages[0].save_state", "must end in \".state\""},
      {"save-twice", with_stage("type = \"drained\"\naxial_strain_rate = 1.0\nsave_state = \"q.state\"\n"
                                "[stages.stop]\nmax_steps = 10\n[[stages]]\ntype = \"drained\"\n"
                                "axial_strain_rate = 1.0\nsave_state = \"q.state\"\n[stages.stop]\nmax_steps = 10\n"),
       "stages[1].save_state", "is also the save_state of stage 1"},
  };
  for (const Case& c : cases) {
    const std::string path = write(std::string("bad-") + c.name + ".toml", c.text);
    std::string message;
    try {
      load_protocol(path);
    } catch (const ConfigError& e) {
      message = e.what();
    }
    EXPECT_NE(message.find(path), std::string::npos) << c.name << ": " << message;
    EXPECT_NE(message.find("'" + c.key + "'"), std::string::npos) << c.name << ": " << message;
    EXPECT_NE(message.find(c.reason), std::string::npos) << c.name << ": " << message;
  }
}

TEST(TriaxialProtocolValidation, SpecimenSizeIsEstimatedBeforeDrawingAndAbsurdSizesAreRefused) {
  // The estimate from the volume and the grading's mean particle volume is within 3 % of the
  // count the preparation draws, for the default (Toyoura-like) grading and a uniform one.
  for (const char* grading : {"", "grading_diameter_mm = [0.15, 0.30]\ngrading_passing_percent = [0.0, 100.0]\n"}) {
    const std::string file = write("size-estimate.toml", std::string("[specimen]\ndiameter_mm = 2.5\n") + grading +
                                                             "p0_kPa = 200.0\ntarget_void_ratio = 0.56\n");
    const ProtocolSpec spec = load_protocol(file);
    Random random{spec.specimen->seed};
    const double drawn = static_cast<double>(plan_specimen(spec, random).diameters.size());
    const SpecimenSizeEstimate e = estimate_specimen_size(spec);
    std::printf("  D = 2.5 mm%s: estimated %.0f particles, drawn %.0f\n", *grading ? " (uniform 0.15-0.30 mm)" : "",
                e.particles, drawn);
    EXPECT_NEAR(e.particles / drawn, 1.0, 0.03);
  }
  // diameter_mm = 1e6: about 1e20 particles; refused with the numbers before any is drawn.
  const std::string huge = write("size-huge.toml", "[specimen]\ndiameter_mm = 1e6\np0_kPa = 200.0\n");
  const ProtocolSpec spec = load_protocol(huge);
  Random random{1};
  try {
    plan_specimen(spec, random);
    ADD_FAILURE() << "not refused";
  } catch (const ConfigError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find(huge + ": key 'specimen.diameter_mm'"), std::string::npos) << m;
    EXPECT_NE(m.find("more than the limit of 5e+07 particles"), std::string::npos) << m;
    EXPECT_NE(m.find("GB of memory"), std::string::npos) << m;
  }
}

TEST(TriaxialProtocolValidation, DiameterRatioBelowTenAndUnreachableVoidRatioAreRefused) {
  // 400 spheres of 0.15–0.30 mm make a specimen only ~5 d_max wide: refused without the override.
  const std::string small = write("small-ratio.toml", "[specimen]\nparticles = 400\ngrading_diameter_mm = [0.15, 0.30]\n"
                                                      "grading_passing_percent = [0.0, 100.0]\np0_kPa = 200.0\n");
  TriaxialTest t(load_protocol(small), temp_dir() + "/small-ratio");
  t.quiet = true;
  t.overwrite = true;
  try {
    t.run();
    ADD_FAILURE() << "not refused";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("specimen.particles"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("D/d_max >= 10"), std::string::npos) << e.what();
  }
  // e0 = 0.30 is denser than any random sphere packing: the search says so after its first trial.
  std::string text = kSpecimen;
  text.replace(text.find("compaction_friction = 0.1"), 25, "target_void_ratio = 0.30");
  TriaxialTest u(load_protocol(write("dense.toml", text)), temp_dir() + "/dense");
  u.quiet = true;
  u.overwrite = true;
  try {
    u.run();
    ADD_FAILURE() << "not refused";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("not reachable"), std::string::npos) << e.what();
    EXPECT_EQ(u.trials().size(), 1u);
  }
}

TEST_F(TriaxialLab, SecondOrderWorkIdentityAndStressForceFabricOnShearedSpecimen) {
  TriaxialTest t = branch("identity", kDrainedShear + R"(
[stages.stop]
q_kPa = 120.0
)");
  t.load_start_state(*consolidated_);
  StageSpec shear = load_protocol(temp_dir() + "/identity.toml").stages[0];
  shear.stop.q_at_least.reset();
  shear.stop.max_steps = 2000;
  t.run_stage(shear, 1);
  const WorkSnapshot before = take_work_snapshot(t.sim());
  t.run_stage(shear, 1);
  const WorkSnapshot after = take_work_snapshot(t.sim());
  const SecondOrderWork w = second_order_work(before, after);
  const double scale = std::abs(w.contact_term) + std::abs(w.particle_term) + std::abs(w.wall_term);
  std::printf("  W2: contact %.6e + particle %.6e = %.6e J; wall contacts %.6e J; |difference|/scale = %.1e; "
              "%zu contacts paired, %.3f negative\n",
              w.contact_term, w.particle_term, w.particle_scale, w.wall_term,
              std::abs(w.particle_scale - w.wall_term) / scale, w.paired_contacts, w.negative_fraction);
  // Exact identity (docs/physics.md §6.2): contact sum + particle sum = wall-contact sum, to round-off.
  EXPECT_LT(std::abs(w.particle_scale - w.wall_term), 1e-9 * scale);
  EXPECT_GT(w.particle_scale, 0.0);  // stable drained loading

  // Stress–force–fabric: q/p ~ (2/5)(a_c + a_n + 3/2 a_t), second-order terms neglected.
  TriaxialTest u = branch("sff", kDrainedShear + R"(
[stages.stop]
q_kPa = 120.0
)");
  u.run();
  const TriaxialMeasures m = u.wing_as<TriaxialWing>("measure").measure();
  const Anisotropy a = measure_anisotropy(u.sim(), m.stress_contacts);
  const double eta = m.contacts.deviator / m.contacts.mean;
  std::printf("  stress-force-fabric: q/p = %.4f, (2/5)(a_c + a_n + 1.5 a_t) = %.4f (a_c %.4f, a_n %.4f, a_t %.4f)\n",
              eta, a.stress_ratio_estimate(), a.a_c, a.a_n, a.a_t);
  // docs/physics.md §7.1: the relation neglects products of anisotropies (2 % at a ~ 0.3-0.5); the
  // tensors here are not exactly coaxial and the contact sample is small (~1000 contacts): 5 %.
  EXPECT_NEAR(a.stress_ratio_estimate() / eta, 1.0, 0.05);
}

TEST_F(TriaxialLab, ParaViewOutputHoldsParticlesForceChainsAndWalls) {
  TriaxialTest t = branch("vtk", kDrainedShear + R"(
[stages.stop]
max_steps = 1000
[output]
vtk_every = 500
)");
  t.run();
  const std::string dir = temp_dir() + "/vtk/vtk/";
  auto read = [](const std::string& path) { return grainlab::test::read_file(path); };
  auto count = [](const std::string& text, const std::string& what) {
    const auto pos = text.find(what + "=\"");
    return pos == std::string::npos ? -1L : std::atol(text.c_str() + pos + what.size() + 2);
  };
  // Snapshots at the start, every 500 steps and at the end of the stage: the last one is the
  // final state.
  const std::string pvd = read(dir + "particles.pvd");
  int last = 0;
  while (pvd.find(fmt::format("particles_{:06d}.vtu", last + 1)) != std::string::npos) ++last;
  EXPECT_GE(last, 2);
  const std::string particles = read(dir + fmt::format("particles_{:06d}.vtu", last));
  const std::string contacts = read(dir + fmt::format("contacts_{:06d}.vtu", last));
  const std::string walls = read(dir + fmt::format("walls_{:06d}.vtu", last));
  EXPECT_EQ(count(particles, "NumberOfPoints"), static_cast<long>(t.sim().particles.size()));
  for (const char* field : {"radius", "velocity", "displacement", "contacts"})
    EXPECT_NE(particles.find(std::string("Name=\"") + field + "\""), std::string::npos) << field;
  EXPECT_EQ(count(contacts, "NumberOfCells"), static_cast<long>(t.sim().contact_count()));
  EXPECT_NE(contacts.find("Name=\"normal_force\""), std::string::npos);
  EXPECT_EQ(count(walls, "NumberOfCells"), 2 + 48);  // two platens and a 48-facet cylinder
  for (const char* file : {"particles_000000.vtu", "particles_000001.vtu", "particles_000002.vtu"})
    EXPECT_NE(pvd.find(file), std::string::npos) << file;
}
