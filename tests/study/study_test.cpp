// `grainlab study` on a study of seconds: two specimens, three CSD tests branched from them,
// two jobs side by side. The report's numbers are the jobs' own; an interrupted and resumed
// study gives the same report; a directory holding a study and a changed study are refused.
#include <gtest/gtest.h>

#include <sys/wait.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <string>

#include <nlohmann/json.hpp>

#include "support/files.hpp"

namespace {

std::string dir() { return grainlab::test::temp_folder("grainlab-study-tests"); }

int shell(const std::string& command) {
  const int status = std::system(command.c_str());
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

nlohmann::json load(const std::string& path) { return nlohmann::json::parse(grainlab::test::read_file(path)); }

const std::string kBinary = GRAINLAB_BINARY;
const std::string kReportScript = std::string("GRAINLAB_REPORT_SCRIPT=") + GRAINLAB_SOURCE_DIR + "/scripts/study_report.py ";

// The tiny study (tests/support/tiny-study-*.toml) with three tests and a figure group.
const std::string kSupport = std::string(GRAINLAB_SOURCE_DIR) + "/tests/support/";
const std::string kStudy = "[study]\ntitle = \"tiny CSD study\"\n" +
                           grainlab::test::read_file(kSupport + "tiny-study-protocol.toml") +
                           grainlab::test::read_file(kSupport + "tiny-study-csd.toml") + R"(
[[tests]]
name = "dense-q60"
specimen = "dense"
q_kPa = 60.0

[[tests]]
name = "dense-q80"
specimen = "dense"
q_kPa = 80.0

[[tests]]
name = "loose-q60"
specimen = "loose"
q_kPa = 60.0

[[report.groups]]
name = "dense"
title = "dense specimen"
tests = ["dense-q60", "dense-q80"]
)";

std::string study_file() {
  const std::string path = dir() + "/tiny-study.toml";
  std::ofstream(path) << kStudy;
  return path;
}

}  // namespace

