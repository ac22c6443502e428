#include "study/study_job.hpp"

#include <signal.h>
#include <sys/wait.h>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fmt/format.h>
#include <fstream>
#include <optional>
#include <thread>

#include "io/run_directory.hpp"
#include "io/toml_reader.hpp"
#include "study/study_files.hpp"
#include "util/interrupt.hpp"

namespace grainlab {

namespace fs = std::filesystem;

void wait_for_earlier_writer(const std::string& run, const std::string& name) {
  std::string holder = run_directory_holder(run);
  if (holder.empty()) return;
  fmt::print("study: {}: its run directory is held by pid {} (a job of an earlier session, stopping at its "
             "checkpoint): waiting for it\n", name, holder);
  std::fflush(stdout);
  const auto until = std::chrono::steady_clock::now() + std::chrono::seconds(kEarlierWriterWaitSeconds);
  while (!(holder = run_directory_holder(run)).empty()) {
    if (interrupt_signal().load() != 0)
      throw Interrupted{interrupt_signal().load(), "", fmt::format("while waiting for pid {} to leave {}", holder, run)};
    if (std::chrono::steady_clock::now() > until)
      throw std::runtime_error(fmt::format("study job {}: {} is still held by pid {} after {} s; stop that process "
                                           "(kill -TERM {}: it checkpoints) and resume the study", name, run, holder,
                                           kEarlierWriterWaitSeconds, holder));
    std::this_thread::sleep_for(std::chrono::milliseconds(200));
  }
}

std::vector<std::string> study_job_command(const std::string& study_dir, const StudyJob& job, const std::string& self) {
  const std::string run = study_dir + "/runs/" + job.name;
  // The specimens share one compaction-trial cache (lab/compaction_trial_cache.hpp).
  std::vector<std::string> cache;
  if (job.kind == StudyJob::Kind::preparation) cache = {"--trial-cache", study_dir + "/trials"};
  // A process of an earlier session may still hold the run directory (it stops at its
  // checkpoint when its study dies: spawn_logged); its checkpoint is looked for once it is gone.
  wait_for_earlier_writer(run, job.name);
  std::vector<std::string> command;
  std::error_code ec;
  if (fs::exists(run + "/checkpoints", ec) && !fs::is_empty(run + "/checkpoints", ec)) {
    command = {self, "resume", run};
  } else {
    // A run that never reached a checkpoint starts again; `run --overwrite` removes its files
    // under the run directory's lock, so that two writers can never meet in it.
    command = {self, "run", "jobs/" + job.name + ".toml", "-o", run, "--overwrite"};
  }
  command.insert(command.end(), cache.begin(), cache.end());
  return command;
}

std::vector<std::string> missing_job_outputs(const std::string& study_dir, const StudyJob& job) {
  std::vector<std::string> names{"summary.json", "series.csv"};
  if (job.kind == StudyJob::Kind::preparation) names.push_back("consolidated.state");
  std::vector<std::string> missing;
  std::error_code ec;
  for (const std::string& n : names)
    if (!fs::is_regular_file(study_dir + "/runs/" + job.name + "/" + n, ec)) missing.push_back("runs/" + job.name + "/" + n);
  return missing;
}

StudySpec load_started_study(const std::string& study_dir) {
  const nlohmann::json state = read_study_state(study_dir);
  const nlohmann::json& o = state.at("options");
  StudyOptions options;
  options.variant = o.value("variant", "");
  if (!o.at("particles").is_null()) options.particles = o.at("particles").get<long long>();
  options.threads_per_job = o.value("threads_per_job", 0);
  options.jobs = o.value("jobs", 1);
  return load_study(study_dir + "/study.toml", options);
}

namespace {

nlohmann::json* job_entry(nlohmann::json& state, const std::string& name) {
  if (!state.contains("jobs")) return nullptr;
  for (auto& j : state["jobs"])
    if (j.value("name", "") == name) return &j;
  return nullptr;
}

}  // namespace

int run_study_job(const std::string& directory, const std::string& name) {
  const std::string dir = fs::absolute(directory).lexically_normal().string();
  if (!fs::is_regular_file(dir + "/study.json")) throw ConfigError(fmt::format("{}: no study here (no study.json)", directory));
  // A job that Slurm starts while its submission is still submitting the others waits for it.
  lock_study_directory(dir, /*exclusive=*/false, /*wait_seconds=*/120.0);
  const StudySpec spec = load_started_study(dir);
  const StudyJob* job = nullptr;
  for (const StudyJob& j : spec.jobs)
    if (j.name == name) job = &j;
  if (!job) throw ConfigError(fmt::format("{}: the study has no job named '{}'", directory, name));
  nlohmann::json state = read_study_state(dir);
  if (const nlohmann::json* entry = job_entry(state, name); entry && entry->value("status", "") == "done") {
    const std::vector<std::string> missing = missing_job_outputs(dir, *job);
    if (missing.empty()) {
      fmt::print("study job {}: already done\n", name);
      return 0;
    }
    fmt::print("study job {}: done before, but {} is gone: running it again\n", name, missing.front());
  }
  if (job->depends_on >= 0) {
    const std::string& specimen_job = spec.jobs[job->depends_on].name;
    const nlohmann::json* entry = job_entry(state, specimen_job);
    if (!entry || entry->value("status", "") != "done" || !missing_job_outputs(dir, spec.jobs[job->depends_on]).empty())
      throw std::runtime_error(fmt::format("study job {}: its specimen ({}) is not prepared", name, specimen_job));
  }

  const std::string log = dir + "/logs/" + name + ".log";
  const std::vector<std::string> args = study_job_command(dir, *job, self_executable());
  const char* cluster_job = std::getenv("SLURM_JOB_ID");
  {
    std::ofstream out(log, std::ios::app);
    out << fmt::format("=== grainlab study: {} {} ({}){}\n", args[1], name, job_kind_name(job->kind),
                       cluster_job ? fmt::format(", Slurm job {}", cluster_job) : "");
  }
  const double started = epoch_seconds();
  update_study_state(dir, [&](nlohmann::json& s) {
    if (nlohmann::json* e = job_entry(s, name)) {
      (*e)["status"] = "running";
      (*e)["sessions"] = e->value("sessions", 0) + 1;
      if (!e->contains("started_at") || (*e)["started_at"].is_null()) (*e)["started_at"] = started;
      if (cluster_job) (*e)["slurm_job_id"] = cluster_job;
    }
  });
  fmt::print("study job {}: {} ({})\n", name, args[1] == "resume" ? "resumed from its checkpoint" : "started", log);
  std::fflush(stdout);

  const pid_t pid = spawn_logged(args, log, dir);
  bool passed_on = false;
  int code = -1;
  for (;;) {
    int status = 0;
    const pid_t done = waitpid(pid, &status, WNOHANG);
    if (done == pid) {
      code = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
      break;
    }
    if (!passed_on && interrupt_signal().load() != 0) {
      ::kill(pid, SIGTERM);  // the job finishes its step, writes its checkpoint and exits 3
      passed_on = true;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
  }
  const double finished = epoch_seconds();
  const std::string status = code == 0 ? "done" : code == 3 ? "interrupted" : "failed";
  update_study_state(dir, [&](nlohmann::json& s) {
    if (nlohmann::json* e = job_entry(s, name)) {
      (*e)["status"] = status;
      (*e)["exit_code"] = code;
      (*e)["wall_seconds"] = e->value("wall_seconds", 0.0) + (finished - started);
      (*e)["finished_at"] = finished;
    }
  });
  if (code == 0) fmt::print("study job {}: done ({})\n", name, duration_text(finished - started));
  else if (code == 3) fmt::print("study job {}: stopped at its checkpoint; run it again to resume\n", name);
  else fmt::print(stderr, "study job {}: failed (exit {}); its log: {}\n  {}\n", name, code, log, last_log_line(log));
  return code;
}

}  // namespace grainlab
