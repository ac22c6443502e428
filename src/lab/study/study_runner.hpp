#pragma once
// `grainlab study`: runs a study's jobs (lab/study/study_spec.hpp) side by side, each as its
// own `grainlab run` process with its own run directory, log and threads; tests start when
// their specimen is prepared. The study directory holds:
//   study.toml        the study file as given      study.json   each job's state and times
//   jobs/NAME.toml    each job's protocol            runs/NAME/   each job's run directory
//   logs/NAME.log     each job's console output      report/      the report and its figures
// Ctrl-C or SIGTERM stops every job at a checkpoint; `--resume` (or `grainlab resume DIR`)
// continues unfinished jobs from their checkpoints and skips finished ones.
#include <string>

#include "lab/study/study_spec.hpp"

namespace grainlab {

struct StudyRunOptions {
  StudyOptions study;
  bool resume = false;
  std::string report_path;         // "" = DIR/report/reproduction.md
  std::string report_script;       // the report generator (scripts/study_report.py); "" = no report
  double progress_seconds = 10.0;  // between status lines
  bool quiet = false;
};

// Returns the exit code: 0 all jobs finished and the report written, 1 a job failed, 3
// interrupted (resumable).
int run_study(const std::string& file, const std::string& directory, StudyRunOptions options);

// True when `directory` holds a study (study.json).
bool is_study_directory(const std::string& directory);
// Resumes the study in `directory` with the study options it was started with (jobs side by
// side: options.study.jobs if > 0, else as before); the report options are taken from `options`.
int resume_study(const std::string& directory, StudyRunOptions options);

}  // namespace grainlab
