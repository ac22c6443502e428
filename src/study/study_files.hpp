#pragma once
// What the study's runners share: its files (read, written atomically, the last line of a
// log, the job status file study.json under a lock); its processes are io/child_process.hpp's.
#include <sys/types.h>

#include <functional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "io/child_process.hpp"

namespace grainlab {

std::string read_text_file(const std::string& path);
// Written to PATH.tmp, then renamed: a reader sees the old file or the new one, never a part.
void write_file_atomically(const std::string& path, const std::string& text);
// The last non-empty line of a log (a job's progress line), at most 150 characters.
std::string last_log_line(const std::string& path);
// "42s", "3m05s", "2h10m"; "n/a" when unknown.
std::string duration_text(double seconds);
// Seconds since the epoch (the start and end stamps of jobs run by a cluster).
double epoch_seconds();

// study.json, read and changed under an exclusive lock (study.json.lock) so that jobs run by a
// cluster, each its own process, update their own entries without losing the others'.
void update_study_state(const std::string& study_dir, const std::function<void(nlohmann::json&)>& change);
// Throws std::runtime_error naming study.json and what is wrong with it when it is missing,
// not JSON, or lacks the keys every study has (options, jobs).
nlohmann::json read_study_state(const std::string& study_dir);

// The study directory's advisory lock (study.lock), held for the life of the process:
// exclusive for a local study run, shared for one job of a study run by a cluster. Throws
// when another process still holds it in the other mode after `wait_seconds`.
void lock_study_directory(const std::string& study_dir, bool exclusive, double wait_seconds = 0.0);

}  // namespace grainlab
