#include "lab/compaction_trial_cache.hpp"

#include <unistd.h>

#include <bit>
#include <filesystem>
#include <fmt/format.h>
#include <sstream>
#include <toml++/toml.h>

#include "io/binary_io.hpp"
#include "io/state_file.hpp"

namespace grainlab {

namespace {
constexpr std::uint32_t kTrialCacheVersion = 1;
std::uint64_t bits_of(double x) { return std::bit_cast<std::uint64_t>(x); }
}  // namespace

std::string trial_relevant_protocol(const std::string& protocol_text) {
  toml::table t = toml::parse(protocol_text);
  if (toml::table* s = t["specimen"].as_table())
    for (const char* key : {"target_void_ratio", "void_ratio_definition", "void_ratio_tolerance", "max_trials",
                            "densest_if_unreachable"})
      s->erase(key);
  if (toml::table* s = t["simulation"].as_table()) s->erase("threads");
  if (toml::table* s = t["output"].as_table())
    for (const char* key : {"progress_seconds", "checkpoint_minutes"}) s->erase(key);
  for (const char* section : {"specimen", "simulation", "output"})  // a table left empty is no table
    if (const toml::table* s = t[section].as_table(); s && s->empty()) t.erase(section);
  std::ostringstream out;
  out << t;
  return out.str();
}

CompactionTrialCache::CompactionTrialCache(std::string directory, const std::string& protocol_text,
                                           const Simulation& grown, const std::vector<char>& lab_state)
    : directory_(std::move(directory)) {
  if (directory_.empty()) return;
  const std::vector<char> start = state_bytes(grown, lab_state);
  key_text_ = fmt::format("grown state fnv1a64 {:016x}, {} bytes\n{}", fnv1a64(start.data(), start.size()), start.size(),
                          trial_relevant_protocol(protocol_text));
  key_ = fnv1a64(key_text_.data(), key_text_.size());
  std::error_code ec;
  std::filesystem::create_directories(directory_, ec);
  if (ec) throw std::runtime_error(fmt::format("cannot create the compaction-trial cache {}: {}", directory_, ec.message()));
}

std::string CompactionTrialCache::path_of(double friction) const {
  return fmt::format("{}/trial-{:016x}-{:016x}.state", directory_, key_, bits_of(friction));
}

std::optional<PreparationTrial> CompactionTrialCache::find(double friction, Simulation& end_state) const {
  if (!enabled()) return std::nullopt;
  const std::string path = path_of(friction);
  std::error_code ec;
  if (!std::filesystem::exists(path, ec)) return std::nullopt;
  Simulation loaded;
  std::vector<char> extra;
  PreparationTrial t{};
  try {
    load_state(path, loaded, extra);
    BinaryReader r(extra.data(), extra.size());
    if (r.pod<std::uint32_t>() != kTrialCacheVersion || r.str() != key_text_) return std::nullopt;  // another key
    t.compaction_friction = r.pod<double>();
    t.void_ratio_chamber = r.pod<double>();
    t.void_ratio_interior = r.pod<double>();
    t.steps = r.pod<std::uint64_t>();
  } catch (const std::exception& e) {
    fmt::print(stderr, "warning: compaction-trial cache: skipping {}: {}\n", path, e.what());
    return std::nullopt;
  }
  if (bits_of(t.compaction_friction) != bits_of(friction)) return std::nullopt;
  t.from_cache = true;
  end_state = std::move(loaded);
  return t;
}

void CompactionTrialCache::store(const PreparationTrial& trial, const Simulation& end_state) const {
  if (!enabled()) return;
  BinaryWriter w;
  w.pod(kTrialCacheVersion);
  w.str(key_text_);
  w.pod(trial.compaction_friction);
  w.pod(trial.void_ratio_chamber);
  w.pod(trial.void_ratio_interior);
  w.pod(trial.steps);
  // Written under a name of this process, then renamed: a preparation beside this one that
  // computed the same trial writes the same bytes, and a reader sees one whole file or none.
  const std::string path = path_of(trial.compaction_friction);
  const std::string mine = fmt::format("{}.{}", path, ::getpid());
  save_state(mine, end_state, w.bytes());
  std::error_code ec;
  std::filesystem::rename(mine, path, ec);
  if (ec) throw std::runtime_error(fmt::format("cannot write the compaction-trial cache {}: {}", path, ec.message()));
}

}  // namespace grainlab
