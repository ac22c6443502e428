#pragma once
// `grainlab study FILE -o DIR --slurm`: the study's jobs go to Slurm, which runs them with the
// dependencies right (docs/cluster.md). grainlab writes readable job scripts into DIR/slurm/
// and submits them with sbatch; it schedules nothing itself:
//   prepare-SPECIMEN.sbatch   one job per specimen still to prepare
//   tests-SPECIMEN.sbatch     a job array of the tests branched from it, --dependency=afterok on it
//   report.sbatch             the report, after all of them
//   submit.sh                 the sbatch calls in order (rerunnable by hand), submissions.json its job ids
// Each job script runs `grainlab study DIR --job NAME`; Slurm signals it signal_seconds before
// its time limit, the job writes its checkpoint and the script requeues it to resume.
#include <string>

#include "study/slurm_settings.hpp"
#include "study/study_spec.hpp"

namespace grainlab {

struct SlurmSubmission {
  StudyOptions study;             // variant, size (threads are the settings' cpus_per_job)
  SlurmOverrides overrides;       // from the command line, over the study file's [slurm]
  bool resume = false;            // submit the unfinished jobs of the study in the directory
  std::string report_script;      // scripts/study_report.py, run by the report job
  std::string report_path;        // "" = DIR/report/reproduction.md
};

// Writes the scripts and submits them; 0 when submitted. Refused (ConfigError) when jobs of an
// earlier submission are still queued or running.
int submit_study_to_slurm(const std::string& file, const std::string& directory, const SlurmSubmission& submission);

// `grainlab study DIR --status`: each job's state in study.json, its Slurm job and state (from
// sacct, else squeue) where the study went to Slurm, and its last progress line.
int print_study_status(const std::string& directory);

}  // namespace grainlab
