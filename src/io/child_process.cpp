#include "io/child_process.hpp"

#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fmt/format.h>
#include <stdexcept>

extern char** environ;

namespace grainlab {

namespace fs = std::filesystem;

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

int run_foreground(const std::vector<std::string>& args) {
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  pid_t pid = 0;
  const int e = spawn(args, actions, false, pid);
  if (e != 0) throw std::runtime_error(fmt::format("cannot run {}: {}", args.at(0), std::strerror(e)));
  return wait_for_exit(pid);
}

}  // namespace grainlab
