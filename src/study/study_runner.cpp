#include "study/study_runner.hpp"

#include <signal.h>
#include <sys/wait.h>

#include <chrono>
#include <cstring>
#include <filesystem>
#include <fmt/format.h>
#include <fmt/ranges.h>
#include <fstream>
#include <map>
#include <thread>

#include <nlohmann/json.hpp>

#include "io/toml_reader.hpp"
#include "study/study_directory.hpp"
#include "study/study_files.hpp"
#include "study/study_job.hpp"
#include "util/interrupt.hpp"

namespace grainlab {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

namespace {

double seconds_since(Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); }

struct JobState {
  std::string status = "pending";  // pending, running, done, failed, interrupted, blocked
  int exit_code = -1;
  double wall_seconds = 0.0;       // all sessions together
  int sessions = 0;
};

class StudyRun {
 public:
  StudyRun(StudySpec spec, std::string dir, StudyRunOptions options, nlohmann::json stored)
      : spec_(std::move(spec)), dir_(std::move(dir)), options_(std::move(options)), stored_(std::move(stored)),
        self_(self_executable()) {
    states_.resize(spec_.jobs.size());
    if (stored_.contains("jobs"))
      for (const auto& j : stored_["jobs"]) {
        const auto at = index_of(j.at("name").get<std::string>());
        if (at < 0) continue;
        JobState& s = states_[at];
        s.status = j.value("status", "pending");
        s.exit_code = j.value("exit_code", -1);
        s.wall_seconds = j.value("wall_seconds", 0.0);
        s.sessions = j.value("sessions", 0);
        if (s.status != "done") s.status = "pending";  // unfinished work is retried on resume
        // A finished job whose outputs were deleted since is run again (its results are the
        // same bits: nothing in a run depends on when it ran).
        if (const auto missing = missing_job_outputs(dir_, spec_.jobs[at]); s.status == "done" && !missing.empty()) {
          s.status = "pending";
          if (!options_.quiet)
            fmt::print("study: {} was done, but {} is gone: it runs again\n", spec_.jobs[at].name, missing.front());
        }
      }
    previous_wall_ = stored_.value("wall_seconds", 0.0);
  }

  int run();

 private:
  struct Running {
    pid_t pid;
    std::size_t job;
    Clock::time_point start;
    int threads;
    bool regrowing = false;  // stopped at a checkpoint to go on with more threads
    std::string newest_checkpoint_at_start;  // the takeover waits for a newer one (this session's)
  };
  int index_of(const std::string& name) const {
    for (std::size_t k = 0; k < spec_.jobs.size(); ++k)
      if (spec_.jobs[k].name == name) return static_cast<int>(k);
    return -1;
  }
  std::string run_dir(std::size_t k) const { return dir_ + "/runs/" + spec_.jobs[k].name; }
  std::string log_path(std::size_t k) const { return dir_ + "/logs/" + spec_.jobs[k].name + ".log"; }
  // The newest stage checkpoint's name in job k's run directory ("" if none).
  std::string newest_checkpoint(std::size_t k) const {
    std::string newest;
    std::error_code ec;
    for (const auto& e : fs::directory_iterator(run_dir(k) + "/checkpoints", ec)) {
      const std::string n = e.path().filename().string();
      if (n.rfind("step-", 0) == 0 && n.size() > 6 && n.compare(n.size() - 6, 6, ".state") == 0) newest = std::max(newest, n);
    }
    return newest;
  }
  void start(std::size_t k, int threads = 0);
  void finished(const Running& r, int code);
  void regrow_in_the_tail();
  int free_threads() const;
  void save() const;
  void print_status() const;
  int write_report() const;

