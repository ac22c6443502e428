#include "study/slurm_submit.hpp"

#include <sys/stat.h>

#include <filesystem>
#include <fmt/format.h>
#include <fmt/ranges.h>
#include <map>
#include <sstream>

#include <nlohmann/json.hpp>

#include "io/toml_reader.hpp"
#include "study/study_directory.hpp"
#include "study/study_files.hpp"

namespace grainlab {

namespace fs = std::filesystem;

namespace {

// A word for bash, in single quotes.
std::string quoted(const std::string& text) {
  std::string q = "'";
  for (char c : text) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return q + "'";
}

SlurmSettings merged(SlurmSettings s, const SlurmOverrides& o) {
  if (o.partition) s.partition = *o.partition;
  if (o.account) s.account = *o.account;
  if (o.time_limit) s.time_limit = *o.time_limit;
  if (o.cpus_per_job) s.cpus_per_job = *o.cpus_per_job;
  if (o.signal_seconds) s.signal_seconds = *o.signal_seconds;
  if (o.max_restarts) s.max_restarts = *o.max_restarts;
  s.sbatch_lines.insert(s.sbatch_lines.end(), o.sbatch_lines.begin(), o.sbatch_lines.end());
  return s;
}

bool has_control_character(const std::string& text) {
  for (char c : text)
    if (static_cast<unsigned char>(c) < 0x20 || c == 0x7f) return true;
  return false;
}

// Every value that goes into a job script is checked here, from the study file and the command
// line alike: a script line is never more than the one option or word it was written for.
void check(const SlurmSettings& s, const std::string& file) {
  const auto plain = [&](const char* key, const std::string& value) {
    if (value.find_first_not_of("abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ0123456789_.,-") != std::string::npos)
      throw ConfigError(fmt::format("{}: slurm {} '{}' is not a Slurm name (letters, digits, '_', '.', '-'; several "
                                    "separated by ',')", file, key, value));
  };
  plain("partition", s.partition);
  plain("account", s.account);
  if (has_control_character(s.time_limit))
    throw ConfigError(fmt::format("{}: slurm time limit must not contain control characters", file));
  for (const std::string& line : s.sbatch_lines)
    if (line.empty() || line[0] != '-' || has_control_character(line))
      throw ConfigError(fmt::format("{}: slurm sbatch line must be one sbatch option on one line, e.g. \"--mem=8G\"",
                                    file));
  if (!s.time_limit.empty()) {
    const auto minutes = slurm_time_limit_minutes(s.time_limit);
    if (!minutes) throw ConfigError(fmt::format("{}: slurm time limit '{}' is not in Slurm's format", file, s.time_limit));
    if (s.signal_seconds >= *minutes * 60.0)
      throw ConfigError(fmt::format("{}: slurm signal_seconds ({} s) must be shorter than the time limit ({})", file,
                                    s.signal_seconds, s.time_limit));
  }
}

// The #SBATCH header every job script shares.
std::string header(const SlurmSettings& s, const std::string& name, const std::string& output, int cpus) {
  std::string h = "#!/bin/bash\n";
  h += fmt::format("#SBATCH --job-name={}\n#SBATCH --output={}\n#SBATCH --open-mode=append\n", name, output);
  h += fmt::format("#SBATCH --ntasks=1\n#SBATCH --cpus-per-task={}\n", cpus);
  if (!s.partition.empty()) h += fmt::format("#SBATCH --partition={}\n", s.partition);
  if (!s.account.empty()) h += fmt::format("#SBATCH --account={}\n", s.account);
  if (!s.time_limit.empty()) h += fmt::format("#SBATCH --time={}\n", s.time_limit);
  for (const std::string& line : s.sbatch_lines) h += fmt::format("#SBATCH {}\n", line);
  return h;
}

// Runs one study job; at the time-limit signal the job writes its checkpoint and the script
// requeues itself, so that the job resumes from the checkpoint (sbatch(1) --signal, --requeue;
// scontrol(1) requeue).
std::string job_body(const std::string& self, const std::string& dir, const SlurmSettings& s) {
  return fmt::format(R"SH(grainlab={}
study={}
"$grainlab" study "$study" --job "$job" &
child=$!
# Slurm's SIGTERM before the time limit (and scancel's) reaches the job, which stops at its checkpoint.
trap 'kill -TERM "$child" 2>/dev/null' TERM INT
while :; do
  wait "$child"
  code=$?
  kill -0 "$child" 2>/dev/null || break  # wait returned for a trapped signal: the job still runs
done
if [ "$code" -gt 128 ]; then wait "$child" 2>/dev/null; again=$?; [ "$again" -ne 127 ] && code=$again; fi
if [ "$code" -eq 3 ] && [ -n "${{SLURM_JOB_ID:-}}" ]; then
  restarts=${{SLURM_RESTART_COUNT:-0}}
  if [ "$restarts" -lt {} ]; then
    echo "grainlab: $job stopped at its checkpoint; requeued to resume (restart $((restarts + 1)) of at most {})"
    # An array task by its array and task ids: one task's SLURM_JOB_ID is the array's own id,
    # which scontrol takes for every task of the array (sbatch(1), "JOB ARRAY SUPPORT").
    self_id=$SLURM_JOB_ID
    [ -n "${{SLURM_ARRAY_TASK_ID:-}}" ] && self_id=${{SLURM_ARRAY_JOB_ID}}_${{SLURM_ARRAY_TASK_ID}}
    scontrol requeue "$self_id" && exit 0
  fi
  # Said in the job's log too, where `grainlab study DIR --status` reads its last line.
  message="grainlab: $job stopped at its checkpoint and is not requeued: its $restarts restarts (max_restarts = {}) are used up; give it more time (--time-limit) or restarts (--max-restarts) and resubmit with --slurm --resume"
  echo "$message" >&2
  echo "$message" >>"$study/logs/$job.log"
fi
exit "$code"
)SH",
                     quoted(self), quoted(dir), s.max_restarts, s.max_restarts, s.max_restarts);
}

std::string requeue_lines(const SlurmSettings& s) {
  return fmt::format("#SBATCH --signal=B:TERM@{}\n#SBATCH --requeue\n", s.signal_seconds);
}

void write_script(const std::string& path, const std::string& text) {
  write_file_atomically(path, text);
  fs::permissions(path, fs::perms::owner_exec | fs::perms::group_exec | fs::perms::others_exec, fs::perm_options::add);
}

std::string variable(const std::string& name) {
  std::string v;
  for (char c : name) v += std::isalnum(static_cast<unsigned char>(c)) ? c : '_';
  return "id_" + v;
}

// The ids of the latest submission's jobs that Slurm still holds (pending or running).
std::vector<std::string> still_queued(const nlohmann::json& submissions) {
  if (!submissions.is_array() || submissions.empty()) return {};
  std::vector<std::string> ids;
  for (const auto& [name, id] : submissions.back()["slurm_jobs"].items()) ids.push_back(id.get<std::string>());
  if (ids.empty()) return {};
  std::string list;
  for (const std::string& id : ids) list += (list.empty() ? "" : ",") + id;
  const CommandResult r = run_captured({"squeue", "-h", "-o", "%i %T", "-j", list});
  std::vector<std::string> queued;
  std::istringstream lines(r.output);
  for (std::string line; std::getline(lines, line);)
    if (!line.empty()) queued.push_back(line);
  return queued;
}

}  // namespace

