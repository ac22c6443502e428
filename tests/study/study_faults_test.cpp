// The study runner under faults (reliability, round three): a killed study, a resumed one, a
// moved, damaged or partly deleted study directory, and study files that would run nothing or
// mix two jobs. Each test names the defect class it guards (docs/runs.md, "What grainlab
// promises").
#include <gtest/gtest.h>

#include <fcntl.h>
#include <signal.h>
#include <sys/file.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <string>

#include <nlohmann/json.hpp>

#include "support/files.hpp"
#include "support/process.hpp"
#include "support/tiny_runs.hpp"

namespace fs = std::filesystem;
using namespace grainlab::test;

namespace {

std::string folder() { return temp_folder("grainlab-study-fault-tests"); }
const std::string kBinary = GRAINLAB_BINARY;
const std::string kSupport = std::string(GRAINLAB_SOURCE_DIR) + "/tests/support/";
const std::string kReport = std::string("GRAINLAB_REPORT_SCRIPT=") + GRAINLAB_SOURCE_DIR + "/scripts/study_report.py ";

nlohmann::json load(const std::string& path) { return nlohmann::json::parse(read_file(path)); }

// The tiny study of tests/study/study_test.cpp; `csd_steps`: the CSD stage's length (a slow p'
// ramp that never reaches its stop: the test job runs that many steps), `tests`: the [[tests]].
std::string tiny_study(const std::string& name, int csd_steps, const std::string& tests) {
  std::string csd = read_file(kSupport + "tiny-study-csd.toml");
  csd.replace(csd.find("mean_stress_rate_kPa_s = 40000.0"), 32, "mean_stress_rate_kPa_s = 2000.00");
  csd.replace(csd.find("max_steps = 20000"), 17, "max_steps = " + std::to_string(csd_steps));
  return write_file(folder(), name + ".toml",
                    "[study]\ntitle = \"" + name + "\"\n" + read_file(kSupport + "tiny-study-protocol.toml") + csd + tests);
}

const std::string kOneTest = "\n[[tests]]\nname = \"dense-q60\"\nspecimen = \"dense\"\nq_kPa = 60.0\n";

// Whether a process holds the run directory's lock (io/run_directory.hpp).
bool held(const std::string& run) {
  const int fd = ::open((run + "/grainlab.lock").c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) return false;
  const bool busy = ::flock(fd, LOCK_SH | LOCK_NB) != 0;
  ::close(fd);
  return busy;
}

// `grainlab ARGS`, killed after 300 s (far above what it takes); the exit code and the output.
int run_grainlab(const std::string& args, std::string& log) {
  return run_grainlab_logged(folder(), args, log, 300);
}

std::string fresh(const std::string& name) {
  const std::string d = folder() + "/" + name;
  fs::remove_all(d);
  return d;
}

}  // namespace

// Class 1: SIGKILL of the study process. Its running job stops at its checkpoint (the kernel
// sends it SIGTERM when its parent dies), a resume started at once waits for that job to leave
// its run directory, and never removes it or writes beside it: the resumed study ends with the
// bits of an uninterrupted one.
TEST(StudyFaults, AKilledStudyLeavesNoOrphanAndItsResumeEndsIdentical) {
  const std::string study = tiny_study("killed", 20000, kOneTest);
  const std::string reference = fresh("killed-reference"), killed = fresh("killed-study");
  std::string log;
  ASSERT_EQ(run_grainlab("study " + study + " -o " + reference + " --threads-per-job 1", log), 0) << log;
  {
    Child child({kBinary, "study", study, "-o", killed, "--threads-per-job", "1"}, folder() + "/killed.log");
    const std::string run = killed + "/runs/dense-q60";
    ASSERT_TRUE(wait_until([&] { return held(run); }, 120.0)) << read_file(folder() + "/killed.log");
    child.signal(SIGKILL);
    EXPECT_EQ(child.wait(30.0), 128 + SIGKILL);
    // Resumed at once: the orphan may still be writing its checkpoint.
    ASSERT_EQ(run_grainlab("resume " + killed, log), 0) << log;
    EXPECT_FALSE(held(run));
  }
  for (const auto& job : load(killed + "/study.json")["jobs"]) EXPECT_EQ(job["status"], "done") << job.dump();
  const std::string job_log = read_file(killed + "/logs/dense-q60.log");
  EXPECT_NE(job_log.find("interrupted (signal 15)"), std::string::npos) << job_log;  // it stopped with its parent
  for (const char* job : {"prepare-dense", "dense-q60"})
    EXPECT_EQ(read_file(killed + "/runs/" + job + "/series.csv"), read_file(reference + "/runs/" + job + "/series.csv"))
        << job;
}

