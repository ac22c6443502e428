#include "study/study_directory.hpp"

#include <filesystem>
#include <fmt/format.h>
#include <thread>

#include "io/toml_reader.hpp"
#include "study/study_files.hpp"

namespace grainlab {

namespace fs = std::filesystem;

bool is_study_directory(const std::string& directory) { return fs::is_regular_file(directory + "/study.json"); }

bool holds_study_remains(const std::string& directory) {
  std::error_code ec;
  return !fs::exists(directory + "/protocol.toml", ec) &&
         (fs::exists(directory + "/study.toml", ec) || fs::is_directory(directory + "/jobs", ec));
}

OpenedStudy open_study(const std::string& file, const std::string& directory, StudyOptions options, bool resume,
                       const std::string& scheduler) {
  std::error_code ec;
  fs::create_directories(directory, ec);
  if (ec) throw std::runtime_error(fmt::format("cannot create study directory {}: {}", directory, ec.message()));
  OpenedStudy opened;
  opened.directory = fs::absolute(directory).lexically_normal().string();
  const std::string& dir = opened.directory;
  lock_study_directory(dir, /*exclusive=*/true);
  const bool exists = is_study_directory(dir);
  if (exists && !resume)
    throw ConfigError(fmt::format("{} already holds a study: continue it with 'grainlab study {} -o {} --resume' "
                                  "(or 'grainlab resume {}'), or choose another directory", directory, file, directory,
                                  directory));
  if (!exists && resume) {
    if (holds_study_remains(dir)) read_study_state(dir);  // says that study.json is missing
    throw ConfigError(fmt::format("{}: no study to resume (no study.json)", directory));
  }
  nlohmann::json stored;
  if (exists) {
    stored = read_study_state(dir);
    // The study as it was started: the same variant, size and threads.
    const nlohmann::json& o = stored.at("options");
    options.variant = o.value("variant", "");
    options.particles = o.at("particles").is_null() ? std::nullopt : std::optional<long long>(o.at("particles").get<long long>());
    options.threads_per_job = o.value("threads_per_job", 0);
    if (options.jobs <= 0) options.jobs = o.value("jobs", 1);
    const std::string started_with = stored.value("scheduler", "local");
    if (started_with != scheduler)
      throw ConfigError(fmt::format("{}: this study was started {}; continue it the same way ({})", directory,
                                    started_with == "slurm" ? "on Slurm" : "here", started_with == "slurm"
                                        ? "grainlab study " + file + " -o " + directory + " --slurm --resume"
                                        : "grainlab study " + file + " -o " + directory + " --resume"));
  }
  if (options.jobs <= 0) options.jobs = 1;
  if (options.threads_per_job <= 0)
    options.threads_per_job = std::max(1u, std::thread::hardware_concurrency() / static_cast<unsigned>(options.jobs));
  opened.spec = load_study(file, options);
  opened.options = options;
  opened.resumed = exists;
  for (const char* sub : {"jobs", "logs", "runs"}) fs::create_directories(dir + "/" + sub);
  for (const StudyJob& job : opened.spec.jobs) {
    const std::string path = dir + "/jobs/" + job.name + ".toml";
    if (exists && fs::exists(path) && read_text_file(path) != job.protocol_text)
      throw ConfigError(fmt::format("{}: job '{}' differs from the one this study started with ({}); a resumed study "
                                    "must run the same jobs: restore the study file or start a new directory",
                                    file, job.name, path));
    if (!exists || !fs::exists(path)) write_file_atomically(path, job.protocol_text);
  }
  // The directory's copy is the study as it now stands: its jobs were checked above to be those
  // it started with, and a resumed study may add jobs (and report tables) to them.
  const std::string copy = dir + "/study.toml";
  std::error_code same_error;
  if (!exists || !fs::equivalent(file, copy, same_error)) fs::copy_file(file, copy, fs::copy_options::overwrite_existing);
  update_study_state(dir, [&](nlohmann::json& s) {
    if (!exists) {
      s["study_file"] = fs::absolute(file).string();
      s["title"] = opened.spec.title;
      s["scheduler"] = scheduler;
      s["options"] = {{"variant", options.variant},
                      {"particles", options.particles ? nlohmann::json(*options.particles) : nlohmann::json()},
                      {"threads_per_job", options.threads_per_job},
                      {"jobs", options.jobs}};
      s["jobs"] = nlohmann::json::array();
    }
    // Every job has an entry (its status, times and sessions so far).
    for (const StudyJob& job : opened.spec.jobs) {
      bool found = false;
      for (const auto& j : s["jobs"]) found = found || j.value("name", "") == job.name;
      if (found) continue;
      s["jobs"].push_back({{"name", job.name},
                           {"kind", job_kind_name(job.kind)},
                           {"specimen", job.specimen},
                           {"depends_on", job.depends_on >= 0 ? nlohmann::json(opened.spec.jobs[job.depends_on].name) : nlohmann::json()},
                           {"held_q_kPa", job.kind == StudyJob::Kind::test ? nlohmann::json(job.held_q_kPa) : nlohmann::json()},
                           {"status", "pending"},
                           {"exit_code", -1},
                           {"wall_seconds", 0.0},
                           {"sessions", 0},
                           {"run_directory", "runs/" + job.name}});
    }
  });
  return opened;
}

}  // namespace grainlab
