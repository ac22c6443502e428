#include "study/study_files.hpp"

#include <fcntl.h>
#include <signal.h>
#include <sys/file.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstring>
#include <filesystem>
#include <fmt/format.h>
#include <fstream>
#include <sstream>
#include <stdexcept>

namespace grainlab {

namespace fs = std::filesystem;

std::string read_text_file(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error(fmt::format("cannot read {}", path));
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

void write_file_atomically(const std::string& path, const std::string& text) {
  const std::string tmp = path + ".tmp";
  {
    std::ofstream out(tmp);
    out << text;
    if (!out) throw std::runtime_error(fmt::format("cannot write {}", tmp));
  }
  fs::rename(tmp, path);
}

std::string last_log_line(const std::string& path) {
  std::ifstream in(path, std::ios::binary | std::ios::ate);
  if (!in) return "";
  const std::streamoff size = in.tellg();
  const std::streamoff from = std::max<std::streamoff>(0, size - 4096);
  in.seekg(from);
  std::string tail((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  for (char& c : tail)
    if (c == '\r') c = '\n';
  while (!tail.empty() && tail.back() == '\n') tail.pop_back();
  const auto at = tail.rfind('\n');
  std::string line = at == std::string::npos ? tail : tail.substr(at + 1);
  if (line.size() > 150) line = line.substr(0, 147) + "...";
  return line;
}

std::string duration_text(double seconds) {
  if (!(seconds >= 0) || seconds > 1e8) return "n/a";
  const auto s = static_cast<long long>(seconds + 0.5);
  if (s < 60) return fmt::format("{}s", s);
  if (s < 3600) return fmt::format("{}m{:02d}s", s / 60, s % 60);
  return fmt::format("{}h{:02d}m", s / 3600, (s % 3600) / 60);
}

double epoch_seconds() {
  return std::chrono::duration<double>(std::chrono::system_clock::now().time_since_epoch()).count();
}

namespace {

int open_lock_file(const std::string& path) {
  const int fd = ::open(path.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
  if (fd < 0) throw std::runtime_error(fmt::format("cannot open {}: {}", path, std::strerror(errno)));
  return fd;
}

}  // namespace

nlohmann::json read_study_state(const std::string& study_dir) {
  const std::string path = study_dir + "/study.json";
  std::error_code ec;
  if (!fs::exists(fs::symlink_status(path, ec)))
    throw std::runtime_error(fmt::format("{}: study.json is missing: this directory held a study (its study.toml, "
                                         "jobs/ or runs/ are here) but its job list is gone; start the study again in "
                                         "a new directory", study_dir));
  if (!fs::is_regular_file(fs::symlink_status(path, ec)))
    throw std::runtime_error(fmt::format("{}: not a regular file", path));
  nlohmann::json state;
  try {
    state = nlohmann::json::parse(read_text_file(path));
  } catch (const nlohmann::json::exception& e) {
    throw std::runtime_error(fmt::format("{}: damaged (not JSON: {}); a study's job list cannot be rebuilt from it: "
                                         "start the study again in a new directory", path, e.what()));
  }
  const auto problem = [&]() -> std::string {
    if (!state.is_object()) return "not a JSON object";
    if (!state.contains("options") || !state["options"].is_object()) return "no 'options' object";
    if (!state["options"].contains("particles")) return "no 'options.particles'";
    if (!state.contains("jobs") || !state["jobs"].is_array()) return "no 'jobs' array";
    for (const auto& j : state["jobs"])
      if (!j.is_object() || !j.contains("name") || !j["name"].is_string()) return "a job without a name";
    return "";
  }();
  if (!problem.empty())
    throw std::runtime_error(fmt::format("{}: damaged ({}); start the study again in a new directory", path, problem));
  return state;
}

void update_study_state(const std::string& study_dir, const std::function<void(nlohmann::json&)>& change) {
  const int fd = open_lock_file(study_dir + "/study.json.lock");
  while (::flock(fd, LOCK_EX) != 0)
    if (errno != EINTR) {
      ::close(fd);
      throw std::runtime_error(fmt::format("cannot lock {}/study.json.lock: {}", study_dir, std::strerror(errno)));
    }
  try {
    nlohmann::json state = fs::exists(study_dir + "/study.json")
                               ? nlohmann::json::parse(read_text_file(study_dir + "/study.json"), nullptr, false)
                               : nlohmann::json::object();
    if (state.is_discarded()) throw std::runtime_error(fmt::format("{}/study.json: damaged (not JSON)", study_dir));
    change(state);
    write_file_atomically(study_dir + "/study.json", state.dump(2) + "\n");
  } catch (...) {
    ::close(fd);
    throw;
  }
  ::close(fd);  // releases the lock
}

void lock_study_directory(const std::string& study_dir, bool exclusive, double wait_seconds) {
  const int fd = open_lock_file(study_dir + "/study.lock");
  bool locked = ::flock(fd, (exclusive ? LOCK_EX : LOCK_SH) | LOCK_NB) == 0;
  for (double waited = 0.0; !locked && waited < wait_seconds; waited += 0.2) {
    ::usleep(200000);
    locked = ::flock(fd, (exclusive ? LOCK_EX : LOCK_SH) | LOCK_NB) == 0;
  }
  if (!locked) {
    ::close(fd);
    throw std::runtime_error(exclusive ? fmt::format("{} is in use by another grainlab study process (a study run "
                                                     "here, or jobs of it running on a cluster)", study_dir)
                                       : fmt::format("{} is in use by a grainlab study running its jobs here", study_dir));
  }
  // Kept open (and locked) until the process exits.
}

}  // namespace grainlab