// Class 7: a study resumed with idle threads and one test left hands that test the idle threads
// only once it has written a checkpoint of its own in this session: a job just resumed from an
// earlier checkpoint is never stopped before its signal handlers are in place.
TEST(StudyFaults, TheIdleThreadTakeoverNeverStopsAJustResumedJob) {
  const std::string study = tiny_study("takeover", 20000, kOneTest);
  const std::string reference = fresh("takeover-reference"), d = fresh("takeover-study");
  std::string log;
  ASSERT_EQ(run_grainlab("study " + study + " -o " + reference + " --threads-per-job 1", log), 0) << log;
  {
    Child child({kBinary, "study", study, "-o", d, "-j", "1", "--threads-per-job", "1"}, folder() + "/takeover.log");
    const std::string checkpoints = d + "/runs/dense-q60/checkpoints";
    ASSERT_TRUE(wait_until([&] {
      std::error_code ec;
      for (const auto& e : fs::directory_iterator(checkpoints, ec))
        if (e.path().filename().string().rfind("step-", 0) == 0) return true;
      return false;
    }, 120.0)) << read_file(folder() + "/takeover.log");
    child.signal(SIGINT);
    ASSERT_EQ(child.wait(60.0), 3) << read_file(folder() + "/takeover.log");
  }
  ASSERT_EQ(run_grainlab("study " + study + " -o " + d + " --resume -j 2", log), 0) << log;
  EXPECT_NE(log.find("goes on with 2 threads"), std::string::npos) << log;
  for (const auto& job : load(d + "/study.json")["jobs"]) EXPECT_EQ(job["status"], "done") << job.dump();
  EXPECT_EQ(read_file(d + "/runs/dense-q60/series.csv"), read_file(reference + "/runs/dense-q60/series.csv"));
}

// Classes 17 and 18: a study directory moved elsewhere resumes there (its jobs name their start
// states relative to it), and a finished job whose outputs were deleted runs again, to the
// same bits.
TEST(StudyFaults, AMovedStudyResumesAndAJobWithDeletedOutputsRunsAgain) {
  const std::string study = tiny_study("moved", 2000, kOneTest + "\n[[tests]]\nname = \"loose-q60\"\nspecimen = \"loose\"\nq_kPa = 60.0\n");
  const std::string first = fresh("moved-first"), moved = fresh("moved-there");
  std::string log;
  ASSERT_EQ(run_grainlab("study " + study + " -o " + first + " --threads-per-job 1", log), 0) << log;
  const std::string state = read_file(first + "/runs/prepare-dense/consolidated.state");
  const std::string series = read_file(first + "/runs/dense-q60/series.csv");
  fs::rename(first, moved);
  fs::remove_all(moved + "/runs/prepare-dense");
  fs::remove_all(moved + "/runs/dense-q60");
  ASSERT_EQ(shell(kReport + kBinary + " study " + moved + " --status > " + folder() + "/moved-status.log 2>&1"), 0);
  ASSERT_EQ(run_grainlab("resume " + moved, log), 0) << log;
  EXPECT_NE(log.find("prepare-dense was done, but runs/prepare-dense/summary.json is gone"), std::string::npos) << log;
  EXPECT_EQ(read_file(moved + "/runs/prepare-dense/consolidated.state"), state);
  EXPECT_EQ(read_file(moved + "/runs/dense-q60/series.csv"), series);
  EXPECT_TRUE(fs::exists(moved + "/report/reproduction.md"));
}

// Classes 15 and 20: a damaged or deleted study.json is named, with what to do.
TEST(StudyFaults, ADamagedOrMissingStudyJsonIsNamed) {
  const std::string study = tiny_study("damaged", 2000, kOneTest);
  const std::string d = fresh("damaged-study");
  std::string log;
  ASSERT_EQ(run_grainlab("study " + study + " -o " + d + " --threads-per-job 1", log), 0) << log;
  const std::string json = read_file(d + "/study.json");
  std::ofstream(d + "/study.json") << json.substr(0, json.size() / 2);
  for (const std::string& args : {"resume " + d, "study " + d + " --status"}) {
    EXPECT_NE(run_grainlab(args, log), 0) << args;
    EXPECT_NE(log.find(d + "/study.json: damaged (not JSON"), std::string::npos) << args << "\n" << log;
  }
  std::ofstream(d + "/study.json") << "{\"jobs\": []}\n";
  EXPECT_NE(run_grainlab("study " + d + " --status", log), 0);
  EXPECT_NE(log.find("study.json: damaged (no 'options' object)"), std::string::npos) << log;
  fs::remove(d + "/study.json");
  EXPECT_NE(run_grainlab("resume " + d, log), 0);
  EXPECT_NE(log.find("study.json is missing"), std::string::npos) << log;
  EXPECT_EQ(log.find("no protocol.toml"), std::string::npos) << log;
}

