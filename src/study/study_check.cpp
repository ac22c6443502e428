#include "study/study_check.hpp"

#include <fmt/format.h>

#include "io/toml_reader.hpp"
#include "lab/run/input_check.hpp"
#include "study/study_spec.hpp"

namespace grainlab {

bool is_study_file(const std::string& file) { return parse_toml_file(file).contains("study"); }

std::string check_study(const std::string& file) {
  const StudySpec study = load_study(file, StudyOptions{});
  std::size_t preparations = 0;
  for (const StudyJob& job : study.jobs) preparations += job.kind == StudyJob::Kind::preparation;
  std::string out = fmt::format("{}: study \"{}\" is valid: {} specimens, {} tests (every job's protocol checked)\n",
                                file, study.title, preparations, study.jobs.size() - preparations);
  for (const StudyJob& job : study.jobs)
    out += fmt::format("  {} {}{}\n", job_kind_name(job.kind), job.name,
                       job.kind == StudyJob::Kind::test ? " (specimen " + job.specimen + ")" : std::string());
  return out;
}

std::string check_any_input(const std::string& file) {
  return is_study_file(file) ? check_study(file) : check_input(file);
}

}  // namespace grainlab
