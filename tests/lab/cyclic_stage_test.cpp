// The cyclic stage (lab/cyclic_law.hpp, docs/physics.md §4.5) on small specimens of both
// boundaries, each check with its expected value and tolerance:
//   - a frictionless packing (300 spheres, periodic cell, local damping 0.02) cycled drained at
//     +-1e-4 axial strain closes its loops: no volumetric strain accumulates (|eps_v| at every
//     cycle end below 1e-7; the packing's first cycle at a grain friction of 0.3 contracts by
//     4e-6), the loops repeat (extremes of q within 3 % of the amplitude from cycle to cycle) and
//     enclose only the local damping's share (D < 0.01; 0.004 without local damping, 0.012 at
//     0.1: measured on this packing);
//   - undrained cycles keep the volume: |eps_v| <= 1e-12 at every series row, in the cell (the
//     drive keeps L_x L_y L_z to round-off) and in the cylinder (pi R^2 H kept to round-off);
//     the pore pressure ratio r_u = 1 - p'/p'0 grows from cycle to cycle on the medium-loose
//     frictional packing (e = 0.64) and each cycle reaches the q limits;
//   - grainlab plot draws r_u by cycle as cycles.csv holds it, and the loops on the control stress;
//   - a SIGINT and a SIGKILL in mid-cycle resume bit-identical: series.csv and cycles.csv byte
//     for byte.
#include <gtest/gtest.h>

#include <algorithm>
#include <csignal>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "io/figures.hpp"
#include "lab/protocol.hpp"
#include "lab/run/protocol_run.hpp"
#include "support/csv_rows.hpp"
#include "support/files.hpp"
#include "support/interrupted_run.hpp"
#include "support/process.hpp"
#include "support/tiny_specimen.hpp"
#include "util/interrupt.hpp"

using namespace grainlab;

namespace {

std::string dir() { return grainlab::test::temp_folder("grainlab-cyclic-tests"); }

using Row = grainlab::test::CsvRow;
using grainlab::test::number;
const auto& read_csv = grainlab::test::read_csv_rows;

// Runs a protocol; returns its run directory.
std::string run(const std::string& name, const std::string& text) {
  const std::string file = grainlab::test::write_file(dir(), name + ".toml", text);
  TriaxialTest t(load_protocol(file), dir() + "/" + name);
  t.quiet = true;
  t.overwrite = true;
  t.run();
  return dir() + "/" + name;
}

// The 300-sphere periodic specimens at p'0 = 200 kPa, compacted at `compaction_friction`, tested
// at the grain friction `friction`.
std::string cell_specimen(const std::string& name, double compaction_friction, double friction) {
  return run(name, fmt::format("[material]\nfriction = {}\n", friction) +
                       grainlab::test::tiny_cell_specimen(compaction_friction) +
                       "[servo]\nmax_strain_rate = 100.0\n[output]\nevery = 250\n") +
         "/consolidated.state";
}

// The frictional cell specimen (e = 0.64), prepared once for the tests that use it.
const std::string& frictional_cell() {
  static const std::string state = cell_specimen("frictional", 0.1, 0.3);
  return state;
}

std::string start(const std::string& state, const std::string& boundary) {
  return "[start]\nboundary = \"" + boundary + "\"\nstate = \"" + state + "\"\n[servo]\nmax_strain_rate = 100.0\n";
}

const char* kUndrainedCycles = R"(
[[stages]]
name = "cycles"
type = "cyclic"
control = "stress"
drainage = "undrained"
axial_strain_rate = 5.0
q_amplitude_kPa = 60.0
[stages.stop]
cycles = 3
double_amplitude_axial_strain = 0.05
)";

}  // namespace

