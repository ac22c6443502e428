// The preparation's checkpoints (docs/runs.md), for every wing: after the assembly is made (and
// grown) and after each compaction trial the grown assembly, the trials so far and the best
// trial's end state, so that `grainlab resume` continues the search; inside the growth and
// inside a trial the model as it is then, so that a stop there loses no work.
#include "lab/preparation.hpp"

#include <filesystem>
#include <fmt/format.h>

#include "io/state_file.hpp"
#include "io/toml_reader.hpp"
#include "lab/checkpoint.hpp"
#include "lab/friction_search.hpp"

namespace grainlab {

constexpr std::uint32_t kPreparationCheckpointVersion = 2;  // 2: run id and wall-clock seconds in the run record
constexpr std::uint32_t kPreparationProgressVersion = 1;

void SpecimenPreparation::write_checkpoint(const Simulation& grown, std::uint64_t random_state, std::uint64_t growth_total,
                                           std::size_t best_index, const Simulation* new_best) {
  if (run_directory.empty()) return;
  std::error_code ec;
  std::filesystem::create_directories(run_directory + "/checkpoints", ec);
  BinaryWriter lab_bytes;
  wing_.write_lab_state(lab_bytes);
  // The best trial's end state first, then the checkpoint that names it, then the older trial
  // files: a stop at any moment leaves a checkpoint whose best trial file is there.
  if (new_best) save_state(preparation_trial_path(run_directory, best_index + 1), *new_best, lab_bytes.bytes());
  BinaryWriter w;
  w.pod(kPreparationCheckpointVersion);
  const std::string& text = runner_.protocol_text();
  w.pod<std::uint64_t>(fnv1a64(text.data(), text.size()));
  w.vec(lab_bytes.bytes());
  w.pod(random_state);
  w.pod(growth_total);
  w.pod<std::uint64_t>(trials.size());
  for (const PreparationTrial& t : trials) {
    w.pod(t.compaction_friction); w.pod(t.void_ratio_chamber); w.pod(t.void_ratio_interior); w.pod(t.steps);
  }
  w.pod<std::uint64_t>(best_index);
  checkpoint = preparation_checkpoint_path(run_directory);
  // The run id and the trials' wall-clock seconds in the run record (lab/checkpoint.hpp).
  nlohmann::json trial_seconds = nlohmann::json::array();
  nlohmann::json trial_from_cache = nlohmann::json::array();
  for (const PreparationTrial& t : trials) trial_seconds.push_back(t.wall_seconds), trial_from_cache.push_back(t.from_cache);
  write_run_record(checkpoint, {{"run_id", runner_.run_id()},
                                {"trial_wall_seconds", trial_seconds},
                                {"trial_from_cache", trial_from_cache}});
  save_state(checkpoint, grown, w.bytes());
  remove_preparation_checkpoints(run_directory, {checkpoint, preparation_trial_path(run_directory, best_index + 1)});
}

bool SpecimenPreparation::load_checkpoint(Saved& saved) {
  const std::string path = preparation_checkpoint_path(run_directory);
  if (run_directory.empty() || !std::filesystem::exists(path)) return false;
  std::vector<char> extra;
  load_state(path, sim, extra);
  apply_run_settings(sim, spec_.run);  // a state holds no thread count: the protocol's, as a new run
  BinaryReader r(extra.data(), extra.size());
  if (r.pod<std::uint32_t>() != kPreparationCheckpointVersion)
    throw std::runtime_error(fmt::format("{}: unsupported preparation checkpoint version", path));
  const std::optional<nlohmann::json> record = read_run_record(path);
  const std::string run_id = record ? record->value("run_id", "") : "";
  if (!record || (!runner_.run_id().empty() && run_id != runner_.run_id())) {
    fmt::print(stderr, "warning: skipping {}: it belongs to another run (run id {}); preparing from the start\n", path,
               run_id);
    return false;
  }
  const std::string& text = runner_.protocol_text();
  if (r.pod<std::uint64_t>() != fnv1a64(text.data(), text.size()))
    throw ConfigError(fmt::format("{}/protocol.toml was edited after the run started; resume continues the run as it "
                                  "was: restore the file, or start a new run with the edited protocol",
                                  run_directory));
  {
    const std::vector<char> lab_bytes = r.vec<char>();
    BinaryReader in(lab_bytes.data(), lab_bytes.size());
    wing_.read_lab_state(in);
  }
  saved.random_state = r.pod<std::uint64_t>();
  saved.growth_total = r.pod<std::uint64_t>();
  const auto n = r.pod<std::uint64_t>();
  if (n > r.remaining() / 32) throw std::runtime_error(fmt::format("{}: corrupt trial count", path));
  for (std::uint64_t k = 0; k < n; ++k) {
    PreparationTrial t{};
    t.compaction_friction = r.pod<double>(); t.void_ratio_chamber = r.pod<double>();
    t.void_ratio_interior = r.pod<double>(); t.steps = r.pod<std::uint64_t>();
    const nlohmann::json& seconds = record->value("trial_wall_seconds", nlohmann::json::array());
    t.wall_seconds = k < seconds.size() && seconds[k].is_number() ? seconds[k].get<double>() : 0.0;
    const nlohmann::json& cached = record->value("trial_from_cache", nlohmann::json::array());
    t.from_cache = k < cached.size() && cached[k].is_boolean() && cached[k].get<bool>();
    saved.trials.push_back(t);
  }
  saved.best_index = static_cast<std::size_t>(r.pod<std::uint64_t>());
  if (!saved.trials.empty() && saved.best_index >= saved.trials.size())
    throw std::runtime_error(fmt::format("{}: corrupt best trial index", path));
  checkpoint = path;  // a stop before the next trial ends resumes from it again
  if (!quiet_)
    fmt::print("resuming the preparation from {}: {} compaction trials done\n", path, saved.trials.size());
  return true;
}

std::vector<char> SpecimenPreparation::lab_state_bytes() const {
  BinaryWriter lab_bytes;
  wing_.write_lab_state(lab_bytes);
  return lab_bytes.bytes();
}

void SpecimenPreparation::restore_lab_state(const std::vector<char>& bytes) {
  BinaryReader in(bytes.data(), bytes.size());
  wing_.read_lab_state(in);
}

// The progress file: the model now, and a block of version, protocol hash, lab state, random
// state, then the growth's steps done or the trial's index, friction, phase and stage runtime.
void SpecimenPreparation::write_progress(const std::vector<char>& block) {
  std::error_code ec;
  std::filesystem::create_directories(run_directory + "/checkpoints", ec);
  const std::string path = preparation_progress_path(run_directory);
  write_run_record(path, {{"run_id", runner_.run_id()}});
  save_state(path, sim, block);
  checkpoint = path;
}

namespace {

BinaryWriter progress_header(const std::string& protocol_text, const std::vector<char>& lab, std::uint64_t random_state,
                             bool growth) {
  BinaryWriter w;
  w.pod(kPreparationProgressVersion);
  w.pod<std::uint64_t>(fnv1a64(protocol_text.data(), protocol_text.size()));
  w.vec(lab);
  w.pod(random_state);
  w.pod<std::uint8_t>(growth ? 0 : 1);
  return w;
}

}  // namespace

void SpecimenPreparation::write_progress_growth(std::uint64_t steps_done, std::uint64_t random_state) {
  BinaryWriter lab_bytes;
  wing_.write_lab_state(lab_bytes);
  BinaryWriter w = progress_header(runner_.protocol_text(), lab_bytes.bytes(), random_state, true);
  w.pod(steps_done);
  write_progress(w.bytes());
}

std::string SpecimenPreparation::write_progress_trial(std::size_t trial, double friction, int phase,
                                                      const StageState& runtime) {
  if (run_directory.empty()) return "";
  BinaryWriter lab_bytes;
  wing_.write_lab_state(lab_bytes);
  BinaryWriter w = progress_header(runner_.protocol_text(), lab_bytes.bytes(), 0, false);
  w.pod<std::uint64_t>(trial);
  w.pod(friction);
  w.pod<std::int32_t>(phase);
  write_stage_state(w, runtime);
  write_progress(w.bytes());
  return checkpoint;
}

std::optional<SpecimenPreparation::Progress> SpecimenPreparation::load_progress(bool grown) {
  const std::string path = preparation_progress_path(run_directory);
  if (run_directory.empty() || !std::filesystem::exists(path)) return std::nullopt;
  const std::optional<nlohmann::json> record = read_run_record(path);
  if (!record || (!runner_.run_id().empty() && record->value("run_id", "") != runner_.run_id())) {
    fmt::print(stderr, "warning: skipping {}: it belongs to another run\n", path);
    return std::nullopt;
  }
  Progress p;
  std::vector<char> extra;
  load_state(path, p.model, extra);
  BinaryReader r(extra.data(), extra.size());
  if (r.pod<std::uint32_t>() != kPreparationProgressVersion)
    throw std::runtime_error(fmt::format("{}: unsupported preparation progress version", path));
  const std::string& text = runner_.protocol_text();
  if (r.pod<std::uint64_t>() != fnv1a64(text.data(), text.size()))
    throw ConfigError(fmt::format("{}/protocol.toml was edited after the run started; resume continues the run as it "
                                  "was: restore the file, or start a new run with the edited protocol",
                                  run_directory));
  p.lab_bytes = r.vec<char>();
  p.random_state = r.pod<std::uint64_t>();
  p.growth = r.pod<std::uint8_t>() == 0;
  if (p.growth) {
    p.growth_steps_done = r.pod<std::uint64_t>();
    if (p.growth_steps_done > spec_.specimen->growth_steps)
      throw std::runtime_error(fmt::format("{}: corrupt growth step count", path));
  } else {
    p.trial = static_cast<std::size_t>(r.pod<std::uint64_t>());
    p.friction = r.pod<double>();
    p.phase = r.pod<std::int32_t>();
    if (p.phase != 0 && p.phase != 1) throw std::runtime_error(fmt::format("{}: corrupt trial phase", path));
    p.runtime = read_stage_state(r);
  }
  if (!r.at_end()) throw std::runtime_error(fmt::format("{}: unexpected trailing data", path));
  if (p.growth == grown) return std::nullopt;  // a growth progress once the cloud is grown, or a trial's before
  p.model.settings.threads = spec_.run.threads;
  if (!quiet_)
    fmt::print("resuming the preparation from {}: {}\n", path,
               p.growth ? fmt::format("growth step {} of {}", p.growth_steps_done, spec_.specimen->growth_steps)
                        : fmt::format("compaction trial {}, in its {}", p.trial + 1,
                                      p.phase == 0 ? "compaction" : "re-equilibration"));
  return p;
}

}  // namespace grainlab