  StudySpec spec_;
  std::string dir_;
  StudyRunOptions options_;
  nlohmann::json stored_;
  std::string self_;
  std::vector<JobState> states_;
  std::vector<Running> running_;
  std::vector<bool> regrown_ = std::vector<bool>(spec_.jobs.size(), false);
  Clock::time_point start_ = Clock::now();
  double previous_wall_ = 0.0;
};

// `threads` > 0: a job resumed from its checkpoint with that many threads (the tail, below).
void StudyRun::start(std::size_t k, int threads) {
  const StudyJob& job = spec_.jobs[k];
  std::vector<std::string> args = study_job_command(dir_, job, self_);
  if (threads > 0 && args[1] == "resume") args.insert(args.end(), {"--threads", std::to_string(threads)});
  else threads = options_.study.threads_per_job;
  const std::string more_threads = threads != options_.study.threads_per_job ? fmt::format(", {} threads", threads) : "";
  {
    std::ofstream log(log_path(k), std::ios::app);
    log << fmt::format("=== grainlab study: {} {} ({}{})\n", args[1], job.name, job_kind_name(job.kind), more_threads);
  }
  // Started in the study directory: the jobs' protocols name their start states relative to it.
  running_.push_back({spawn_logged(args, log_path(k), dir_), k, Clock::now(), threads, false, newest_checkpoint(k)});
  states_[k].status = "running";
  ++states_[k].sessions;
  if (!options_.quiet)
    fmt::print("study: started {} ({}{}{})\n", job.name, job_kind_name(job.kind), args[1] == "resume" ? ", resumed" : "",
               more_threads);
  std::fflush(stdout);
}

void StudyRun::finished(const Running& r, int code) {
  JobState& s = states_[r.job];
  s.exit_code = code;
  s.wall_seconds += seconds_since(r.start);
  s.status = code == 0 ? "done" : code == 3 ? "interrupted" : "failed";
  if (!options_.quiet) {
    if (code == 0) fmt::print("study: {} finished ({})\n", spec_.jobs[r.job].name, duration_text(s.wall_seconds));
    else if (code != 3)
      fmt::print(stderr, "study: {} failed (exit {}); its log: {}\n  {}\n", spec_.jobs[r.job].name, code,
                 log_path(r.job), last_log_line(log_path(r.job)));
  }
  std::fflush(stdout);
  // A failed job does not start its dependants.
  if (s.status == "failed")
    for (std::size_t k = 0; k < spec_.jobs.size(); ++k)
      if (spec_.jobs[k].depends_on == static_cast<int>(r.job)) states_[k].status = "blocked";
}

int StudyRun::free_threads() const {
  int busy = 0;
  for (const Running& r : running_) busy += r.threads;
  return std::max(1, options_.study.jobs) * options_.study.threads_per_job - busy;
}

// The tail of a study: nothing left to start, and cores idle. A running test that has written a
// checkpoint is stopped there (SIGTERM) and resumed at once with the idle threads as well; its
// results do not depend on the thread count or on the resume (tests/lab/resume_test.cpp). Once
// per job; preparations are left alone (the periodic cell's would start again).
void StudyRun::regrow_in_the_tail() {
  for (const JobState& s : states_)
    if (s.status == "pending") return;
  if (free_threads() < 1) return;
  for (Running& r : running_) {
    if (r.regrowing || regrown_[r.job] || spec_.jobs[r.job].kind != StudyJob::Kind::test) continue;
    // Only once the job has written a checkpoint of its own, in this session: then it has
    // passed its start-up (its signal handlers are in place) and stops at its newest step. A
    // checkpoint of an earlier session is not enough (a just-resumed job would die of it).
    const std::string newest = newest_checkpoint(r.job);
    if (newest.empty() || newest <= r.newest_checkpoint_at_start) continue;
    r.regrowing = true;
    regrown_[r.job] = true;
    if (!options_.quiet)
      fmt::print("study: {} goes on with {} threads (nothing left to start): stopping it at a checkpoint\n",
                 spec_.jobs[r.job].name, r.threads + free_threads());
    std::fflush(stdout);
    ::kill(r.pid, SIGTERM);
    return;
  }
}

void StudyRun::save() const {
  update_study_state(dir_, [&](nlohmann::json& j) {
    j["wall_seconds"] = previous_wall_ + seconds_since(start_);
    for (auto& entry : j["jobs"]) {
      const int k = index_of(entry.value("name", ""));
      if (k < 0) continue;
      entry["status"] = states_[k].status;
      entry["exit_code"] = states_[k].exit_code;
      entry["wall_seconds"] = states_[k].wall_seconds;
      entry["sessions"] = states_[k].sessions;
    }
  });
}

void StudyRun::print_status() const {
  std::map<std::string, int> count;
  for (const JobState& s : states_) ++count[s.status];
  // ETA: the mean time of finished jobs of each kind for those still to run, spread over the
  // job slots, plus what the running ones are expected to need.
  std::map<StudyJob::Kind, std::pair<double, int>> mean;
  for (std::size_t k = 0; k < states_.size(); ++k)
    if (states_[k].status == "done") mean[spec_.jobs[k].kind].first += states_[k].wall_seconds, ++mean[spec_.jobs[k].kind].second;
  double remaining = 0.0;
  bool known = true;
  for (std::size_t k = 0; k < states_.size(); ++k) {
    const auto& [sum, n] = mean[spec_.jobs[k].kind];
    if (states_[k].status != "pending" && states_[k].status != "running") continue;
    if (n == 0) { known = false; break; }
    double left = sum / n;
    for (const Running& r : running_)
      if (r.job == k) left = std::max(0.0, left - seconds_since(r.start));
    remaining += left;
  }
  const double slots = std::max(1, options_.study.jobs);
  fmt::print("study: {}/{} done, {} running, {} waiting{}{}; elapsed {}, ETA {}\n", count["done"], states_.size(),
             count["running"], count["pending"], count["failed"] ? fmt::format(", {} failed", count["failed"]) : "",
             count["blocked"] ? fmt::format(", {} blocked", count["blocked"]) : "",
             duration_text(previous_wall_ + seconds_since(start_)), known ? duration_text(remaining / slots) : "n/a");
  for (const Running& r : running_)
    fmt::print("  {:<24} {}\n", spec_.jobs[r.job].name, last_log_line(log_path(r.job)));
  std::fflush(stdout);
}

int StudyRun::write_report() const {
  if (options_.report_script.empty()) return 0;
  return write_study_report(dir_, options_.report_script, options_.report_path, options_.quiet);
}

int StudyRun::run() {
  save();
  auto last_status = Clock::now();
  const int slots = std::max(1, options_.study.jobs);
  for (;;) {
    if (const int signal = interrupt_signal().load()) {
      for (const Running& r : running_) ::kill(r.pid, SIGTERM);  // each job checkpoints and exits 3
      for (const Running& r : running_) {
        int status = 0;
        while (waitpid(r.pid, &status, 0) < 0 && errno == EINTR) {}
        finished(r, WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status));
      }
      running_.clear();
      save();
      fmt::print(stderr, "study interrupted (signal {}): every running job stopped at its checkpoint.\n"
                         "resume with: grainlab study {} -o {} --resume\n", signal, spec_.file, dir_);
      return 3;
    }
    for (std::size_t r = 0; r < running_.size();) {
      int status = 0;
      const pid_t pid = waitpid(running_[r].pid, &status, WNOHANG);
      if (pid == running_[r].pid) {
        const Running done = running_[r];
        const int code = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
        running_.erase(running_.begin() + static_cast<long>(r));
        if (done.regrowing && code == 3) {  // stopped at its checkpoint: on with the idle threads too
          states_[done.job].wall_seconds += seconds_since(done.start);
          start(done.job, free_threads());
        } else {
          finished(done, code);
        }
        save();
      } else {
        ++r;
      }
    }
    bool waiting = false;
    for (std::size_t k = 0; k < spec_.jobs.size() && static_cast<int>(running_.size()) < slots; ++k) {
      if (states_[k].status != "pending") continue;
      const int dep = spec_.jobs[k].depends_on;
      if (dep >= 0 && states_[dep].status != "done") { waiting = true; continue; }
      start(k);
      save();
    }
    regrow_in_the_tail();
    for (std::size_t k = 0; k < spec_.jobs.size(); ++k) waiting = waiting || states_[k].status == "pending";
    if (running_.empty() && !waiting) break;
    if (running_.empty() && waiting) {
      // Only jobs whose specimen never became ready: they stay blocked.
      for (JobState& s : states_)
        if (s.status == "pending") s.status = "blocked";
      break;
    }
    if (!options_.quiet && seconds_since(last_status) > options_.progress_seconds) {
      last_status = Clock::now();
      print_status();
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
  }
  save();
  if (!options_.quiet) print_status();
  for (const JobState& s : states_)
    if (s.status != "done") {
      fmt::print(stderr, "study: not every job finished (see {}/study.json and {}/logs); no report\n", dir_, dir_);
      return 1;
    }
  return write_report();
}

}  // namespace

