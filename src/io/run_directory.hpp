#pragma once
// The run directory of `grainlab run` and `grainlab resume` (docs/runs.md): what grainlab
// writes there, the advisory lock that keeps a second process out, the refusal to start a new
// run over an earlier one (or, with --overwrite, the removal of the earlier run's own files,
// never anything else), the write probe before any work, and run ids.
#include <cstddef>
#include <memory>
#include <string>
#include <vector>

namespace grainlab {

// The lock file: flock(2) on it, held for the life of the process; it holds the owner's pid.
inline constexpr const char* kLockFileName = "grainlab.lock";

// Every name a run writes at the top of its directory (files and folders), save states of
// stages excepted. A stage's save_state may not take one of them.
const std::vector<std::string>& run_directory_names();

// The longest save_state name: NAME_MAX (255) less the ".tmp" it is first written under.
inline constexpr std::size_t kMaxSaveStateNameBytes = 251;

// Why `name` cannot be a stage's save_state ("" if it can): a plain file name (no '/', not
// empty, no "..", not starting with '.'), ending in ".state", not one of run_directory_names().
std::string save_state_name_problem(const std::string& name);

// The pid of the process that holds DIR's lock, or "" when none does (no lock file, or nobody
// holds it). Takes no lock itself: what a caller learns may change at once, so it serves to wait
// for an earlier writer, never to decide that a directory is free to write in.
std::string run_directory_holder(const std::string& directory);

// An exclusive advisory lock on DIR/grainlab.lock (released when the object dies, or by the
// kernel when the process dies, even by SIGKILL). Throws std::runtime_error "DIR is in use by
// another grainlab process (pid N)" when another process holds it, ConfigError when the lock
// file cannot be created (the directory is not writable).
class RunDirectoryLock {
 public:
  explicit RunDirectoryLock(const std::string& directory);
  ~RunDirectoryLock();
  RunDirectoryLock(const RunDirectoryLock&) = delete;
  RunDirectoryLock& operator=(const RunDirectoryLock&) = delete;
  // True when this process created the lock file (it was not there before).
  bool created() const { return created_; }

 private:
  int fd_ = -1;
  bool created_ = false;
};

struct NewRunDirectory {
  std::unique_ptr<RunDirectoryLock> lock;
  std::vector<std::string> removed;  // the earlier run's files and folders removed by --overwrite
  std::vector<std::string> kept;     // folders kept because they hold files grainlab did not write
};

// Prepares DIR for a new run, before any work: creates it, takes the lock, refuses it (ConfigError
// naming the choices) when it holds an earlier run (manifest.json, protocol.toml, series.csv,
// summary.json, consolidated.state or checkpoints/) unless `overwrite` (then removes that run's own
// files and folders first, nothing else), and checks that a file can be written there.
// `inputs`: the files the run reads (its protocol, its start state); one that lies in DIR under a
// name the run writes (its own files, `written`: its stages' save states) or that --overwrite
// removes is refused (ConfigError) before anything is removed.
NewRunDirectory open_new_run_directory(const std::string& directory, bool overwrite,
                                       const std::vector<std::string>& inputs = {},
                                       const std::vector<std::string>& written = {});

// What in DIR marks an earlier run (the names found, empty if none).
std::vector<std::string> earlier_run_markers(const std::string& directory);

// A fresh run id: 16 hex digits from /dev/urandom (time and pid if that is unreadable).
std::string new_run_id();

}  // namespace grainlab
