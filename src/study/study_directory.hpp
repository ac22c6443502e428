#pragma once
// A study directory, opened for a run (study/study_runner.hpp) or a submission to a
// cluster (study/slurm_submit.hpp): created on the first start, refused when it already
// holds a study and --resume was not given, or when the study file no longer makes the jobs it
// started with. The layout:
//   study.toml        the study file as given      study.json   each job's state and times
//   jobs/NAME.toml    each job's protocol            runs/NAME/   each job's run directory
//   logs/NAME.log     each job's console output      report/      the report and its figures
//   slurm/            job scripts and submissions (a study run by Slurm)
#include <string>

#include <nlohmann/json.hpp>

#include "study/study_spec.hpp"

namespace grainlab {

struct OpenedStudy {
  StudySpec spec;
  std::string directory;  // absolute
  bool resumed = false;   // the directory held this study already
  StudyOptions options;   // as the study was started (variant, size, threads, jobs)
};

// `scheduler` ("local" or "slurm") is recorded on the first start; `exclusive` takes the
// directory's lock for the life of the process (a local run; a submission takes it too, so
// that it never races a local run).
OpenedStudy open_study(const std::string& file, const std::string& directory, StudyOptions options, bool resume,
                       const std::string& scheduler);

bool is_study_directory(const std::string& directory);
// A directory that held a study (its study.toml copy or jobs/) but has no study.json:
// readers then say that study.json is missing, not that this is no run directory.
bool holds_study_remains(const std::string& directory);

}  // namespace grainlab
