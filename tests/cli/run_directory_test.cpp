// The run directory (docs/runs.md) as a user meets it with `grainlab run` and `grainlab resume`:
// an earlier run is refused (or removed by --overwrite, its own files only), a second process is
// kept out by the lock, an unwritable directory is found before any work, resume takes only this
// run's checkpoints and refuses an edited protocol, and the first checkpoint of a stage comes early.
#include <gtest/gtest.h>

#include <unistd.h>

#include <algorithm>
#include <filesystem>
#include <fmt/format.h>
#include <fstream>
#include <string>
#include <vector>

#include "support/files.hpp"
#include "support/process.hpp"
#include "support/tiny_runs.hpp"

namespace fs = std::filesystem;
using namespace grainlab::test;

namespace {

std::string folder() { return temp_folder("grainlab-run-directory-tests"); }

// A fresh run directory path (removed if an earlier test run left it).
std::string fresh(const std::string& name) {
  const std::string d = folder() + "/" + name;
  fs::remove_all(d);
  return d;
}

std::vector<std::string> listing(const std::string& dir) {
  std::vector<std::string> names;
  std::error_code ec;
  for (const auto& e : fs::recursive_directory_iterator(dir, ec)) {
    std::string entry = fs::relative(e.path(), dir).string();
    if (entry == "grainlab.lock") continue;  // the lock: its holder writes its pid there
    if (e.is_regular_file()) entry += fmt::format(" {} bytes", e.file_size());
    names.push_back(entry);
  }
  std::sort(names.begin(), names.end());
  return names;
}

// The checkpoints of a run directory (not the temporary files of one being written).
std::vector<std::string> checkpoints(const std::string& dir) {
  std::vector<std::string> names;
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(dir + "/checkpoints", ec))
    if (e.path().extension() == ".state") names.push_back(e.path().filename().string());
  std::sort(names.begin(), names.end());
  return names;
}

// `grainlab ARGS > log 2>&1`; returns the exit code, the output in `log_text`.
int run_grainlab(const std::string& args, std::string& log_text) {
  const std::string log = folder() + "/last-" + std::to_string(::getpid()) + ".log";
  const int code = shell(kGrainlab + " " + args + " > " + log + " 2>&1");
  log_text = read_file(log);
  return code;
}

}  // namespace

TEST(RunDirectory, EarlierRunIsRefusedAndOverwriteRemovesOnlyItsOwnFiles) {
  const std::string protocol = write_file(folder(), "short.toml", tiny_protocol(600, "[output]\nevery = 100\n"));
  const std::string d = fresh("reused");
  std::string log;
  ASSERT_EQ(run_grainlab("run " + protocol + " -o " + d, log), 0) << log;
  const std::string series = read_file(d + "/series.csv");
  // A stale checkpoint with a later step than any of this run's, a file of the user's, a
  // folder of the user's inside checkpoints/.
  write_file(d + "/checkpoints", "step-999999999999.state", "stale");
  write_file(d, "notes.txt", "my notes");

  // Expected: a second run into the directory is refused before any work, with exit code 2 and
  // a message naming the choices; nothing in the directory changes.
  const auto before = listing(d);
  EXPECT_EQ(run_grainlab("run " + protocol + " -o " + d, log), 2) << log;
  EXPECT_NE(log.find("holds an earlier run"), std::string::npos) << log;
  EXPECT_NE(log.find("grainlab resume " + d), std::string::npos) << log;
  EXPECT_NE(log.find("another output directory"), std::string::npos) << log;
  EXPECT_NE(log.find("--overwrite"), std::string::npos) << log;
  EXPECT_EQ(listing(d), before);

  // Expected with --overwrite: the earlier run's files are gone (the stale checkpoint too), the
  // user's file is kept, and the new run is the same as the first.
  ASSERT_EQ(run_grainlab("run " + protocol + " -o " + d + " --overwrite", log), 0) << log;
  EXPECT_FALSE(fs::exists(d + "/checkpoints/step-999999999999.state"));
  EXPECT_EQ(read_file(d + "/notes.txt"), "my notes");
  EXPECT_TRUE(read_file(d + "/series.csv") == series);

  // A folder grainlab did not write into is kept with what it holds.
  write_file(d + "/checkpoints", "README.txt", "mine");
  ASSERT_EQ(run_grainlab("run " + protocol + " -o " + d + " --overwrite", log), 0) << log;
  EXPECT_EQ(read_file(d + "/checkpoints/README.txt"), "mine");
}