TEST(Study, RunsJobsSideBySideAndTheReportHoldsTheJobsNumbers) {
  const std::string d = dir() + "/run";
  std::filesystem::remove_all(d);
  const std::string log = dir() + "/run.log";
  ASSERT_EQ(shell(kReportScript + kBinary + " study " + study_file() + " -o " + d + " -j 2 --threads-per-job 1 > " + log +
                  " 2>&1"),
            0)
      << grainlab::test::read_file(log);
  const nlohmann::json state = load(d + "/study.json");
  ASSERT_EQ(state["jobs"].size(), 5u);  // two preparations, three tests
  for (const auto& job : state["jobs"]) EXPECT_EQ(job["status"], "done") << job.dump();
  // Every test started from its specimen's consolidated state, named relative to the study
  // directory (where the jobs run: the directory can be moved).
  const std::string test_protocol = grainlab::test::read_file(d + "/jobs/loose-q60.toml");
  EXPECT_NE(test_protocol.find("state = 'runs/prepare-loose/consolidated.state'"), std::string::npos) << test_protocol;

  const nlohmann::json report = load(d + "/report/reproduction_figures/report-data.json");
  for (const char* name : {"dense", "loose"}) {
    const nlohmann::json prep = load(d + "/runs/prepare-" + std::string(name) + "/summary.json")["preparation"];
    const nlohmann::json& s = report["specimens"][name];
    EXPECT_EQ(s["void_ratio_interior"], prep["void_ratio_interior"]);  // copied, not recomputed
    EXPECT_EQ(s["deviatoric_fabric"], prep["deviatoric_fabric"]);
  }
  ASSERT_EQ(report["tests"].size(), 3u);
  for (const auto& t : report["tests"]) {
    const nlohmann::json summary = load(d + "/runs/" + t["name"].get<std::string>() + "/summary.json");
    const nlohmann::json& csd = summary["stages"][1];
    ASSERT_EQ(csd["type"], "csd");
    EXPECT_EQ(t["stop_reason"], csd["stop_reason"]);
    EXPECT_EQ(t["summary_onset"], csd["instability"]["sustained"]);
    if (!csd["instability"]["sustained"].is_null()) {
      // The onset's contact stress from the series row at the onset step (6 decimals in kPa)
      // equals the run's own summary (full precision).
      const double p = csd["instability"]["sustained"]["p_kPa"], q = csd["instability"]["sustained"]["q_kPa"];
      EXPECT_NEAR(t["onset"]["p_contacts_kPa"].get<double>(), p, 1e-6);
      EXPECT_NEAR(t["onset"]["q_contacts_kPa"].get<double>(), q, 1e-6);
      std::printf("  %s: onset p' = %.2f kPa, q = %.2f kPa, eta contacts %.3f, walls %.3f, interior %.3f\n",
                  t["name"].get<std::string>().c_str(), p, q, t["onset"]["eta_contacts"].get<double>(),
                  t["onset"]["eta_walls"].get<double>(), t["onset"]["eta_interior"].get<double>());
    }
    // The convergence table's entry at the runs' own window is the onset (the same row).
    int at_the_window = 0;
    for (const auto& c : t["onset_by_window"]) {
      if (c["window_kPa"] != t["criterion"]["window_kPa"]) continue;
      EXPECT_EQ(c["sustained"], t["onset"]);
      ++at_the_window;
    }
    EXPECT_EQ(at_the_window, 1);
    // The held q is the test's q as the drained stage reached it (stop at q >= q_kPa).
    EXPECT_GE(csd["held_q_kPa"].get<double>(), t["held_q_kPa"].get<double>());
  }
  const std::string md = grainlab::test::read_file(d + "/report/reproduction.md");
  for (const char* text : {"## Specimens", "## CSD tests", "## Instability lines", "dense-q60", "dense-q80", "loose-q60",
                           "reproduction_figures/dense/q_p.png"})
    EXPECT_NE(md.find(text), std::string::npos) << text;
  EXPECT_TRUE(std::filesystem::is_regular_file(d + "/report/reproduction_figures/dense/q_p.png"));
  EXPECT_TRUE(std::filesystem::is_regular_file(d + "/report/reproduction_figures/eta_e_instability.svg"));

  // --status lists every job done; --report-only writes the same report again.
  ASSERT_EQ(shell(kBinary + " study " + d + " --status > " + log + " 2>&1"), 0);
  EXPECT_NE(grainlab::test::read_file(log).find("5 of 5 jobs done"), std::string::npos) << grainlab::test::read_file(log);
  ASSERT_EQ(shell(kReportScript + kBinary + " study " + d + " --report-only > " + log + " 2>&1"), 0)
      << grainlab::test::read_file(log);
  const nlohmann::json again = load(d + "/report/reproduction_figures/report-data.json");
  EXPECT_EQ(again["tests"], report["tests"]);
  EXPECT_EQ(again["instability_lines"], report["instability_lines"]);

  // The directory holds a study: a second start is refused (use --resume); a changed study
  // cannot resume it.
  EXPECT_EQ(shell(kReportScript + kBinary + " study " + study_file() + " -o " + d + " > " + log + " 2>&1"), 2);
  EXPECT_NE(grainlab::test::read_file(log).find("already holds a study"), std::string::npos);
  std::string changed = kStudy;
  changed.replace(changed.find("q_kPa = 80.0"), 12, "q_kPa = 90.0");
  const std::string changed_file = dir() + "/changed-study.toml";
  std::ofstream(changed_file) << changed;
  EXPECT_EQ(shell(kReportScript + kBinary + " study " + changed_file + " -o " + d + " --resume > " + log + " 2>&1"), 2);
  EXPECT_NE(grainlab::test::read_file(log).find("job 'dense-q80' differs"), std::string::npos)
      << grainlab::test::read_file(log);
  EXPECT_EQ(grainlab::test::read_file(d + "/study.toml"), kStudy);  // the refused file was not taken

  // A study extended by a test resumes: only the new test runs, and the directory's copy of the
  // study file (which the report reads) is the extended one.
  const std::string extended = kStudy + "\n[[tests]]\nname = \"loose-q40\"\nspecimen = \"loose\"\nq_kPa = 40.0\n";
  const std::string extended_file = dir() + "/extended-study.toml";
  std::ofstream(extended_file) << extended;
  int sessions_before = 0;  // a job regrown in the tail (below) has two
  const nlohmann::json before = load(d + "/study.json");
  for (const auto& j : before["jobs"]) sessions_before += j["sessions"].get<int>();
  ASSERT_EQ(shell(kReportScript + kBinary + " study " + extended_file + " -o " + d + " --resume > " + log + " 2>&1"), 0)
      << grainlab::test::read_file(log);
  EXPECT_EQ(grainlab::test::read_file(d + "/study.toml"), extended);
  const nlohmann::json after = load(d + "/study.json");
  int sessions_of_old_jobs = 0;
  for (const auto& j : after["jobs"]) {
    EXPECT_EQ(j["status"], "done") << j["name"];
    if (j["name"] != "loose-q40") sessions_of_old_jobs += j["sessions"].get<int>();
  }
  EXPECT_EQ(after["jobs"].size(), 6u);
  EXPECT_EQ(sessions_of_old_jobs, sessions_before);  // none of the five finished jobs ran again
}

