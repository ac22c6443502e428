#include "io/run_directory.hpp"

#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cstring>
#include <filesystem>
#include <fmt/format.h>
#include <fstream>
#include <functional>
#include <regex>
#include <stdexcept>
#include <thread>

#include <nlohmann/json.hpp>
#include <toml++/toml.h>

#include "io/toml_reader.hpp"

namespace grainlab {

namespace fs = std::filesystem;

namespace {

// Files a protocol or a scene run writes at the top of its directory.
const std::vector<std::string> kRunFiles = {"manifest.json", "protocol.toml", "series.csv",   "summary.json",
                                            "consolidated.state", "particles.csv", "contacts.csv", "walls.csv",
                                            "cycles.csv"};
// What marks a directory as holding a run.
const std::vector<std::string> kMarkers = {"manifest.json", "protocol.toml", "series.csv", "summary.json",
                                           "consolidated.state", "checkpoints"};

bool present(const fs::path& p) {
  std::error_code ec;
  return fs::exists(fs::symlink_status(p, ec));
}

// Removes `p` if it is a regular file (or a symlink); records it.
void remove_file(const fs::path& p, std::vector<std::string>& removed) {
  std::error_code ec;
  const auto st = fs::symlink_status(p, ec);
  if (ec || !(fs::is_regular_file(st) || fs::is_symlink(st))) return;
  if (fs::remove(p, ec) && !ec) removed.push_back(p.string());
  else if (ec) throw std::runtime_error(fmt::format("--overwrite: cannot remove {}: {}", p.string(), ec.message()));
}

// Removes the files of `folder` that are `own`, then the folder if nothing else is left.
void clean_folder(const fs::path& folder, const std::function<bool(const std::string&)>& own, NewRunDirectory& out) {
  std::error_code ec;
  if (!fs::is_directory(fs::symlink_status(folder, ec))) return;
  std::vector<fs::path> files;
  for (const auto& e : fs::directory_iterator(folder, ec))
    if (own(e.path().filename().string())) files.push_back(e.path());
  for (const auto& f : files) remove_file(f, out.removed);
  if (fs::is_empty(folder, ec) && !ec) {
    fs::remove(folder, ec);
    if (!ec) out.removed.push_back(folder.string() + "/");
  } else {
    out.kept.push_back(folder.string() + "/");
  }
}

// The stage save states the earlier run's protocol.toml names (valid names only).
std::vector<std::string> saved_state_names(const fs::path& protocol) {
  std::vector<std::string> names;
  try {
    const toml::table t = toml::parse_file(protocol.string());
    if (const toml::array* stages = t["stages"].as_array())
      for (const toml::node& s : *stages)
        if (const toml::table* st = s.as_table())
          if (auto name = (*st)["save_state"].value<std::string>(); name && save_state_name_problem(*name).empty())
            names.push_back(*name);
  } catch (const std::exception&) {
  }
  return names;
}

// The figure files `grainlab plot` listed in plot-data.json.
std::vector<std::string> figure_files(const fs::path& figures) {
  std::vector<std::string> names{"plot-data.json", "plot-data.json.tmp"};
  try {
    std::ifstream in(figures / "plot-data.json");
    if (!in) return names;
    const nlohmann::json data = nlohmann::json::parse(in);
    for (const auto& [figure, entry] : data.at("figures").items())
      for (const auto& f : entry.at("files"))
        if (const std::string name = f.get<std::string>(); name.find('/') == std::string::npos) names.push_back(name);
  } catch (const std::exception&) {
  }
  return names;
}

void remove_earlier_run(const fs::path& dir, NewRunDirectory& out) {
  std::vector<std::string> names = kRunFiles;
  for (const std::string& s : saved_state_names(dir / "protocol.toml")) names.push_back(s);
  for (const std::string& n : names) {
    remove_file(dir / n, out.removed);
    remove_file(dir / (n + ".tmp"), out.removed);
  }
  const std::regex checkpoint(R"((step-\d+|preparation|preparation-progress|preparation-trial-\d+)(\.state|\.run\.json)(\.tmp)?)");
  clean_folder(dir / "checkpoints", [&](const std::string& n) { return std::regex_match(n, checkpoint); }, out);
  const std::regex snapshot(R"((particles|contacts|walls)(_\d+\.vtu|\.pvd))");
  clean_folder(dir / "vtk", [&](const std::string& n) { return std::regex_match(n, snapshot); }, out);
  const std::vector<std::string> figures = figure_files(dir / "figures");
  clean_folder(dir / "figures", [&](const std::string& n) { return std::find(figures.begin(), figures.end(), n) != figures.end(); },
               out);
}

std::string read_pid(int fd) {
  // The owner writes its pid right after taking the lock: try a few times.
  for (int attempt = 0; attempt < 20; ++attempt) {
    char buffer[32] = {};
    const ssize_t n = ::pread(fd, buffer, sizeof(buffer) - 1, 0);
    if (n > 0) {
      std::string s(buffer, static_cast<std::size_t>(n));
      while (!s.empty() && (s.back() == '\n' || s.back() == ' ')) s.pop_back();
      if (!s.empty()) return s;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  return "unknown";
}

}  // namespace

const std::vector<std::string>& run_directory_names() {
  static const std::vector<std::string> names = [] {
    std::vector<std::string> n = kRunFiles;
    for (const char* folder : {"checkpoints", "vtk", "figures"}) n.push_back(folder);
    n.push_back(kLockFileName);
    return n;
  }();
  return names;
}

std::string save_state_name_problem(const std::string& name) {
  if (name.empty()) return "must not be empty";
  if (name.find('/') != std::string::npos || name.find('\\') != std::string::npos)
    return fmt::format("\"{}\" must be a plain file name in the run directory (no '/')", name);
  if (name.find("..") != std::string::npos) return fmt::format("\"{}\" must not contain \"..\"", name);
  if (name.front() == '.') return fmt::format("\"{}\" must not start with '.'", name);
  for (char c : name)
    if (static_cast<unsigned char>(c) < 0x20 || c == 0x7f) return "must not contain control characters";
  // NAME_MAX is 255 bytes on Linux file systems; the file is first written as NAME.tmp.
  if (name.size() > kMaxSaveStateNameBytes)
    return fmt::format("is {} bytes long; a file name here has at most {} (the file system's limit, less the "
                       "\".tmp\" it is written under first)", name.size(), kMaxSaveStateNameBytes);
  for (const std::string& reserved : run_directory_names())
    if (name == reserved) return fmt::format("\"{}\" clashes with the run's own {}", name, reserved);
  if (name.size() <= 6 || name.compare(name.size() - 6, 6, ".state") != 0)
    return fmt::format("\"{}\" must end in \".state\"", name);
  return "";
}

std::string run_directory_holder(const std::string& directory) {
  const std::string path = directory + "/" + kLockFileName;
  const int fd = ::open(path.c_str(), O_RDONLY | O_NOFOLLOW | O_CLOEXEC);
  if (fd < 0) return "";
  std::string holder;
  if (::flock(fd, LOCK_SH | LOCK_NB) != 0) holder = errno == EWOULDBLOCK ? read_pid(fd) : "";
  ::close(fd);  // releases the shared lock, if it was taken
  return holder;
}

RunDirectoryLock::RunDirectoryLock(const std::string& directory) {
  const std::string path = directory + "/" + kLockFileName;
  created_ = !present(path);
  fd_ = ::open(path.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
  if (fd_ < 0)
    throw ConfigError(fmt::format("output directory {} is not writable: cannot create {}: {}", directory, path,
                                  std::strerror(errno)));
  if (::flock(fd_, LOCK_EX | LOCK_NB) != 0) {
    const int err = errno;
    const std::string pid = err == EWOULDBLOCK ? read_pid(fd_) : "";
    ::close(fd_);
    fd_ = -1;
    if (err == EWOULDBLOCK)
      throw std::runtime_error(fmt::format("{} is in use by another grainlab process (pid {})", directory, pid));
    throw std::runtime_error(fmt::format("cannot lock {}: {}", path, std::strerror(err)));
  }
  const std::string pid = std::to_string(::getpid()) + "\n";
  if (::ftruncate(fd_, 0) != 0 || ::pwrite(fd_, pid.data(), pid.size(), 0) != static_cast<ssize_t>(pid.size())) {
    const int err = errno;
    ::close(fd_);
    fd_ = -1;
    throw ConfigError(fmt::format("output directory {} is not writable: cannot write {}: {}", directory, path,
                                  std::strerror(err)));
  }
}

RunDirectoryLock::~RunDirectoryLock() {
  if (fd_ >= 0) ::close(fd_);  // releases the lock; the file stays (removing it would race)
}

std::vector<std::string> earlier_run_markers(const std::string& directory) {
  std::vector<std::string> found;
  for (const std::string& m : kMarkers)
    if (present(fs::path(directory) / m)) found.push_back(m == "checkpoints" ? m + "/" : m);
  return found;
}

namespace {

// The name under `directory` of a file the run reads, or "" when it lies elsewhere.
std::string name_inside(const fs::path& directory, const std::string& input) {
  if (input.empty()) return "";
  std::error_code ec;
  const fs::path dir = fs::weakly_canonical(directory, ec);
  const fs::path file = fs::weakly_canonical(input, ec);
  if (ec) return "";
  const fs::path relative = file.lexically_relative(dir);
  if (relative.empty() || *relative.begin() == "..") return "";
  return relative.string();
}

// Refuses an input that the new run would remove (--overwrite) or write over: a file of the
// run's own names (its top-level files, checkpoints/, vtk/, figures/), an earlier run's stage
// save state, or one of `written`.
void refuse_inputs_in_the_way(const fs::path& directory, bool overwrite, const std::vector<std::string>& inputs,
                              const std::vector<std::string>& written) {
  std::vector<std::string> owned = run_directory_names();
  if (overwrite)
    for (const std::string& s : saved_state_names(directory / "protocol.toml")) owned.push_back(s);
  owned.insert(owned.end(), written.begin(), written.end());
  for (const std::string& input : inputs) {
    const std::string name = name_inside(directory, input);
    if (name.empty()) continue;
    const std::string top = fs::path(name).begin()->string();
    for (const std::string& own : owned)
      if (top == own)
        throw ConfigError(fmt::format("{}: this input lies in the output directory {} as {}, which the run {}; copy it "
                                      "out of the directory first, or choose another output directory (-o)",
                                      input, directory.string(), name,
                                      overwrite ? "removes (--overwrite) or writes" : "writes"));
  }
}

}  // namespace

NewRunDirectory open_new_run_directory(const std::string& directory, bool overwrite, const std::vector<std::string>& inputs,
                                       const std::vector<std::string>& written) {
  std::error_code ec;
  fs::create_directories(directory, ec);
  if (ec) throw ConfigError(fmt::format("cannot create output directory {}: {}", directory, ec.message()));
  if (!fs::is_directory(directory, ec))
    throw ConfigError(fmt::format("cannot create output directory {}: it exists and is not a directory", directory));
  NewRunDirectory out;
  out.lock = std::make_unique<RunDirectoryLock>(directory);
  try {
    refuse_inputs_in_the_way(directory, overwrite, inputs, written);
  } catch (...) {
    if (out.lock->created()) fs::remove(fs::path(directory) / kLockFileName, ec);  // leave it as it was
    throw;
  }
  if (const auto markers = earlier_run_markers(directory); !markers.empty()) {
    if (!overwrite) {
      std::string list;
      for (const auto& m : markers) list += (list.empty() ? "" : ", ") + m;
      const bool resumable = present(fs::path(directory) / "protocol.toml") && present(fs::path(directory) / "checkpoints");
      if (out.lock->created()) fs::remove(fs::path(directory) / kLockFileName, ec);  // leave it as it was
      throw ConfigError(fmt::format(
          "output directory {} holds an earlier run ({}); a new run would mix with it. Choose one: {}another output "
          "directory (-o), or --overwrite to remove the earlier run's files first (files grainlab did not write are "
          "kept)",
          directory, list, resumable ? fmt::format("`grainlab resume {}` to continue it, ", directory) : ""));
    }
    remove_earlier_run(directory, out);
  }
  // A write probe, so that an unwritable directory is found before any work.
  const fs::path probe = fs::path(directory) / fmt::format(".grainlab-probe-{}", ::getpid());
  {
    std::ofstream f(probe);
    f << "probe\n";
    f.flush();
    if (!f) throw ConfigError(fmt::format("output directory {} is not writable: cannot write {}", directory, probe.string()));
  }
  fs::remove(probe, ec);
  return out;
}

std::string new_run_id() {
  std::uint64_t id = 0;
  std::ifstream random("/dev/urandom", std::ios::binary);
  if (!random.read(reinterpret_cast<char*>(&id), sizeof(id)) || id == 0)
    id = static_cast<std::uint64_t>(std::chrono::system_clock::now().time_since_epoch().count()) ^
         (static_cast<std::uint64_t>(::getpid()) << 32);
  return fmt::format("{:016x}", id);
}

}  // namespace grainlab