TEST(CyclicStage, AFrictionlessPackingClosesItsLoopsWithoutAccumulation) {
  const std::string state = cell_specimen("frictionless", 0.0, 0.0);
  const std::string out = run("elastic", start(state, "periodic") + R"(
[material]
friction = 0.0
[simulation]
local_damping = 0.02
[output]
every = 250
[[stages]]
name = "hold"
type = "isotropic"
p_kPa = 200.0
[stages.stop]
max_steps = 20000
[[stages]]
name = "cycles"
type = "cyclic"
control = "strain"
drainage = "drained"
axial_strain_rate = 0.5
axial_strain_amplitude = 1e-4
[stages.stop]
cycles = 4
)");
  const auto cycles = read_csv(out + "/cycles.csv");
  ASSERT_EQ(cycles.size(), 4u);  // no partial row after the last cycle
  const double amplitude = 0.5 * (number(cycles[1], "q_max_kPa") - number(cycles[1], "q_min_kPa"));
  for (std::size_t k = 0; k < cycles.size(); ++k) {
    const Row& c = cycles[k];
    std::printf("  cycle %s: q from %.4f to %.4f kPa, eps_v = %.3e, E_sec = %.3f MPa, D = %.5f\n", c.at("cycle").c_str(),
                number(c, "q_min_kPa"), number(c, "q_max_kPa"), number(c, "volumetric_strain_end"),
                number(c, "secant_modulus_MPa"), number(c, "damping_ratio"));
    EXPECT_LT(std::abs(number(c, "volumetric_strain_end")), 1e-7);
    EXPECT_LT(number(c, "damping_ratio"), 0.01);
    EXPECT_NEAR(number(c, "axial_strain_double_amplitude"), 2e-4, 2e-6);  // within a step's strain of 2 x 1e-4
    if (k >= 2) {
      EXPECT_NEAR(number(c, "q_max_kPa"), number(cycles[k - 1], "q_max_kPa"), 0.03 * amplitude);
      EXPECT_NEAR(number(c, "q_min_kPa"), number(cycles[k - 1], "q_min_kPa"), 0.03 * amplitude);
    }
  }
  EXPECT_TRUE(cycles[0].at("pore_pressure_ratio") == "nan");  // drained: no pore pressure
  std::ifstream in(out + "/summary.json");
  const nlohmann::json stage = nlohmann::json::parse(in).at("stages").at(1);
  EXPECT_EQ(stage.at("cycles_completed").get<int>(), 4);
  EXPECT_TRUE(stage.at("liquefaction_cycle").is_null());
  EXPECT_EQ(stage.at("stop_reason").get<std::string>(), "4 cycles done");
}

TEST(CyclicStage, UndrainedCyclesKeepTheVolumeAndBuildPorePressureOnBothBoundaries) {
  const std::string cell = frictional_cell();
  const std::string cylinder = run("cylinder", grainlab::test::tiny_specimen(1) + "[output]\nevery = 250\n") +
                               "/consolidated.state";
  for (const auto& [boundary, state] : {std::pair<std::string, std::string>{"periodic", cell}, {"rigid_walls", cylinder}}) {
    const std::string out = run("undrained-" + boundary, start(state, boundary) + "[output]\nevery = 250\n" +
                                                              kUndrainedCycles);
    double worst = 0.0;
    const auto series = read_csv(out + "/series.csv");
    const double start_volumetric = number(series.at(0), "volumetric_strain");
    for (const Row& r : series) worst = std::max(worst, std::abs(number(r, "volumetric_strain") - start_volumetric));
    const auto cycles = read_csv(out + "/cycles.csv");
    ASSERT_EQ(cycles.size(), 3u) << boundary;
    std::printf("  %s: %zu rows, |eps_v| <= %.2e (tolerance 1e-12); r_u by cycle %.4f %.4f %.4f\n", boundary.c_str(),
                series.size(), worst, number(cycles[0], "pore_pressure_ratio"), number(cycles[1], "pore_pressure_ratio"),
                number(cycles[2], "pore_pressure_ratio"));
    EXPECT_LE(worst, 1e-12) << boundary;
    for (std::size_t k = 0; k < cycles.size(); ++k) {
      EXPECT_GE(number(cycles[k], "q_max_kPa"), 60.0) << boundary;
      EXPECT_LE(number(cycles[k], "q_min_kPa"), -60.0) << boundary;
      EXPECT_LE(std::abs(number(cycles[k], "volumetric_strain_end")), 1e-12) << boundary;
      EXPECT_GT(number(cycles[k], "pore_pressure_ratio"), k == 0 ? 0.0 : number(cycles[k - 1], "pore_pressure_ratio"))
          << boundary << " cycle " << k + 1;
    }
    // The figures draw what cycles.csv holds: r_u by cycle, and the loops from the cyclic rows.
    ASSERT_EQ(plot_runs({out}, out + "/figures"), 0);
    std::ifstream in(out + "/figures/plot-data.json");
    const nlohmann::json figures = nlohmann::json::parse(in).at("figures");
    const nlohmann::json& ru = figures.at("cyclic_ru_n").at("series").at(0).at("pore_pressure_ratio");
    ASSERT_EQ(ru.size(), cycles.size());
    for (std::size_t k = 0; k < cycles.size(); ++k)
      EXPECT_DOUBLE_EQ(ru[k].get<double>(), number(cycles[k], "pore_pressure_ratio"));
    EXPECT_EQ(figures.at("cyclic_loops").at("series").at(0).at("y_column").get<std::string>(),
              boundary == "periodic" ? "q_contacts_kPa" : "q_walls_kPa");  // the control stress
    EXPECT_GE(figures.at("cyclic_loops").at("series").at(0).at("x").size(), 40u);
  }
}

