#pragma once
// A parameter study as data: specimens prepared once and tests branched from their saved
// states (docs/study-reference.md). Read from TOML and turned into jobs, each an ordinary
// protocol file with its own run directory, so that every job can also be run, resumed and
// plotted by hand.
#include <optional>
#include <string>
#include <vector>

#include <toml++/toml.h>

#include "study/slurm_settings.hpp"

namespace grainlab {

struct StudyOptions {
  std::string variant;                  // "" = none; else [variants.NAME] merged over the study
  std::optional<long long> particles;   // overrides protocol.specimen.particles
  int threads_per_job = 0;              // 0: the study file's, else all cores / jobs
  int jobs = 0;                         // side by side (0: as the study was started, else 1)
};

struct StudyJob {
  std::string name;
  enum class Kind { preparation, test } kind = Kind::preparation;
  std::string specimen;       // the specimen's name (its preparation job for a test)
  int depends_on = -1;        // index of the job that must finish first (-1: none)
  double held_q_kPa = 0.0;    // tests: the q sheared to and held
  std::string protocol_text;  // the job's protocol file
};

struct StudySpec {
  std::string file;
  std::string title;
  std::vector<StudyJob> jobs;  // preparations first, in file order, then the tests
  SlurmSettings slurm;         // [slurm]: how the jobs go to a Slurm cluster (--slurm)
};

// Reads and validates a study. Its jobs run in the study directory, and test protocols start
// from the preparations' saved states named relative to it (runs/prepare-NAME/consolidated.state),
// so that a study directory can be moved. Every generated protocol is checked with the
// protocol reader, and every preparation's size with the run's limits, before anything runs;
// errors name the study file, the job and the key.
StudySpec load_study(const std::string& file, const StudyOptions& options);

const char* job_kind_name(StudyJob::Kind kind);

}  // namespace grainlab
