#pragma once
// How a study's jobs are submitted to Slurm (docs/cluster.md): the study file's [slurm] table,
// each key overridden by its command-line option.
#include <optional>
#include <string>
#include <vector>

namespace grainlab {

struct SlurmSettings {
  std::string partition;                // "" = the cluster's default partition
  std::string account;                  // "" = the user's default account
  std::string time_limit;               // Slurm's format ("90", "4:00:00", "1-12:00:00"); "" = the partition's
  int cpus_per_job = 1;                 // --cpus-per-task of every job, and its OpenMP threads
  std::vector<std::string> sbatch_lines;  // further sbatch options, e.g. "--mem=8G", "--qos=long"
  int signal_seconds = 300;             // SIGTERM this long before the time limit: checkpoint, requeue
  int max_restarts = 20;                // requeues of one job before it is reported failed
};

// The same settings with every field given in `overrides` (options from the command line).
struct SlurmOverrides {
  std::optional<std::string> partition, account, time_limit;
  std::optional<int> cpus_per_job, signal_seconds, max_restarts;
  std::vector<std::string> sbatch_lines;  // appended to the study file's
};

// Minutes in a Slurm time limit, or nullopt where `text` is not one of Slurm's forms
// (minutes, minutes:seconds, hours:minutes:seconds, days-hours, days-hours:minutes,
// days-hours:minutes:seconds; sbatch(1) --time).
std::optional<double> slurm_time_limit_minutes(const std::string& text);

}  // namespace grainlab