int submit_study_to_slurm(const std::string& file, const std::string& directory, const SlurmSubmission& submission) {
  StudyOptions options = submission.study;
  // The threads of every job are its cpus: read the study's [slurm] table first.
  SlurmSettings settings = merged(load_study(file, options).slurm, submission.overrides);
  check(settings, file);
  options.threads_per_job = settings.cpus_per_job;
  options.jobs = 0;
  const std::string absolute = fs::absolute(directory).lexically_normal().string();
  for (const std::string& path : {absolute, self_executable(), submission.report_script, submission.report_path})
    if (has_control_character(path))
      throw ConfigError(fmt::format("--slurm: the path '{}' holds a control character (a newline, a tab...); Slurm's "
                                    "job scripts cannot name it safely: choose another", path));
  const OpenedStudy opened = open_study(file, directory, options, submission.resume, "slurm");
  const std::string& dir = opened.directory;
  if (opened.resumed) settings.cpus_per_job = opened.options.threads_per_job;  // the jobs' threads as started
  const std::string slurm_dir = dir + "/slurm";
  fs::create_directories(slurm_dir);
  nlohmann::json submissions = nlohmann::json::array();
  if (fs::exists(slurm_dir + "/submissions.json"))
    submissions = nlohmann::json::parse(read_text_file(slurm_dir + "/submissions.json"));
  if (const auto queued = still_queued(submissions); !queued.empty())
    throw ConfigError(fmt::format("{}: jobs of this study are still with Slurm ({}): wait for them or scancel them "
                                  "before submitting again", directory, fmt::join(queued, ", ")));

  const nlohmann::json state = read_study_state(dir);
  std::map<std::string, std::string> status;
  for (const auto& j : state["jobs"]) status[j.value("name", "")] = j.value("status", "pending");
  const std::string self = self_executable();
  const StudySpec& spec = opened.spec;
  std::string submit = fmt::format(
      "#!/bin/bash\n# Submits the unfinished jobs of the study in {} to Slurm, each after the job it depends on\n"
      "# (--dependency=afterok; a job that fails cancels its dependants: --kill-on-invalid-dep=yes).\n"
      "# Written by `grainlab study --slurm`; prints one line 'NAME JOBID' per submission.\n"
      "set -euo pipefail\ncd \"$(dirname \"$0\")\"\nsbatch=${{SBATCH:-sbatch}}\n", dir);
  std::vector<std::string> waited_for;  // the report's dependencies
  std::vector<std::pair<std::string, std::vector<std::string>>> arrays;  // array name, its tests
  for (std::size_t p = 0; p < spec.jobs.size(); ++p) {
    const StudyJob& prep = spec.jobs[p];
    if (prep.kind != StudyJob::Kind::preparation) continue;
    std::vector<std::string> tests;
    for (const StudyJob& t : spec.jobs)
      if (t.depends_on == static_cast<int>(p) && status[t.name] != "done") tests.push_back(t.name);
    const bool prepare = status[prep.name] != "done";
    if (prepare) {
      write_script(slurm_dir + "/" + prep.name + ".sbatch",
                   header(settings, "grainlab-" + prep.name, dir + "/logs/slurm-" + prep.name + "-%j.out", settings.cpus_per_job) +
                       requeue_lines(settings) +
                       fmt::format("#\n# grainlab study: preparation of specimen '{}'. By hand: sbatch {}.sbatch\n"
                                   "set -u\njob={}\n", prep.specimen, prep.name, prep.name) +
                       job_body(self, dir, settings));
      submit += fmt::format("{0}=$($sbatch --parsable {1}.sbatch); {0}=${{{0}%%;*}}; echo \"{1} ${0}\"\n",
                            variable(prep.name), prep.name);
      waited_for.push_back(variable(prep.name));
    }
    if (tests.empty()) continue;
    const std::string array = "tests-" + prep.specimen;
    std::string names;
    for (const std::string& t : tests) names += " " + t;
    write_script(slurm_dir + "/" + array + ".sbatch",
                 header(settings, "grainlab-" + array, dir + "/logs/slurm-" + array + "-%A_%a.out", settings.cpus_per_job) +
                     fmt::format("#SBATCH --array=0-{}\n", tests.size() - 1) + requeue_lines(settings) +
                     fmt::format("#\n# grainlab study: the tests branched from specimen '{}', one per array task.\n"
                                 "# By hand, once its specimen is prepared: sbatch {}.sbatch\n"
                                 "set -u\ntests=({})\njob=${{tests[$SLURM_ARRAY_TASK_ID]}}\n",
                                 prep.specimen, array, names.substr(1)) +
                     job_body(self, dir, settings));
    const std::string dependency = prepare ? fmt::format(" --dependency=afterok:${} --kill-on-invalid-dep=yes", variable(prep.name)) : "";
    submit += fmt::format("{0}=$($sbatch --parsable{2} {1}.sbatch); {0}=${{{0}%%;*}}; echo \"{1} ${0}\"\n",
                          variable(array), array, dependency);
    waited_for.push_back(variable(array));
    arrays.push_back({array, tests});
  }
  std::string report_env = fmt::format("export GRAINLAB_REPORT_SCRIPT={}\n", quoted(submission.report_script));
  std::string report_args = submission.report_path.empty() ? "" : " --report " + quoted(submission.report_path);
  write_script(slurm_dir + "/report.sbatch",
               header(settings, "grainlab-report", dir + "/logs/slurm-report-%j.out", 1) +
                   "#\n# grainlab study: the report, once every job has finished. By hand: sbatch report.sbatch\n" +
                   report_env + fmt::format("exec {} study {} --report-only{}\n", quoted(self), quoted(dir), report_args));
  std::string dependency;
  for (const std::string& v : waited_for) dependency += ":$" + v;
  submit += fmt::format("id_report=$($sbatch --parsable{} report.sbatch); id_report=${{id_report%%;*}}; echo \"report $id_report\"\n",
                        dependency.empty() ? "" : " --dependency=afterok" + dependency + " --kill-on-invalid-dep=yes");
  write_script(slurm_dir + "/submit.sh", submit);

  const CommandResult r = run_captured({"bash", slurm_dir + "/submit.sh"});
  std::map<std::string, std::string> ids;
  std::vector<std::string> order;  // as submitted
  std::istringstream lines(r.output);
  for (std::string name, id; lines >> name >> id;) ids[name] = id, order.push_back(name);
  nlohmann::json record = {{"submitted_at", epoch_seconds()}, {"slurm_jobs", nlohmann::json::object()}};
  for (const auto& [name, id] : ids) record["slurm_jobs"][name] = id;
  // Each study job's own Slurm id: a preparation's job, a test's array task.
  nlohmann::json per_job = nlohmann::json::object();
  for (const StudyJob& job : spec.jobs)
    if (job.kind == StudyJob::Kind::preparation && ids.count(job.name)) per_job[job.name] = ids[job.name];
  for (const auto& [array, tests] : arrays)
    for (std::size_t k = 0; k < tests.size(); ++k)
      if (ids.count(array)) per_job[tests[k]] = fmt::format("{}_{}", ids[array], k);
  record["study_jobs"] = per_job;
  submissions.push_back(record);
  write_file_atomically(slurm_dir + "/submissions.json", submissions.dump(2) + "\n");
  if (r.exit_code != 0)
    throw std::runtime_error(fmt::format("submitting to Slurm failed (exit {}) after {} of the submissions in {}/submit.sh; "
                                         "what was submitted is in {}/submissions.json", r.exit_code, ids.size(), slurm_dir, slurm_dir));
  fmt::print("study {}: submitted to Slurm ({} cpus per job{}):\n", spec.title.empty() ? file : spec.title,
             settings.cpus_per_job, settings.time_limit.empty() ? "" : ", time limit " + settings.time_limit);
  for (const std::string& name : order) fmt::print("  {:<28} job {}\n", name, ids[name]);
  fmt::print("follow it with: grainlab study {} --status\n", directory);
  return 0;
}

}  // namespace grainlab
