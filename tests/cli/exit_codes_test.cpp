// Exit codes of `grainlab` (docs/runs.md): 2 for bad input — files, keys, command-line
// arguments — with the file, key and reason; 1 for a failure while running; 3 for an interrupt
// (tests/cli/interrupt_test.cpp). Bad input is refused at once, before any work.
#include <gtest/gtest.h>

#include <unistd.h>

#include <filesystem>
#include <string>
#include <vector>

#include "support/files.hpp"
#include "support/process.hpp"
#include "support/tiny_runs.hpp"

namespace fs = std::filesystem;
using namespace grainlab::test;

namespace {

std::string folder() { return temp_folder("grainlab-exit-code-tests"); }

// `grainlab ARGS`, killed after 60 s (far above what it takes); the exit code and the output.
int run_grainlab(const std::string& args, std::string& log_text) {
  return run_grainlab_logged(folder(), args, log_text, 60);
}

void expect_refused(const std::string& args, const std::vector<std::string>& parts) {
  std::string log;
  EXPECT_EQ(run_grainlab(args, log), 2) << "grainlab " << args << "\n" << log;
  for (const auto& p : parts) EXPECT_NE(log.find(p), std::string::npos) << "no '" << p << "' in: " << log;
}

}  // namespace

TEST(ExitCodes, BadInputFilesExitTwoAndSayWhatIsWrong) {
  const std::string empty = write_file(folder(), "empty.toml", "\n  \n");
  expect_refused("check " + empty, {empty, "the file is empty"});
  expect_refused("run " + empty + " -o " + folder() + "/out-empty", {empty, "the file is empty"});
  expect_refused("check " + folder(), {folder(), "is a directory"});
  expect_refused("check " + folder() + "/no-such.toml", {"no-such.toml", "no such file"});
  // A missing state file in [start]: file, line, key and reason, before any output is written.
  const std::string missing = write_file(folder(), "missing-state.toml",
                                         "[start]\nstate = \"" + folder() + "/no-such.state\"\n"
                                         "[[stages]]\ntype = \"drained\"\naxial_strain_rate = 1.0\n"
                                         "[stages.stop]\nmax_steps = 10\n");
  const std::string out = folder() + "/out-missing";
  fs::remove_all(out);
  expect_refused("run " + missing + " -o " + out, {missing + ":2: key 'start.state'", "no-such.state"});
  EXPECT_FALSE(fs::exists(out));
  expect_refused("check " + missing, {missing + ":2: key 'start.state'", "no-such.state"});
  // A state file that is not one.
  const std::string junk = write_file(folder(), "junk.state", "not a state");
  const std::string bad = write_file(folder(), "junk-state.toml",
                                     "[start]\nstate = \"" + junk + "\"\n"
                                     "[[stages]]\ntype = \"drained\"\naxial_strain_rate = 1.0\n"
                                     "[stages.stop]\nmax_steps = 10\n");
  expect_refused("run " + bad + " -o " + folder() + "/out-junk --overwrite", {bad + ":2: key 'start.state'", junk});
}

TEST(ExitCodes, BadCommandLineArgumentsExitTwoBeforeAnyWork) {
  // A valid packing, so that an accepted bad value would start the benchmark.
  std::string packing = "6e-4\n";
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j)
      for (int k = 0; k < 3; ++k)
        packing += std::to_string((i + 0.5) * 2e-4) + " " + std::to_string((j + 0.5) * 2e-4) + " " +
                   std::to_string((k + 0.5) * 2e-4) + " 1e-4\n";
  const std::string file = write_file(folder(), "lattice.txt", packing);
  const std::string bench = "bench --packing " + file + " --warmup 0 ";
  expect_refused(bench + "--steps -1", {"--steps", "-1"});
  expect_refused(bench + "--steps 0", {"--steps"});
  expect_refused(bench + "--steps 10 --threads -4", {"--threads", "-4"});
  expect_refused(bench + "--steps 10 --threads 4294967297", {"--threads"});
  expect_refused(bench + "--steps 10 --skin nan", {"--skin", "nan"});
  expect_refused(bench + "--steps 10 --skin -1e-6", {"--skin"});
  expect_refused("bench --packing " + write_file(folder(), "empty-packing.txt", "6e-4\n") + " --steps 10",
                 {"empty-packing.txt", "holds no particles"});
  expect_refused("run " + file, {"--output is required"});
  expect_refused("frobnicate", {"subcommand is required"});
  std::string log;
  EXPECT_EQ(run_grainlab("--help", log), 0) << log;
}

TEST(ExitCodes, AbsurdSpecimenIsRefusedByCheckAndRunBeforeAnyAllocation) {
  std::string text = kTinySpecimen;
  text.replace(text.find("particles = 400"), 15, "diameter_mm = 1e6");
  const std::string huge = write_file(folder(), "huge.toml", text);
  // Expected: exit 2 at once (not an allocation until bad_alloc), with the estimate and the limit.
  expect_refused("check " + huge, {huge, "specimen.diameter_mm", "particles", "more than the limit of 5e+07", "GB"});
  const std::string out = folder() + "/out-huge";
  fs::remove_all(out);
  expect_refused("run " + huge + " -o " + out, {"specimen.diameter_mm", "more than the limit of 5e+07"});
  EXPECT_FALSE(fs::exists(out));
}
