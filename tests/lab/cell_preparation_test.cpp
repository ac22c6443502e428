// The periodic cell's preparation is the one every wing shares (lab/preparation): it checkpoints
// after its gas and after each compaction trial, and inside a trial on the stages' schedule, so
// that a preparation killed (SIGKILL) anywhere resumes and ends with the specimen and the series
// of one that never stopped, byte for byte; and its trials go through the compaction-trial cache,
// so that a second specimen of the same gas takes the trials the first ran and ends as it would
// have without the cache.
#include <gtest/gtest.h>

#include <csignal>
#include <filesystem>
#include <fstream>
#include <string>

#include "support/files.hpp"
#include "support/process.hpp"
#include "support/tiny_runs.hpp"
#include "support/tiny_specimen.hpp"

namespace {

using grainlab::test::kGrainlab;
using grainlab::test::shell;
std::string dir() { return grainlab::test::temp_folder("grainlab-cell-preparation-tests"); }
std::string read(const std::string& path) { return grainlab::test::read_file(path); }
bool exists(const std::string& path) { return std::filesystem::exists(path); }

// The tests' small cell searching for e0 within `tolerance`, a short drained stage after it.
std::string cell_search(double e0, double tolerance) {
  std::string specimen = grainlab::test::tiny_cell_specimen(0.0);
  specimen.replace(specimen.find("compaction_friction = "), specimen.find("\nseed") - specimen.find("compaction_friction = "),
                   "target_void_ratio = " + std::to_string(e0) + "\nvoid_ratio_tolerance = " + std::to_string(tolerance));
  return specimen + R"(
[[stages]]
name = "shear"
type = "drained"
axial_strain_rate = 5.0
[stages.stop]
max_steps = 1000
[output]
every = 200
checkpoint_every = 5000
)";
}

using grainlab::test::count_occurrences;
using grainlab::test::run_named_protocol;

}  // namespace

// Killed inside its first compaction trial, resumed, killed again once a later trial had begun,
// resumed to the end: the consolidated state and the series equal a preparation that never stopped.
TEST(CellPreparation, KilledInsideItsTrialsResumesBitIdentical) {
  const std::string d = dir();
  std::ofstream(d + "/cell.toml") << cell_search(0.64, 0.006);
  for (const char* name : {"whole", "killed"}) std::filesystem::remove_all(d + "/" + name);
  ASSERT_EQ(shell(kGrainlab + " run " + d + "/cell.toml -o " + d + "/whole > " + d + "/whole.log 2>&1"), 0)
      << read(d + "/whole.log");
  const std::string whole_log = read(d + "/whole.log");
  ASSERT_GE(count_occurrences(whole_log, "compaction trial "), 3u) << "the search must take three trials at least: " << whole_log;
  const std::string out = d + "/killed", progress = out + "/checkpoints/preparation-progress.state",
                    grown = out + "/checkpoints/preparation.state";
  {
    grainlab::test::Child run({kGrainlab, "run", d + "/cell.toml", "-o", out}, out + ".log");
    ASSERT_TRUE(grainlab::test::wait_until([&] { return exists(progress); }, 120)) << read(out + ".log");
    ASSERT_TRUE(exists(grown)) << "the gas is checkpointed before the first trial";
    run.signal(SIGKILL);
    EXPECT_EQ(run.wait(20), 128 + SIGKILL);
  }
  EXPECT_EQ(count_occurrences(read(out + ".log"), "compaction trial "), 0u) << "killed after the first trial: " << read(out + ".log");
  {
    grainlab::test::Child run({kGrainlab, "resume", out}, out + ".resume1.log");
    // Past the first trial (its end state saved as the best so far), into the next one.
    ASSERT_TRUE(grainlab::test::wait_until(
        [&] { return count_occurrences(read(out + ".resume1.log"), "compaction trial 2: friction") > 0 || exists(out + "/summary.json"); }, 120));
    run.signal(SIGKILL);
    EXPECT_EQ(run.wait(20), 128 + SIGKILL);
  }
  const std::string resume1 = read(out + ".resume1.log");
  EXPECT_NE(resume1.find("resuming the preparation from " + progress + ": compaction trial 1, in its"), std::string::npos)
      << resume1;
  ASSERT_EQ(shell(kGrainlab + " resume " + out + " > " + out + ".resume2.log 2>&1"), 0) << read(out + ".resume2.log");
  const std::string resume2 = read(out + ".resume2.log");
  EXPECT_NE(resume2.find("(from the checkpoint)"), std::string::npos) << resume2;
  EXPECT_TRUE(read(out + "/consolidated.state") == read(d + "/whole/consolidated.state"));
  EXPECT_TRUE(read(out + "/series.csv") == read(d + "/whole/series.csv"));
  EXPECT_FALSE(exists(progress));
  EXPECT_FALSE(exists(grown));
}

// A looser target ends after the frictionless and the test-friction trials; a denser one of the
// same gas takes those two from the cache (at another thread count), computes the rest, and
// ends with the specimen and series it makes without the cache.
TEST(CellPreparation, ASecondSpecimenTakesTheSharedTrialsAndEndsBitIdentical) {
  const std::string d = dir();
  for (const char* name : {"cache", "a", "b", "b-alone"}) std::filesystem::remove_all(d + "/" + name);
  std::ofstream(d + "/a.toml") << cell_search(0.73, 0.02);
  std::ofstream(d + "/b.toml") << cell_search(0.64, 0.006) << "[simulation]\nthreads = 2\n";
  std::ofstream(d + "/b-alone.toml") << cell_search(0.64, 0.006);
  const std::string cache = " --trial-cache " + d + "/cache";
  const auto run = [&](const char* name, const std::string& options) { return run_named_protocol(d, name, options); };
  ASSERT_EQ(run("a", cache), 0) << read(d + "/a.log");
  ASSERT_EQ(run("b", cache), 0) << read(d + "/b.log");
  ASSERT_EQ(run("b-alone", ""), 0) << read(d + "/b-alone.log");
  const std::string b_log = read(d + "/b.log");
  EXPECT_EQ(count_occurrences(read(d + "/a.log"), "compaction trial "), 2u) << read(d + "/a.log");
  EXPECT_EQ(count_occurrences(b_log, "(from the compaction-trial cache)"), 2u) << b_log;
  EXPECT_GE(count_occurrences(b_log, "compaction trial "), 3u) << b_log;
  EXPECT_TRUE(read(d + "/b/consolidated.state") == read(d + "/b-alone/consolidated.state"));
  EXPECT_TRUE(read(d + "/b/series.csv") == read(d + "/b-alone/series.csv"));
}
