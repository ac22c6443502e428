#include "lab/study/study_runner.hpp"

#include <fcntl.h>
#include <spawn.h>
#include <sys/file.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstring>
#include <filesystem>
#include <fmt/format.h>
#include <fstream>
#include <map>
#include <sstream>
#include <thread>

#include <nlohmann/json.hpp>

#include "io/toml_reader.hpp"
#include "util/interrupt.hpp"

extern char** environ;

namespace grainlab {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

namespace {

double seconds_since(Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); }

std::string read_file(const std::string& path) {
  std::ifstream in(path);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

void write_file_atomically(const std::string& path, const std::string& text) {
  const std::string tmp = path + ".tmp";
  {
    std::ofstream out(tmp);
    out << text;
    if (!out) throw std::runtime_error(fmt::format("cannot write {}", tmp));
  }
  fs::rename(tmp, path);
}

std::string duration_text(double seconds) {
  if (!(seconds >= 0) || seconds > 1e8) return "n/a";
  const auto s = static_cast<long long>(seconds + 0.5);
  if (s < 60) return fmt::format("{}s", s);
  if (s < 3600) return fmt::format("{}m{:02d}s", s / 60, s % 60);
  return fmt::format("{}h{:02d}m", s / 3600, (s % 3600) / 60);
}

// The last non-empty line of a log (a job's progress line).
std::string last_line(const std::string& path) {
  std::ifstream in(path, std::ios::binary | std::ios::ate);
  if (!in) return "";
  const std::streamoff size = in.tellg();
  const std::streamoff from = std::max<std::streamoff>(0, size - 4096);
  in.seekg(from);
  std::string tail((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  for (char& c : tail)
    if (c == '\r') c = '\n';
  while (!tail.empty() && tail.back() == '\n') tail.pop_back();
  const auto at = tail.rfind('\n');
  std::string line = at == std::string::npos ? tail : tail.substr(at + 1);
  if (line.size() > 150) line = line.substr(0, 147) + "...";
  return line;
}

std::string self_executable() {
  std::error_code ec;
  const fs::path p = fs::read_symlink("/proc/self/exe", ec);
  if (ec) throw std::runtime_error("cannot find the grainlab executable (/proc/self/exe)");
  return p.string();
}

// Starts `argv` with stdout and stderr appended to `log`.
pid_t spawn_logged(const std::vector<std::string>& args, const std::string& log) {
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, 1, log.c_str(), O_WRONLY | O_CREAT | O_APPEND, 0644);
  posix_spawn_file_actions_adddup2(&actions, 1, 2);
  std::vector<std::string> copy = args;
  std::vector<char*> argv;
  for (auto& a : copy) argv.push_back(a.data());
  argv.push_back(nullptr);
  pid_t pid = 0;
  const int e = posix_spawn(&pid, argv[0], &actions, nullptr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&actions);
  if (e != 0) throw std::runtime_error(fmt::format("cannot start {}: {}", argv[0], std::strerror(e)));
  return pid;
}

// An advisory lock on the study directory for the life of the process.
void lock_study_directory(const std::string& dir) {
  const std::string path = dir + "/study.lock";
  const int fd = ::open(path.c_str(), O_RDWR | O_CREAT, 0644);
  if (fd < 0) throw std::runtime_error(fmt::format("cannot open {}: {}", path, std::strerror(errno)));
  if (::flock(fd, LOCK_EX | LOCK_NB) != 0)
    throw std::runtime_error(fmt::format("{} is in use by another grainlab study process", dir));
  // Kept open (and locked) until the process exits.
}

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
      }
    previous_wall_ = stored_.value("wall_seconds", 0.0);
  }

  int run();

