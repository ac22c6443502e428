// The compaction-trial cache: a preparation takes the trials another preparation of the same
// cloud and protocol already ran, and prepares exactly the specimen it prepares without it.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <string>

#include "lab/compaction_trial_cache.hpp"
#include "support/files.hpp"
#include "support/process.hpp"
#include "support/tiny_runs.hpp"
#include "support/tiny_specimen.hpp"

namespace {

using grainlab::test::kGrainlab;
using grainlab::test::shell;
std::string dir() { return grainlab::test::temp_folder("grainlab-trial-cache-tests"); }
std::string read(const std::string& path) { return grainlab::test::read_file(path); }

// The tiny specimen searching for a chamber e0 within 0.01.
std::string search(double e0) {
  std::string specimen = grainlab::test::kTinySpecimen;
  specimen.replace(specimen.find("compaction_friction = 0.1"), 25,
                   "target_void_ratio = " + std::to_string(e0) + "\nvoid_ratio_tolerance = 0.01");
  return specimen;
}

using grainlab::test::count_occurrences;
using grainlab::test::run_named_protocol;

}  // namespace

TEST(CompactionTrialCache, ASecondSpecimenTakesTheSharedTrialsAndEndsBitIdentical) {
  const std::string d = dir();
  for (const char* name : {"cache", "a", "b", "b-alone", "c"}) std::filesystem::remove_all(d + "/" + name);
  // e0 = 0.85 ends after the frictionless and the test-friction trials; e0 = 0.81 needs more.
  // Both targets size the container to the same bits (it is sized from e0 through two cube roots
  // that cancel up to rounding), so both grow the same cloud and share those two trials.
  std::ofstream(d + "/a.toml") << search(0.85);
  std::ofstream(d + "/b.toml") << search(0.81) << "[simulation]\nthreads = 2\n";
  std::ofstream(d + "/b-alone.toml") << search(0.81);
  std::string other_stress = search(0.81);
  other_stress.replace(other_stress.find("p0_kPa = 200.0"), 14, "p0_kPa = 150.0");
  std::ofstream(d + "/c.toml") << other_stress;
  const std::string cache = " --trial-cache " + d + "/cache";
  const auto run = [&](const char* name, const std::string& options) { return run_named_protocol(d, name, options); };
  ASSERT_EQ(run("a", cache), 0) << read(d + "/a.log");
  ASSERT_EQ(run("b", cache), 0) << read(d + "/b.log");
  ASSERT_EQ(run("b-alone", ""), 0) << read(d + "/b-alone.log");
  ASSERT_EQ(run("c", cache), 0) << read(d + "/c.log");
  // Expected: b's first two trials (friction 0 and 0.3) from the cache, at another thread count;
  // its later trials computed; its specimen and series those of b without the cache, byte for byte.
  const std::string b_log = read(d + "/b.log");
  EXPECT_EQ(count_occurrences(b_log, "(from the compaction-trial cache)"), 2u) << b_log;
  EXPECT_GE(count_occurrences(b_log, "compaction trial 3"), 1u) << b_log;
  EXPECT_TRUE(read(d + "/b/consolidated.state") == read(d + "/b-alone/consolidated.state"));
  EXPECT_TRUE(read(d + "/b/series.csv") == read(d + "/b-alone/series.csv"));
  EXPECT_NE(read(d + "/b/summary.json").find("\"from_cache\": true"), std::string::npos);
  // Another p'0 is another trial: nothing taken from the cache.
  EXPECT_EQ(count_occurrences(read(d + "/c.log"), "(from the compaction-trial cache)"), 0u) << read(d + "/c.log");
  EXPECT_EQ(count_occurrences(read(d + "/a.log"), "(from the compaction-trial cache)"), 0u) << read(d + "/a.log");
}

// The key leaves out what only the friction search reads (the target, which void ratio it means,
// its tolerance, its trial budget, its fallback), the thread count and the output's clocks, and
// keeps everything a trial's bits depend on.
TEST(CompactionTrialCache, TheKeyLeavesOutOnlyWhatNoTrialDependsOn) {
  const std::string base = "[specimen]\nparticles = 400\np0_kPa = 200.0\n[simulation]\ntime_step_factor = 0.5\n";
  const std::string same = grainlab::trial_relevant_protocol(base);
  EXPECT_EQ(grainlab::trial_relevant_protocol(
                "# a comment\n[specimen]\nparticles = 400\np0_kPa = 200.0\ntarget_void_ratio = 0.562\n"
                "void_ratio_definition = \"interior\"\nvoid_ratio_tolerance = 0.01\nmax_trials = 4\n"
                "densest_if_unreachable = true\n[simulation]\ntime_step_factor = 0.5\nthreads = 3\n"
                "[output]\nprogress_seconds = 1.0\ncheckpoint_minutes = 2.0\n"),
            same);
  EXPECT_NE(grainlab::trial_relevant_protocol(base + "local_damping = 0.2\n"), same);
  std::string other_stress = base;
  other_stress.replace(other_stress.find("p0_kPa = 200.0"), 14, "p0_kPa = 150.0");
  EXPECT_NE(grainlab::trial_relevant_protocol(other_stress), same);
}