TEST(Study, InterruptedAndResumedGivesTheSameReport) {
  const std::string whole = dir() + "/whole", parts = dir() + "/parts";
  std::filesystem::remove_all(whole);
  std::filesystem::remove_all(parts);
  const std::string log = dir() + "/resume.log";
  ASSERT_EQ(shell(kReportScript + kBinary + " study " + study_file() + " -o " + whole + " -j 2 --threads-per-job 1 > " +
                  log + " 2>&1"),
            0);
  // SIGINT once the first test job runs (half a second in): every job stops at a checkpoint,
  // the study exits 3.
  const int code = shell("(" + kReportScript + kBinary + " study " + study_file() + " -o " + parts +
                         " -j 2 --threads-per-job 1 > " + log + " 2>&1 & pid=$!; for i in $(seq 1 1200); do grep -q "
                         "'started dense-q' " + log + " && break; sleep 0.05; done; sleep 0.5; kill -INT $pid; wait $pid)");
  ASSERT_EQ(code, 3) << grainlab::test::read_file(log);
  EXPECT_NE(grainlab::test::read_file(log).find("resume with: grainlab study"), std::string::npos);
  ASSERT_EQ(shell(kReportScript + kBinary + " resume " + parts + " > " + log + " 2>&1"), 0)
      << grainlab::test::read_file(log);
  const nlohmann::json a = load(whole + "/report/reproduction_figures/report-data.json");
  const nlohmann::json b = load(parts + "/report/reproduction_figures/report-data.json");
  for (std::size_t k = 0; k < a["tests"].size(); ++k) {
    EXPECT_EQ(a["tests"][k]["onset"], b["tests"][k]["onset"]) << k;
    EXPECT_EQ(a["tests"][k]["csd_start"], b["tests"][k]["csd_start"]) << k;
    EXPECT_EQ(a["tests"][k]["qualitative"], b["tests"][k]["qualitative"]) << k;
  }
  EXPECT_EQ(a["instability_lines"], b["instability_lines"]);
  for (const char* name : {"dense", "loose"})
    EXPECT_EQ(a["specimens"][name]["void_ratio_interior"], b["specimens"][name]["void_ratio_interior"]);
}

TEST(Study, TheLastTestGoesOnWithTheIdleThreadsAndTheSameResults) {
  // -j 2: once nothing is left to start, the last running test is stopped at a checkpoint and
  // resumed with both threads (study/study_runner.cpp). -j 1 never has an idle thread. Every
  // job's series is the same to the last byte.
  // One specimen and one test whose CSD stage runs 80,000 steps (a slow p' ramp): seconds, so
  // that the test is still running when the signal comes.
  std::string csd = grainlab::test::read_file(kSupport + "tiny-study-csd.toml");
  csd.replace(csd.find("mean_stress_rate_kPa_s = 40000.0"), 32, "mean_stress_rate_kPa_s = 2000.00");
  csd.replace(csd.find("max_steps = 20000"), 17, "max_steps = 80000");
  const std::string study = dir() + "/regrow-study.toml";
  std::ofstream(study) << "[study]\ntitle = \"tiny tail\"\n" + grainlab::test::read_file(kSupport + "tiny-study-protocol.toml") +
                              csd + "\n[[tests]]\nname = \"dense-q60\"\nspecimen = \"dense\"\nq_kPa = 60.0\n";
  const std::string two = dir() + "/regrow-two", one = dir() + "/regrow-one";
  std::filesystem::remove_all(two);
  std::filesystem::remove_all(one);
  const std::string log = dir() + "/regrow.log";
  ASSERT_EQ(shell(kBinary + " study " + study + " -o " + one + " -j 1 --threads-per-job 1 > " + log + " 2>&1"), 0)
      << grainlab::test::read_file(log);
  EXPECT_EQ(grainlab::test::read_file(log).find("goes on with"), std::string::npos);
  ASSERT_EQ(shell(kBinary + " study " + study + " -o " + two + " -j 2 --threads-per-job 1 > " + log + " 2>&1"), 0)
      << grainlab::test::read_file(log);
  const std::string text = grainlab::test::read_file(log);
  const std::size_t at = text.find("study: ", text.find("goes on with") == std::string::npos ? 0 : text.find("goes on with") - 40);
  std::printf("  %s\n", text.substr(at, text.find('\n', at) - at).c_str());
  EXPECT_NE(text.find("goes on with 2 threads"), std::string::npos) << text;
  EXPECT_NE(text.find("resumed, 2 threads"), std::string::npos) << text;
  int regrown = 0;
  const nlohmann::json state = load(two + "/study.json");
  for (const auto& j : state["jobs"]) {
    EXPECT_EQ(j["status"], "done") << j.dump();
    if (j["sessions"] == 2) {
      ++regrown;
      const std::string job_log = grainlab::test::read_file(two + "/logs/" + j["name"].get<std::string>() + ".log");
      EXPECT_NE(job_log.find("(test, 2 threads)"), std::string::npos) << job_log;
    }
  }
  EXPECT_EQ(regrown, 1);
  for (const char* job : {"prepare-dense", "prepare-loose", "dense-q60"})
    EXPECT_EQ(grainlab::test::read_file(two + "/runs/" + job + "/series.csv"),
              grainlab::test::read_file(one + "/runs/" + job + "/series.csv"))
        << job;
}
