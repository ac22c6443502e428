#pragma once
// One job of a study, run in the foreground: what a cluster's job script runs
// (`grainlab study DIR --job NAME`, study/slurm_submit.hpp). The job's own run directory,
// log and protocol are the ones the local runner uses; its entry in study.json is updated under
// the study.json lock, so jobs running side by side on a cluster never lose each other's.
#include <string>
#include <vector>

#include "study/study_spec.hpp"

namespace grainlab {

// How long a job waits for an earlier session's process to leave its run directory.
inline constexpr int kEarlierWriterWaitSeconds = 600;

// Waits until no process holds the run directory `run` (its lock, io/run_directory.hpp);
// throws after kEarlierWriterWaitSeconds, Interrupted on SIGINT/SIGTERM.
void wait_for_earlier_writer(const std::string& run, const std::string& name);

// The command that runs (or resumes, where it has a checkpoint) a job of the study in
// `study_dir` with the grainlab executable `self`, to be started in `study_dir` (its protocol's
// paths are relative to it: a study directory can be moved). A run directory that never
// reached a checkpoint is started again with --overwrite. Waits first for an earlier session's
// process to leave the run directory.
std::vector<std::string> study_job_command(const std::string& study_dir, const StudyJob& job, const std::string& self);

// The outputs a finished job leaves in its run directory that are no longer there (summary.json,
// series.csv; a preparation's consolidated.state): a job marked done with any missing is run
// again.
std::vector<std::string> missing_job_outputs(const std::string& study_dir, const StudyJob& job);

// The study as it was started in `study_dir` (its copy of the study file, its variant, size
// and threads).
StudySpec load_started_study(const std::string& study_dir);

// Runs job `name` of the study in `study_dir` to its end. SIGINT/SIGTERM are passed on: the
// job stops at its checkpoint. Returns the job's exit code (0 done, 3 interrupted and
// resumable, else failed); 0 at once for a job already done.
int run_study_job(const std::string& study_dir, const std::string& name);

}  // namespace grainlab