// Classes 8, 9 and 16: study files that would run nothing, mix two jobs in one folder, or
// prepare a specimen no machine holds are refused before any work, exit 2.
TEST(StudyFaults, StudiesThatWouldRunNothingOrMixJobsAreRefusedBeforeWork) {
  std::string log;
  const std::string d = fresh("refused-study");
  // `tests` given as a string after [stages.stop]: no [[tests]] at all.
  const std::string no_tests = tiny_study("no-tests", 2000, "tests = \"dense-q60\"\n");
  EXPECT_EQ(run_grainlab("study " + no_tests + " -o " + d, log), 2) << log;
  EXPECT_NE(log.find("no [[tests]]: a study runs at least one test"), std::string::npos) << log;
  const std::string clash = tiny_study("clash", 2000, "\n[[tests]]\nname = \"prepare-dense\"\nspecimen = \"dense\"\nq_kPa = 60.0\n");
  EXPECT_EQ(run_grainlab("study " + clash + " -o " + d, log), 2) << log;
  EXPECT_NE(log.find("'prepare-dense' is already the name of a job of this study"), std::string::npos) << log;
  // Beyond the run's own limit on any machine (--particles takes the same path: it sets the
  // same key of every preparation).
  std::string huge = read_file(tiny_study("too-big", 2000, kOneTest));
  huge.replace(huge.find("particles = 400"), 15, "diameter_mm = 500.0");
  EXPECT_EQ(run_grainlab("study " + write_file(folder(), "too-big.toml", huge) + " -o " + d, log), 2) << log;
  EXPECT_NE(log.find("job 'prepare-dense' (preparation): its protocol: key 'specimen.diameter_mm': a specimen of D = 500 mm"),
            std::string::npos) << log;
  EXPECT_NE(log.find("more than the limit of 5e+07 particles"), std::string::npos) << log;
  EXPECT_FALSE(fs::exists(d + "/runs/prepare-dense/manifest.json"));
}

// Class 3: the jobs are checked in a private folder made by mkdtemp: links planted in advance
// under the temporary directory (for the pids to come) lead nowhere.
TEST(StudyFaults, TheJobCheckFollowsNoPlantedLink) {
  const std::string tmp = fresh("planted-tmp"), victim = fresh("planted-victim");
  fs::create_directories(tmp);
  fs::create_directories(victim);
  // The pids the next processes are likely to get.
  for (int pid = ::getpid(); pid < ::getpid() + 400; ++pid)
    fs::create_directory_symlink(victim, tmp + "/grainlab-study-check-" + std::to_string(pid));
  // A test whose protocol the check refuses: every job protocol is written into the check
  // folder first.
  const std::string study = tiny_study("planted", 2000, kOneTest + "[tests.protocol.output]\nno_such_key = 1\n");
  EXPECT_EQ(shell("TMPDIR=" + tmp + " " + kBinary + " study " + study + " -o " + fresh("planted-study") + " > " +
                  folder() + "/planted.log 2>&1"),
            2);
  EXPECT_TRUE(fs::is_empty(victim)) << "a job protocol was written through a planted link";
}

// Class 4: a value written into a Slurm job script is one option or one word: control
// characters and shell syntax in partition, account or the study directory are refused before
// any script is written.
TEST(StudyFaults, SlurmValuesCannotInjectScriptLines) {
  const std::string study = tiny_study("inject", 2000, kOneTest);
  std::string log;
  const std::string d = fresh("inject-study");
  EXPECT_EQ(run_grainlab("study " + study + " -o " + d + " --slurm --partition \"$(printf 'debug\\ntouch " + folder() +
                         "/owned')\"", log), 2)
      << log;
  EXPECT_NE(log.find("is not a Slurm name"), std::string::npos) << log;
  EXPECT_EQ(run_grainlab("study " + study + " -o " + d + " --slurm --account 'a;b'", log), 2) << log;
  const std::string with_newline = folder() + "/inject\nstudy";
  EXPECT_EQ(run_grainlab("study " + study + " -o \"$(printf '" + folder() + "/inject\\nstudy')\" --slurm", log), 2) << log;
  EXPECT_NE(log.find("holds a control character"), std::string::npos) << log;
  EXPECT_FALSE(fs::exists(d + "/slurm/submit.sh"));
  EXPECT_FALSE(fs::exists(with_newline));
  EXPECT_FALSE(fs::exists(folder() + "/owned"));
}

// Class 14: a failed job's error is the last line of its log (stdout is line-buffered into the
// log, so the error on stderr never comes before the lines printed earlier).
TEST(StudyFaults, AFailedJobShowsItsErrorAsTheLastLogLine) {
  std::string csd = read_file(kSupport + "tiny-study-csd.toml");
  csd.replace(csd.find("axial_strain_rate = 5.0"), 23, "axial_strain_rate = 1e9");
  const std::string study =
      write_file(folder(), "fails.toml", "[study]\ntitle = \"fails\"\n" + read_file(kSupport + "tiny-study-protocol.toml") +
                                             csd + kOneTest);
  const std::string d = fresh("fails-study");
  std::string log;
  EXPECT_EQ(run_grainlab("study " + study + " -o " + d + " --threads-per-job 1", log), 1) << log;
  EXPECT_EQ(run_grainlab("study " + d + " --status", log), 0) << log;
  const std::size_t line = log.find("dense-q60");
  ASSERT_NE(line, std::string::npos) << log;
  const std::string row = log.substr(line, log.find('\n', line) - line);
  EXPECT_NE(row.find("error: the simulation blew up"), std::string::npos) << row;
  EXPECT_EQ(row.find(": protocol "), std::string::npos) << row;  // not the version banner
}
