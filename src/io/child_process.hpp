#pragma once
// Child processes: this grainlab again (a study's jobs), Python scripts (figures, reports) and
// Slurm's commands, started with posix_spawn, their output into a log, to us or captured.
#include <sys/types.h>

#include <string>
#include <vector>

namespace grainlab {

// This grainlab executable (/proc/self/exe): the study runs its jobs with the same build.
std::string self_executable();
// Starts `args` with stdout and stderr appended to `log`, in `working_directory` when given.
// A grainlab child is told to stop with its parent (kStopWithParentVariable): if this process
// dies, even by SIGKILL, the child receives SIGTERM and stops at its checkpoint, so that no
// orphan writes on in a run directory that a resumed study will take up.
pid_t spawn_logged(const std::vector<std::string>& args, const std::string& log,
                   const std::string& working_directory = "");

// The environment variable that carries the parent's pid to a child grainlab
// (apply_stop_with_parent, in the child's main).
inline constexpr const char* kStopWithParentVariable = "GRAINLAB_STOP_WITH_PARENT";

// In a grainlab started by spawn_logged: asks the kernel for SIGTERM when the parent dies
// (prctl PR_SET_PDEATHSIG), and raises it at once if the parent is already gone.
void apply_stop_with_parent();
// Runs `args` (searched on PATH) to its end: its exit code (127 when it cannot start) and its
// standard output; its standard error goes to ours.
struct CommandResult { int exit_code; std::string output; };
CommandResult run_captured(const std::vector<std::string>& args);
// Waits for `pid`; its exit code, or 128 + the signal that ended it.
int wait_for_exit(pid_t pid);

// Runs `args` in the foreground (our standard output and error) to its end: its exit code,
// 128 + the signal that ended it; std::runtime_error when it cannot start.
int run_foreground(const std::vector<std::string>& args);

}  // namespace grainlab