int write_study_report(const std::string& dir, const std::string& script, const std::string& report_path, bool quiet) {
  std::vector<std::string> args{"/usr/bin/python3", script, dir};
  if (!report_path.empty()) args.insert(args.end(), {"-o", report_path});
  std::fflush(stdout);
  const int code = wait_for_exit(spawn_logged(args, dir + "/logs/report.log"));
  if (code != 0) fmt::print(stderr, "study: the report failed (exit {}); see {}/logs/report.log\n", code, dir);
  else if (!quiet) fmt::print("study: report {}\n", report_path.empty() ? dir + "/report/reproduction.md" : report_path);
  return code == 0 ? 0 : 1;
}

int report_study(const std::string& directory, const StudyRunOptions& options) {
  if (!is_study_directory(directory) && !holds_study_remains(directory))
    throw ConfigError(fmt::format("{}: no study here (no study.json)", directory));
  const std::string dir = std::filesystem::absolute(directory).lexically_normal().string();
  std::vector<std::string> unfinished;
  update_study_state(dir, [&](nlohmann::json& s) {
    double first = 0.0, last = 0.0;
    for (const auto& j : s["jobs"]) {
      if (j.value("status", "") != "done") unfinished.push_back(j.value("name", ""));
      if (!j.contains("started_at") || !j.contains("finished_at")) continue;
      const double a = j["started_at"], b = j["finished_at"];
      first = first == 0.0 ? a : std::min(first, a);
      last = std::max(last, b);
    }
    // A study run by a cluster: its wall-clock time from its first job's start to its last one's end.
    if (s.value("scheduler", "local") == "slurm" && last > first) s["wall_seconds"] = last - first;
  });
  if (!unfinished.empty())
    throw std::runtime_error(fmt::format("{}: not every job has finished ({}); no report", directory, fmt::join(unfinished, ", ")));
  return write_study_report(dir, options.report_script, options.report_path, options.quiet);
}

int run_study(const std::string& file, const std::string& directory, StudyRunOptions options) {
  const OpenedStudy opened = open_study(file, directory, options.study, options.resume, "local");
  options.study = opened.options;
  if (!options.quiet)
    fmt::print("study {}: {} jobs ({} side by side, {} threads each) in {}\n",
               opened.spec.title.empty() ? file : opened.spec.title, opened.spec.jobs.size(), options.study.jobs,
               options.study.threads_per_job, opened.directory);
  std::fflush(stdout);
  StudyRun run(opened.spec, opened.directory, options, read_study_state(opened.directory));
  return run.run();
}

int resume_study(const std::string& directory, StudyRunOptions options) {
  const std::string file = directory + "/study.toml";  // the copy taken at the start
  options.resume = true;
  return run_study(file, directory, options);
}

}  // namespace grainlab