TEST(RunDirectory, SecondProcessIsRefusedWhileTheFirstHoldsTheLock) {
  // A run long enough to be caught in the act (stopped by SIGINT at the end of the test).
  const std::string protocol = write_file(folder(), "long.toml", tiny_protocol(50'000'000));
  const std::string d = fresh("locked");
  Child first({kGrainlab, "run", protocol, "-o", d}, folder() + "/first.log");
  ASSERT_GT(first.pid(), 0);
  ASSERT_TRUE(wait_until([&] { return fs::exists(d + "/series.csv"); }, 30)) << read_file(folder() + "/first.log");
  const auto before = checkpoints(d);
  // Expected: resume, run and run --overwrite on the directory in use exit 1 with the owner's
  // pid, and change nothing.
  const std::string message = d + " is in use by another grainlab process (pid " + std::to_string(first.pid()) + ")";
  std::string log;
  EXPECT_EQ(run_grainlab("resume " + d, log), 1) << log;
  EXPECT_NE(log.find(message), std::string::npos) << log;
  EXPECT_EQ(run_grainlab("run " + protocol + " -o " + d + " --overwrite", log), 1) << log;
  EXPECT_NE(log.find(message), std::string::npos) << log;
  EXPECT_TRUE(fs::exists(d + "/protocol.toml"));
  for (const auto& c : before) EXPECT_TRUE(fs::exists(d + "/checkpoints/" + c)) << c;
  first.signal(SIGINT);
  EXPECT_EQ(first.wait(30), 3) << read_file(folder() + "/first.log");
  // After the first process is gone, the lock is free: resume works (stopped again at once).
  Child again({kGrainlab, "resume", d}, folder() + "/again.log");
  ASSERT_TRUE(wait_until([&] { return read_file(folder() + "/again.log").find("resuming") != std::string::npos; }, 30));
  again.signal(SIGTERM);
  EXPECT_EQ(again.wait(30), 3) << read_file(folder() + "/again.log");
}

TEST(RunDirectory, UnwritableOutputDirectoryIsFoundBeforeThePreparation) {
  // /proc/self is a directory nobody can create files in (not even root, who ignores modes).
  const std::string protocol = write_file(folder(), "prepare.toml", kTinySpecimen);
  std::string log;
  // Expected: exit 2 at once, naming the directory, before a single compaction trial.
  EXPECT_EQ(run_grainlab("run " + protocol + " -o /proc/self", log), 2) << log;
  EXPECT_NE(log.find("output directory /proc/self is not writable"), std::string::npos) << log;
  EXPECT_EQ(log.find("compaction trial"), std::string::npos) << log;
}

TEST(RunDirectory, ResumeSkipsCheckpointsOfAnotherRunAndRefusesAnEditedProtocol) {
  const std::string protocol = write_file(folder(), "mine.toml", tiny_protocol(1500, "[output]\nevery = 100\n"));
  const std::string other = write_file(folder(), "other.toml",
                                       tiny_protocol(1500, "[output]\nevery = 100\ncheckpoint_every = 500\n"));
  const std::string d = fresh("mine"), o = fresh("other");
  std::string log;
  ASSERT_EQ(run_grainlab("run " + protocol + " -o " + d, log), 0) << log;
  const std::string series = read_file(d + "/series.csv");
  ASSERT_EQ(run_grainlab("run " + other + " -o " + o, log), 0) << log;
  // Another run's checkpoint (taken mid-stage, with a later step name than any of ours) lands in
  // our checkpoints/.
  const auto theirs = checkpoints(o);
  ASSERT_GE(theirs.size(), 3u);
  fs::copy_file(o + "/checkpoints/" + theirs[1], d + "/checkpoints/step-999999999999.state");
  // Expected: resume skips it (it carries another run id) and continues from this run's newest
  // checkpoint: the series stays the one of the run.
  ASSERT_EQ(run_grainlab("resume " + d, log), 0) << log;
  EXPECT_NE(log.find("belongs to another run"), std::string::npos) << log;
  EXPECT_TRUE(read_file(d + "/series.csv") == series);

  // Expected: an edited protocol.toml is refused with exit 2 and the line that changed.
  std::string text = read_file(d + "/protocol.toml");
  text.replace(text.find("max_steps = 1500"), 16, "max_steps = 1600");
  write_file(d, "protocol.toml", text);
  EXPECT_EQ(run_grainlab("resume " + d, log), 2) << log;
  EXPECT_NE(log.find("protocol.toml was edited"), std::string::npos) << log;
  EXPECT_NE(log.find("\"max_steps = 1500\" is now \"max_steps = 1600\""), std::string::npos) << log;
  EXPECT_TRUE(read_file(d + "/series.csv") == series);
}

TEST(RunDirectory, FirstCheckpointOfAStageComesEarlyAndCheckpointsDoNotChangeTheSeries) {
  const std::string sparse = write_file(folder(), "sparse.toml", tiny_protocol(2000, "[output]\nevery = 100\n"
                                                                                   "checkpoint_every = 10000\n"
                                                                                   "checkpoints_kept = 10\n"));
  const std::string dense = write_file(folder(), "dense.toml", tiny_protocol(2000, "[output]\nevery = 100\n"
                                                                                 "checkpoint_every = 100\n"
                                                                                 "checkpoints_kept = 100\n"));
  const std::string a = fresh("sparse"), b = fresh("dense");
  std::string log;
  ASSERT_EQ(run_grainlab("run " + sparse + " -o " + a, log), 0) << log;
  ASSERT_EQ(run_grainlab("run " + dense + " -o " + b, log), 0) << log;
  // Expected: a checkpoint before the first stage, the stage's first one after a tenth of
  // checkpoint_every (1000 steps), and the one at the stage end.
  const auto names = checkpoints(a);
  ASSERT_EQ(names.size(), 3u);
  auto step = [](const std::string& name) { return std::stoull(name.substr(5, 12)); };
  EXPECT_EQ(step(names[1]) - step(names[0]), 1000u);
  EXPECT_EQ(step(names[2]) - step(names[0]), 2000u);
  EXPECT_GE(checkpoints(b).size(), 20u);
  // Checkpoints only read the model: 20 of them leave the series byte for byte as it was.
  EXPECT_TRUE(read_file(a + "/series.csv") == read_file(b + "/series.csv"));
}
