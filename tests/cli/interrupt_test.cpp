// Ctrl-C (SIGINT) and SIGTERM stop every long loop of grainlab: a scene run, `bench` and the
// preparation's growth of the particle cloud finish their step, flush what they write and exit
// with code 3 and a message (protocol stages: tests/lab/resume_test.cpp).
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <string>

#include "support/files.hpp"
#include "support/process.hpp"
#include "support/tiny_runs.hpp"

namespace fs = std::filesystem;
using namespace grainlab::test;

namespace {

std::string folder() { return temp_folder("grainlab-interrupt-tests"); }

// Two spheres and a floor for (practically) ever: 1e9 steps.
const char* kEndlessScene = R"([simulation]
time_step = 1e-8
steps = 1000000000

[[materials]]
name = "sand"
density = 2650.0
shear_modulus = 12e9
poisson_ratio = 0.15
friction = 0.3

[[particles]]
position = [0.0, 0.0, 0.0]
radius = 1e-3
material = "sand"

[[particles]]
position = [2.1e-3, 0.0, 0.0]
radius = 1e-3
velocity = [-0.1, 0.0, 0.0]
material = "sand"

[[walls]]
type = "plane"
point = [0.0, 0.0, -1.1e-3]
normal = [0.0, 0.0, 1.0]
material = "sand"

[output]
every = 100000
)";

}  // namespace

TEST(Interrupt, SceneRunStopsOnSigintAndSigtermWithItsOutputsAndManifest) {
  const std::string scene = write_file(folder(), "endless.toml", kEndlessScene);
  for (const int signal : {SIGINT, SIGTERM}) {
    const std::string d = folder() + "/scene-" + std::to_string(signal), log = d + ".log";
    fs::remove_all(d);
    Child run({kGrainlab, "run", scene, "-o", d}, log);
    ASSERT_TRUE(wait_until([&] { return fs::exists(d + "/series.csv"); }, 30)) << read_file(log);
    run.signal(signal);
    // Expected: exit 3 within seconds, the step finished and written, the manifest written.
    EXPECT_EQ(run.wait(20), 3) << read_file(log);
    const std::string text = read_file(log);
    EXPECT_NE(text.find("interrupted (signal " + std::to_string(signal) + ") at step"), std::string::npos) << text;
    EXPECT_NE(text.find("outputs flushed and manifest.json written"), std::string::npos) << text;
    EXPECT_NE(read_file(d + "/manifest.json").find("\"interrupted_by_signal\": " + std::to_string(signal)),
              std::string::npos);
    const std::string series = read_file(d + "/series.csv");
    EXPECT_GE(std::count(series.begin(), series.end(), '\n'), 3);  // header, step 0, the last step: flushed
  }
}

TEST(Interrupt, BenchStopsOnSigterm) {
  // 27 spheres on a periodic lattice, 1e11 timed steps.
  std::string packing = "6e-4\n";
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j)
      for (int k = 0; k < 3; ++k)
        packing += std::to_string((i + 0.5) * 2e-4) + " " + std::to_string((j + 0.5) * 2e-4) + " " +
                   std::to_string((k + 0.5) * 2e-4) + " 1e-4\n";
  const std::string file = write_file(folder(), "lattice.txt", packing), log = folder() + "/bench.log";
  Child bench({kGrainlab, "bench", "--packing", file, "--steps", "100000000000", "--warmup", "0"}, log);
  ASSERT_TRUE(wait_until([&] { return read_file(log).find("timed steps") != std::string::npos; }, 30)) << read_file(log);
  bench.signal(SIGTERM);
  // Expected: exit 3 within seconds with a message saying where it stopped.
  EXPECT_EQ(bench.wait(20), 3) << read_file(log);
  EXPECT_NE(read_file(log).find("interrupted (signal 15) during the timed steps of bench"), std::string::npos)
      << read_file(log);
}

TEST(Interrupt, PreparationStopsOnSigintWhileGrowingTheCloud) {
  // 1e9 growth steps: the preparation never leaves the growth loop by itself.
  std::string text = kTinySpecimen;
  text.replace(text.find("growth_steps = 2000"), 19, "growth_steps = 1000000000");
  const std::string protocol = write_file(folder(), "growth.toml", text);
  const std::string d = folder() + "/growth", log = d + ".log";
  fs::remove_all(d);
  Child run({kGrainlab, "run", protocol, "-o", d}, log);
  ASSERT_TRUE(wait_until([&] { return fs::exists(d + "/manifest.json"); }, 30)) << read_file(log);
  std::this_thread::sleep_for(std::chrono::milliseconds(500));  // placed, now growing
  run.signal(SIGINT);
  // Expected: exit 3 within seconds, at the growth's own checkpoint, with the command that
  // resumes it.
  EXPECT_EQ(run.wait(20), 3) << read_file(log);
  const std::string out = read_file(log);
  EXPECT_NE(out.find("interrupted (signal 2) while growing the particle cloud (growth step "), std::string::npos) << out;
  EXPECT_NE(out.find("checkpoint " + d + "/checkpoints/preparation-progress.state written"), std::string::npos) << out;
  EXPECT_NE(out.find("resume with: grainlab resume " + d), std::string::npos) << out;
}
