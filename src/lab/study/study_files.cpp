#include "lab/study/study_files.hpp"

#include <fcntl.h>
#include <spawn.h>
#include <sys/file.h>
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

// Starts `args` with the file actions given; search_path: look the program up on PATH.
int spawn(const std::vector<std::string>& args, posix_spawn_file_actions_t& actions, bool search_path, pid_t& pid) {
  std::vector<std::string> copy = args;
  std::vector<char*> argv;
  for (auto& a : copy) argv.push_back(a.data());
  argv.push_back(nullptr);
  const int e = (search_path ? posix_spawnp : posix_spawn)(&pid, argv[0], &actions, nullptr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&actions);
  return e;
}

}  // namespace

pid_t spawn_logged(const std::vector<std::string>& args, const std::string& log) {
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, 1, log.c_str(), O_WRONLY | O_CREAT | O_APPEND, 0644);
  posix_spawn_file_actions_adddup2(&actions, 1, 2);
  pid_t pid = 0;
  const int e = spawn(args, actions, false, pid);
  if (e != 0) throw std::runtime_error(fmt::format("cannot start {}: {}", args.at(0), std::strerror(e)));
  return pid;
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
  return nlohmann::json::parse(read_text_file(study_dir + "/study.json"));
}

void update_study_state(const std::string& study_dir, const std::function<void(nlohmann::json&)>& change) {
  const int fd = open_lock_file(study_dir + "/study.json.lock");
  while (::flock(fd, LOCK_EX) != 0)
    if (errno != EINTR) {
      ::close(fd);
      throw std::runtime_error(fmt::format("cannot lock {}/study.json.lock: {}", study_dir, std::strerror(errno)));
    }
  try {
    nlohmann::json state = fs::exists(study_dir + "/study.json") ? read_study_state(study_dir) : nlohmann::json::object();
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