 private:
  struct Running { pid_t pid; std::size_t job; Clock::time_point start; };
  int index_of(const std::string& name) const {
    for (std::size_t k = 0; k < spec_.jobs.size(); ++k)
      if (spec_.jobs[k].name == name) return static_cast<int>(k);
    return -1;
  }
  std::string run_dir(std::size_t k) const { return dir_ + "/runs/" + spec_.jobs[k].name; }
  std::string log_path(std::size_t k) const { return dir_ + "/logs/" + spec_.jobs[k].name + ".log"; }
  void start(std::size_t k);
  void finished(const Running& r, int code);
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
  Clock::time_point start_ = Clock::now();
  double previous_wall_ = 0.0;
};

void StudyRun::start(std::size_t k) {
  const StudyJob& job = spec_.jobs[k];
  const std::string run = run_dir(k);
  std::vector<std::string> args;
  std::error_code ec;
  if (fs::exists(run + "/checkpoints", ec) && !fs::is_empty(run + "/checkpoints", ec)) {
    args = {self_, "resume", run};
  } else {
    fs::remove_all(run, ec);  // the study's own directory of a job that never reached a checkpoint
    args = {self_, "run", dir_ + "/jobs/" + job.name + ".toml", "-o", run};
  }
  {
    std::ofstream log(log_path(k), std::ios::app);
    log << fmt::format("=== grainlab study: {} {} ({})\n", args[1], job.name, job_kind_name(job.kind));
  }
  running_.push_back({spawn_logged(args, log_path(k)), k, Clock::now()});
  states_[k].status = "running";
  ++states_[k].sessions;
  if (!options_.quiet) fmt::print("study: started {} ({}{})\n", job.name, job_kind_name(job.kind), args[1] == "resume" ? ", resumed" : "");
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
                 log_path(r.job), last_line(log_path(r.job)));
  }
  std::fflush(stdout);
  // A failed job does not start its dependants.
  if (s.status == "failed")
    for (std::size_t k = 0; k < spec_.jobs.size(); ++k)
      if (spec_.jobs[k].depends_on == static_cast<int>(r.job)) states_[k].status = "blocked";
}

void StudyRun::save() const {
  nlohmann::json j = stored_;
  j["wall_seconds"] = previous_wall_ + seconds_since(start_);
  j["jobs"] = nlohmann::json::array();
  for (std::size_t k = 0; k < spec_.jobs.size(); ++k) {
    const StudyJob& job = spec_.jobs[k];
    j["jobs"].push_back({{"name", job.name},
                         {"kind", job_kind_name(job.kind)},
                         {"specimen", job.specimen},
                         {"depends_on", job.depends_on >= 0 ? nlohmann::json(spec_.jobs[job.depends_on].name) : nlohmann::json()},
                         {"held_q_kPa", job.kind == StudyJob::Kind::test ? nlohmann::json(job.held_q_kPa) : nlohmann::json()},
                         {"status", states_[k].status},
                         {"exit_code", states_[k].exit_code},
                         {"wall_seconds", states_[k].wall_seconds},
                         {"sessions", states_[k].sessions},
                         {"run_directory", "runs/" + job.name}});
  }
  write_file_atomically(dir_ + "/study.json", j.dump(2) + "\n");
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
    fmt::print("  {:<24} {}\n", spec_.jobs[r.job].name, last_line(log_path(r.job)));
  std::fflush(stdout);
}

