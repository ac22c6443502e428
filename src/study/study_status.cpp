// `grainlab study DIR --status` (declared in study/slurm_submit.hpp).
#include <filesystem>
#include <fmt/format.h>
#include <map>
#include <sstream>

#include <nlohmann/json.hpp>

#include "io/toml_reader.hpp"
#include "study/slurm_submit.hpp"
#include "study/study_directory.hpp"
#include "study/study_files.hpp"
#include "study/study_job.hpp"

namespace grainlab {

namespace fs = std::filesystem;

namespace {

struct SlurmState { std::string state, elapsed; };

// Slurm's accounting (sacct) for `ids`, else the queue (squeue: pending and running jobs only).
std::map<std::string, SlurmState> slurm_states(const std::vector<std::string>& ids) {
  std::map<std::string, SlurmState> states;
  if (ids.empty()) return states;
  std::string list;
  for (const std::string& id : ids) list += (list.empty() ? "" : ",") + id;
  CommandResult r = run_captured({"sacct", "-n", "-P", "-X", "--format=JobID,State,Elapsed", "-j", list});
  const bool accounting = r.exit_code == 0;
  if (!accounting) r = run_captured({"squeue", "-h", "-o", "%i|%T|%M", "-j", list});
  std::istringstream lines(r.output);
  for (std::string line; std::getline(lines, line);) {
    std::istringstream fields(line);
    std::string id, state, elapsed;
    std::getline(fields, id, '|');
    std::getline(fields, state, '|');
    std::getline(fields, elapsed, '|');
    if (!id.empty()) states[id] = {state, elapsed};
  }
  return states;
}

// A test's array task ("12_3"): its own line, or the pending array's ("12_[0-5]").
const SlurmState* state_of(const std::map<std::string, SlurmState>& states, const std::string& id) {
  if (auto it = states.find(id); it != states.end()) return &it->second;
  const auto underscore = id.find('_');
  if (underscore == std::string::npos) return nullptr;
  const std::string array = id.substr(0, underscore + 1) + "[";
  for (const auto& [key, s] : states)
    if (key.rfind(array, 0) == 0) return &s;
  return nullptr;
}

}  // namespace

int print_study_status(const std::string& directory) {
  if (!is_study_directory(directory) && !holds_study_remains(directory))
    throw ConfigError(fmt::format("{}: no study here (no study.json)", directory));
  const nlohmann::json state = read_study_state(directory);
  std::map<std::string, std::string> slurm_ids;  // study job -> its Slurm job, latest submission
  const std::string submissions_path = directory + "/slurm/submissions.json";
  if (fs::exists(submissions_path))
    for (const auto& s : nlohmann::json::parse(read_text_file(submissions_path))) {
      const nlohmann::json jobs = s.value("study_jobs", nlohmann::json::object());
      for (const auto& [name, id] : jobs.items()) slurm_ids[name] = id;
      if (s["slurm_jobs"].contains("report")) slurm_ids["report"] = s["slurm_jobs"]["report"];
    }
  std::vector<std::string> ids;
  for (const auto& [name, id] : slurm_ids) ids.push_back(id);
  const auto states = slurm_states(ids);
  const bool slurm = state.value("scheduler", "local") == "slurm";
  fmt::print("study {} ({}): {}\n", state.value("title", ""), slurm ? "Slurm" : "run here", directory);
  fmt::print("  {:<24} {:<11} {:<12} {}\n", "job", "kind", "status", slurm ? "Slurm job, state, elapsed; progress" : "progress");
  int unfinished = 0;
  for (const auto& j : state["jobs"]) {
    const std::string name = j.value("name", "");
    const std::string status = j.value("status", "pending");
    if (status != "done") ++unfinished;
    std::string slurm_text;
    if (auto it = slurm_ids.find(name); it != slurm_ids.end()) {
      const SlurmState* s = state_of(states, it->second);
      slurm_text = s ? fmt::format("{} {} {}; ", it->second, s->state, s->elapsed) : it->second + " (not known to Slurm); ";
    }
    const std::string log = directory + "/logs/" + name + ".log";
    std::string progress = status == "done" ? fmt::format("{:.0f} s", j.value("wall_seconds", 0.0)) : last_log_line(log);
    if (status == "done") {
      StudyJob job;
      job.name = name;
      job.kind = j.value("kind", "") == "preparation" ? StudyJob::Kind::preparation : StudyJob::Kind::test;
      if (const auto missing = missing_job_outputs(directory, job); !missing.empty()) {
        progress = fmt::format("but {} is gone: a resume runs it again", missing.front());
        ++unfinished;
      }
    }
    if (status == "failed") progress = "failed: see " + log + ": " + last_log_line(log);
    fmt::print("  {:<24} {:<11} {:<12} {}{}\n", name, j.value("kind", ""), status, slurm_text, progress);
  }
  if (auto it = slurm_ids.find("report"); it != slurm_ids.end()) {
    const SlurmState* s = state_of(states, it->second);
    fmt::print("  {:<24} {:<11} {:<12} {} {}\n", "report", "report", fs::exists(directory + "/report/reproduction.md") ? "written" : "-",
               it->second, s ? s->state : "(not known to Slurm)");
  }
  fmt::print("{} of {} jobs done\n", state["jobs"].size() - static_cast<std::size_t>(unfinished), state["jobs"].size());
  return 0;
}

}  // namespace grainlab