TEST(CyclicStage, AKillInMidCycleResumesBitIdentical) {
  const std::string state = frictional_cell();
  const std::string text = start(state, "periodic") + "[output]\nevery = 250\ncheckpoint_every = 1000\n" + kUndrainedCycles;
  const std::string whole = run("cycles-whole", text);
  const std::string file = grainlab::test::write_file(dir(), "cycles-cut.toml", text);
  // A SIGINT inside the second cycle (the first closes about 3,940 steps into the stage).
  grainlab::test::run_interrupted_after(file, dir() + "/cycles-cut", 5300);
  const std::string cut_cycles = grainlab::test::read_file(dir() + "/cycles-cut/cycles.csv");
  EXPECT_EQ(TriaxialTest::resume(dir() + "/cycles-cut", true), 0);
  const std::string whole_cycles = grainlab::test::read_file(whole + "/cycles.csv");
  std::printf("  cycles.csv: %zu bytes before the resume, %zu after, %zu uninterrupted\n", cut_cycles.size(),
              grainlab::test::read_file(dir() + "/cycles-cut/cycles.csv").size(), whole_cycles.size());
  EXPECT_LT(cut_cycles.size(), whole_cycles.size());  // the cut came inside the run's cycles
  EXPECT_EQ(grainlab::test::read_file(dir() + "/cycles-cut/series.csv"), grainlab::test::read_file(whole + "/series.csv"));
  EXPECT_EQ(grainlab::test::read_file(dir() + "/cycles-cut/cycles.csv"), whole_cycles);
}

// SIGKILL in mid-cycle: no checkpoint at the kill, the resume goes on from the last periodic one
// (every 1,000 steps), rewrites the series rows after it and cycles.csv from the checkpointed cycles,
// and ends byte for byte as the run that never stopped. Six cycles: after the first closes, some
// 20,000 steps remain, far more than the 20 ms between two looks at cycles.csv on any CPU.
TEST(CyclicStage, ASigkillInMidCycleResumesBitIdentical) {
  std::string stages = kUndrainedCycles;
  stages.replace(stages.find("cycles = 3"), 10, "cycles = 6");
  const std::string text = start(frictional_cell(), "periodic") + "[output]\nevery = 250\ncheckpoint_every = 1000\n" + stages;
  const std::string whole = run("killed-whole", text);
  const std::string file = grainlab::test::write_file(dir(), "killed.toml", text);
  const std::string out = dir() + "/killed";
  std::filesystem::remove_all(out);
  {
    grainlab::test::Child child({GRAINLAB_BINARY, "run", file, "-o", out}, out + ".log");
    const auto rows_of_cycles = [&] {  // lines of cycles.csv, its header included
      const std::string path = out + "/cycles.csv";
      const std::string text = std::filesystem::exists(path) ? grainlab::test::read_file(path) : std::string();
      return std::count(text.begin(), text.end(), '\n');
    };
    ASSERT_TRUE(grainlab::test::wait_until([&] { return rows_of_cycles() >= 2; }, 120))
        << grainlab::test::read_file(out + ".log");
    child.signal(SIGKILL);
    EXPECT_EQ(child.wait(20), 128 + SIGKILL);
    std::printf("  killed with %ld cycles written (of 6)\n", static_cast<long>(rows_of_cycles() - 1));
    EXPECT_LT(rows_of_cycles(), 7) << "the run ended before the kill";
  }
  ASSERT_EQ(grainlab::test::shell(std::string(GRAINLAB_BINARY) + " resume " + out + " > " + out + ".resume.log 2>&1"), 0)
      << grainlab::test::read_file(out + ".resume.log");
  EXPECT_EQ(grainlab::test::read_file(out + "/series.csv"), grainlab::test::read_file(whole + "/series.csv"));
  EXPECT_EQ(grainlab::test::read_file(out + "/cycles.csv"), grainlab::test::read_file(whole + "/cycles.csv"));
}