int StudyRun::write_report() const {
  if (options_.report_script.empty()) return 0;
  std::vector<std::string> args{"/usr/bin/python3", options_.report_script, dir_};
  if (!options_.report_path.empty()) args.insert(args.end(), {"-o", options_.report_path});
  std::fflush(stdout);
  const pid_t pid = spawn_logged(args, dir_ + "/logs/report.log");
  int status = 0;
  while (waitpid(pid, &status, 0) < 0)
    if (errno != EINTR) return 1;
  const int code = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
  if (code != 0) fmt::print(stderr, "study: the report failed (exit {}); see {}/logs/report.log\n", code, dir_);
  else if (!options_.quiet) fmt::print("study: report {}\n", options_.report_path.empty() ? dir_ + "/report/reproduction.md" : options_.report_path);
  return code == 0 ? 0 : 1;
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
      fmt::print(stderr, "study interrupted (signal {}): every running job stopped at its checkpoint (a preparation after\n"
                         "its last finished compaction trial).\n"
                         "resume with: grainlab study {} -o {} --resume\n", signal, spec_.file, dir_);
      return 3;
    }
    for (std::size_t r = 0; r < running_.size();) {
      int status = 0;
      const pid_t pid = waitpid(running_[r].pid, &status, WNOHANG);
      if (pid == running_[r].pid) {
        finished(running_[r], WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status));
        running_.erase(running_.begin() + static_cast<long>(r));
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

bool is_study_directory(const std::string& directory) { return fs::is_regular_file(directory + "/study.json"); }

int run_study(const std::string& file, const std::string& directory, StudyRunOptions options) {
  std::error_code ec;
  fs::create_directories(directory, ec);
  if (ec) throw std::runtime_error(fmt::format("cannot create study directory {}: {}", directory, ec.message()));
  const std::string dir = fs::absolute(directory).lexically_normal().string();
  lock_study_directory(dir);
  const bool exists = is_study_directory(dir);
  if (exists && !options.resume)
    throw ConfigError(fmt::format("{} already holds a study: continue it with 'grainlab study {} -o {} --resume' "
                                  "(or 'grainlab resume {}'), or choose another directory", directory, file, directory,
                                  directory));
  if (!exists && options.resume) throw ConfigError(fmt::format("{}: no study to resume (no study.json)", directory));
  nlohmann::json stored;
  if (exists) {
    stored = nlohmann::json::parse(read_file(dir + "/study.json"));
    // The study as it was started: the same variant, size and threads.
    const nlohmann::json& o = stored.at("options");
    options.study.variant = o.value("variant", "");
    options.study.particles = o.at("particles").is_null() ? std::nullopt : std::optional<long long>(o.at("particles").get<long long>());
    options.study.threads_per_job = o.value("threads_per_job", 0);
    if (options.study.jobs <= 0) options.study.jobs = o.value("jobs", 1);
  }
  if (options.study.jobs <= 0) options.study.jobs = 1;
  if (options.study.threads_per_job <= 0)
    options.study.threads_per_job = std::max(1u, std::thread::hardware_concurrency() / static_cast<unsigned>(options.study.jobs));
  const StudySpec spec = load_study(file, options.study, dir);
  for (const char* sub : {"jobs", "logs", "runs"}) fs::create_directories(dir + "/" + sub);
  for (const StudyJob& job : spec.jobs) {
    const std::string path = dir + "/jobs/" + job.name + ".toml";
    if (exists && fs::exists(path) && read_file(path) != job.protocol_text)
      throw ConfigError(fmt::format("{}: job '{}' differs from the one this study started with ({}); a resumed study "
                                    "must run the same jobs: restore the study file or start a new directory",
                                    file, job.name, path));
    if (!exists || !fs::exists(path)) write_file_atomically(path, job.protocol_text);
  }
  if (!exists) {
    fs::copy_file(file, dir + "/study.toml", fs::copy_options::overwrite_existing);
    stored["study_file"] = fs::absolute(file).string();
    stored["title"] = spec.title;
    stored["options"] = {{"variant", options.study.variant},
                         {"particles", options.study.particles ? nlohmann::json(*options.study.particles) : nlohmann::json()},
                         {"threads_per_job", options.study.threads_per_job},
                         {"jobs", options.study.jobs}};
  }
  if (!options.quiet)
    fmt::print("study {}: {} jobs ({} side by side, {} threads each) in {}\n", spec.title.empty() ? file : spec.title,
               spec.jobs.size(), options.study.jobs, options.study.threads_per_job, dir);
  std::fflush(stdout);
  StudyRun run(spec, dir, options, stored);
  return run.run();
}

int resume_study(const std::string& directory, StudyRunOptions options) {
  const std::string file = directory + "/study.toml";  // the copy taken at the start
  options.resume = true;
  return run_study(file, directory, options);
}

}  // namespace grainlab
