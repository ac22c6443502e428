#include "lab/study/study_files.hpp"

#include <fcntl.h>
#include <spawn.h>
#include <signal.h>
#include <sys/file.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstring>
#include <filesystem>
#include <fmt/format.h>
#include <fstream>
#include <sstream>
#include <stdexcept>

extern char** environ;

namespace grainlab {

namespace fs = std::filesystem;

std::string read_text_file(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error(fmt::format("cannot read {}", path));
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

std::string last_log_line(const std::string& path) {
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

std::string duration_text(double seconds) {
  if (!(seconds >= 0) || seconds > 1e8) return "n/a";
  const auto s = static_cast<long long>(seconds + 0.5);
  if (s < 60) return fmt::format("{}s", s);
  if (s < 3600) return fmt::format("{}m{:02d}s", s / 60, s % 60);
  return fmt::format("{}h{:02d}m", s / 3600, (s % 3600) / 60);
}

double epoch_seconds() {
  return std::chrono::duration<double>(std::chrono::system_clock::now().time_since_epoch()).count();
}

std::string self_executable() {
  std::error_code ec;
  const fs::path p = fs::read_symlink("/proc/self/exe", ec);
  if (ec) throw std::runtime_error("cannot find the grainlab executable (/proc/self/exe)");
  return p.string();
}

namespace {

// Starts `args` with the file actions given; search_path: look the program up on PATH;
// extra_environment: NAME=VALUE entries over ours.
int spawn(const std::vector<std::string>& args, posix_spawn_file_actions_t& actions, bool search_path, pid_t& pid,
          const std::vector<std::string>& extra_environment = {}) {
  std::vector<std::string> copy = args;
  std::vector<char*> argv;
  for (auto& a : copy) argv.push_back(a.data());
  argv.push_back(nullptr);
  std::vector<std::string> extra = extra_environment;
  std::vector<char*> envp;
  for (auto& e : extra) envp.push_back(e.data());
  for (char** e = environ; *e; ++e) {
    bool replaced = false;
    for (const std::string& x : extra) replaced = replaced || std::strncmp(*e, x.c_str(), x.find('=') + 1) == 0;
    if (!replaced) envp.push_back(*e);
  }
  envp.push_back(nullptr);
  const int e = (search_path ? posix_spawnp : posix_spawn)(&pid, argv[0], &actions, nullptr, argv.data(), envp.data());
  posix_spawn_file_actions_destroy(&actions);
  return e;
}

}  // namespace

pid_t spawn_logged(const std::vector<std::string>& args, const std::string& log, const std::string& working_directory) {
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  // The log is opened before the change of directory: `log` may be relative to ours.
  posix_spawn_file_actions_addopen(&actions, 1, log.c_str(), O_WRONLY | O_CREAT | O_APPEND | O_NOFOLLOW, 0644);
  posix_spawn_file_actions_adddup2(&actions, 1, 2);
  if (!working_directory.empty()) posix_spawn_file_actions_addchdir_np(&actions, working_directory.c_str());
  pid_t pid = 0;
  const int e = spawn(args, actions, false, pid, {fmt::format("{}={}", kStopWithParentVariable, ::getpid())});
  if (e != 0) throw std::runtime_error(fmt::format("cannot start {}: {}", args.at(0), std::strerror(e)));
  return pid;
}

void apply_stop_with_parent() {
  const char* parent = std::getenv(kStopWithParentVariable);
  if (!parent || !*parent) return;
  const long expected = std::strtol(parent, nullptr, 10);
  ::unsetenv(kStopWithParentVariable);  // not passed on to this process's own children
  ::prctl(PR_SET_PDEATHSIG, SIGTERM);
  if (::getppid() != static_cast<pid_t>(expected)) ::raise(SIGTERM);  // the parent died before the prctl
}

CommandResult run_captured(const std::vector<std::string>& args) {
  int pipe_fds[2];
  if (::pipe(pipe_fds) != 0) throw std::runtime_error(fmt::format("cannot create a pipe: {}", std::strerror(errno)));
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_adddup2(&actions, pipe_fds[1], 1);
  posix_spawn_file_actions_addclose(&actions, pipe_fds[0]);
  posix_spawn_file_actions_addclose(&actions, pipe_fds[1]);
  pid_t pid = 0;
  const int e = spawn(args, actions, true, pid);
  ::close(pipe_fds[1]);
  if (e != 0) {
    ::close(pipe_fds[0]);
    return {127, ""};
  }
  std::string output;
  char buffer[4096];
  for (;;) {
    const ssize_t n = ::read(pipe_fds[0], buffer, sizeof buffer);
    if (n > 0) output.append(buffer, static_cast<std::size_t>(n));
    else if (n == 0 || errno != EINTR) break;
  }
  ::close(pipe_fds[0]);
  return {wait_for_exit(pid), output};
}

int wait_for_exit(pid_t pid) {
  int status = 0;
  while (waitpid(pid, &status, 0) < 0)
    if (errno != EINTR) return 1;
  return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
}

namespace {

int open_lock_file(const std::string& path) {
  const int fd = ::open(path.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
  if (fd < 0) throw std::runtime_error(fmt::format("cannot open {}: {}", path, std::strerror(errno)));
  return fd;
}

}  // namespace

nlohmann::json read_study_state(const std::string& study_dir) {
  const std::string path = study_dir + "/study.json";
  std::error_code ec;
  if (!fs::exists(fs::symlink_status(path, ec)))
    throw std::runtime_error(fmt::format("{}: study.json is missing: this directory held a study (its study.toml, "
                                         "jobs/ or runs/ are here) but its job list is gone; start the study again in "
                                         "a new directory", study_dir));
  if (!fs::is_regular_file(fs::symlink_status(path, ec)))
    throw std::runtime_error(fmt::format("{}: not a regular file", path));
  nlohmann::json state;
  try {
    state = nlohmann::json::parse(read_text_file(path));
  } catch (const nlohmann::json::exception& e) {
    throw std::runtime_error(fmt::format("{}: damaged (not JSON: {}); a study's job list cannot be rebuilt from it: "
                                         "start the study again in a new directory", path, e.what()));
  }
  const auto problem = [&]() -> std::string {
    if (!state.is_object()) return "not a JSON object";
    if (!state.contains("options") || !state["options"].is_object()) return "no 'options' object";
    if (!state["options"].contains("particles")) return "no 'options.particles'";
    if (!state.contains("jobs") || !state["jobs"].is_array()) return "no 'jobs' array";
    for (const auto& j : state["jobs"])
      if (!j.is_object() || !j.contains("name") || !j["name"].is_string()) return "a job without a name";
    return "";
  }();
  if (!problem.empty())
    throw std::runtime_error(fmt::format("{}: damaged ({}); start the study again in a new directory", path, problem));
  return state;
}

void update_study_state(const std::string& study_dir, const std::function<void(nlohmann::json&)>& change) {
  const int fd = open_lock_file(study_dir + "/study.json.lock");
  while (::flock(fd, LOCK_EX) != 0)
    if (errno != EINTR) {
      ::close(fd);
      throw std::runtime_error(fmt::format("cannot lock {}/study.json.lock: {}", study_dir, std::strerror(errno)));
    }
  try {
    nlohmann::json state = fs::exists(study_dir + "/study.json")
                               ? nlohmann::json::parse(read_text_file(study_dir + "/study.json"), nullptr, false)
                               : nlohmann::json::object();
    if (state.is_discarded()) throw std::runtime_error(fmt::format("{}/study.json: damaged (not JSON)", study_dir));
    change(state);
    write_file_atomically(study_dir + "/study.json", state.dump(2) + "\n");
  } catch (...) {
    ::close(fd);
    throw;
  }
  ::close(fd);  // releases the lock
}

void lock_study_directory(const std::string& study_dir, bool exclusive, double wait_seconds) {
  const int fd = open_lock_file(study_dir + "/study.lock");
  bool locked = ::flock(fd, (exclusive ? LOCK_EX : LOCK_SH) | LOCK_NB) == 0;
  for (double waited = 0.0; !locked && waited < wait_seconds; waited += 0.2) {
    ::usleep(200000);
    locked = ::flock(fd, (exclusive ? LOCK_EX : LOCK_SH) | LOCK_NB) == 0;
  }
  if (!locked) {
    ::close(fd);
    throw std::runtime_error(exclusive ? fmt::format("{} is in use by another grainlab study process (a study run "
                                                     "here, or jobs of it running on a cluster)", study_dir)
                                       : fmt::format("{} is in use by a grainlab study running its jobs here", study_dir));
  }
  // Kept open (and locked) until the process exits.
}

}  // namespace grainlab
