#pragma once
// `grainlab study`: runs a study's jobs (study/study_spec.hpp) side by side, each as its
// own `grainlab run` process with its own run directory, log and threads; tests start when
// their specimen is prepared, in the study directory of study/study_directory.hpp.
// Ctrl-C or SIGTERM stops every job at a checkpoint; `--resume` (or `grainlab resume DIR`)
// continues unfinished jobs from their checkpoints and skips finished ones.
#include <string>

#include "study/study_directory.hpp"
#include "study/study_spec.hpp"

namespace grainlab {

struct StudyRunOptions {
  StudyOptions study;
  bool resume = false;
  std::string report_path;         // "" = DIR/report/reproduction.md
  std::string report_script;       // the report generator (scripts/study_report.py); "" = no report
  double progress_seconds = 10.0;  // between status lines
  bool quiet = false;
};

// Runs the report generator (scripts/study_report.py) on a finished study: 0 written, 1 failed
// (its output in DIR/logs/report.log).
int write_study_report(const std::string& study_dir, const std::string& script, const std::string& report_path,
                       bool quiet);

// `grainlab study DIR --report-only`: the report of a study whose jobs have all finished
// (here or on a cluster: then the study's wall-clock time is its first job's start to its last
// job's end).
int report_study(const std::string& study_dir, const StudyRunOptions& options);

// Returns the exit code: 0 all jobs finished and the report written, 1 a job failed, 3
// interrupted (resumable).
int run_study(const std::string& file, const std::string& directory, StudyRunOptions options);

// Resumes the study in `directory` with the study options it was started with (jobs side by
// side: options.study.jobs if > 0, else as before); the report options are taken from `options`.
int resume_study(const std::string& directory, StudyRunOptions options);

}  // namespace grainlab
