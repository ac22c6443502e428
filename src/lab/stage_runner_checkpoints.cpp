// The stage runner's checkpoints (lab/stage_runner.hpp, lab/checkpoint.hpp): writing them, and
// resuming a run from the newest readable one of its own.
#include <filesystem>
#include <fmt/format.h>

#include "io/state_file.hpp"
#include "io/toml_reader.hpp"
#include "lab/checkpoint.hpp"
#include "lab/stage_runner.hpp"

namespace grainlab {

namespace {

std::vector<std::string> lines_of(const std::string& text) {
  std::vector<std::string> lines;
  std::size_t a = 0;
  while (a < text.size()) {
    std::size_t b = text.find('\n', a);
    if (b == std::string::npos) b = text.size();
    lines.push_back(text.substr(a, b - a));
    a = b + 1;
  }
  return lines;
}

// The first lines where `now` differs from `was`, e.g. `line 14: "q_kPa = 60.0" is now "q_kPa = 70.0"`.
std::string describe_changes(const std::string& was, const std::string& now) {
  const auto a = lines_of(was), b = lines_of(now);
  std::string out;
  int shown = 0;
  for (std::size_t i = 0; i < std::max(a.size(), b.size()) && shown < 3; ++i) {
    const std::string* x = i < a.size() ? &a[i] : nullptr;
    const std::string* y = i < b.size() ? &b[i] : nullptr;
    if (x && y && *x == *y) continue;
    out += fmt::format("{}line {}: {} is now {}", out.empty() ? "" : "; ", i + 1,
                       x ? "\"" + *x + "\"" : "(no line)", y ? "\"" + *y + "\"" : "(no line)");
    ++shown;
  }
  return out.empty() ? "the text differs" : out;
}

// A checkpoint that belongs to another run (left in checkpoints/ by it): skipped on resume.
struct ForeignCheckpoint : std::runtime_error {
  using std::runtime_error::runtime_error;
};
}  // namespace

// ---------------------------------------------------------------------------------------------
// Checkpoints (lab/checkpoint.hpp): the model state plus the run block, written atomically,
// the last few kept.

std::string StageRunner::write_checkpoint(std::size_t next_stage, const StageState* runtime) {
  // Wall-clock seconds and the run id go to the run record beside the checkpoint.
  nlohmann::json completed = completed_, preparation = preparation_report_;
  const nlohmann::json record{{"run_id", run_id_},
                              {"completed_stages", take_key(completed, "wall_seconds")},
                              {"preparation", take_key(preparation, "wall_seconds")}};
  BinaryWriter w;
  w.pod(kRunBlockVersion);
  w.pod<std::uint64_t>(fnv1a64(protocol_text_.data(), protocol_text_.size()));
  w.str(protocol_text_);
  {
    BinaryWriter lab;
    wing_.write_lab_state(lab);
    w.vec(lab.bytes());
  }
  w.pod<std::uint64_t>(next_stage);
  w.pod<std::uint8_t>(runtime != nullptr);
  if (runtime) write_stage_state(w, *runtime);
  w.str(completed.dump());
  w.str(nlohmann::json(warnings_).dump());
  w.str(preparation.dump());
  w.pod<std::uint8_t>(have_snapshot_);
  write_work_snapshot(w, last_snapshot_);
  {
    BinaryWriter rows;
    wing_.write_series_state(rows);
    w.vec(rows.bytes());
  }
  w.pod<std::uint64_t>(series_->bytes_written());
  w.pod<std::uint8_t>(vtk_ != nullptr);
  if (vtk_) {
    w.vec(vtk_->reference());
    std::vector<double> times;
    std::vector<std::int32_t> indices;
    for (const auto& [t, i] : vtk_->snapshots()) times.push_back(t), indices.push_back(i);
    w.vec(times);
    w.vec(indices);
  }
  std::error_code ec;
  std::filesystem::create_directories(dir_ + "/checkpoints", ec);
  const std::string path = checkpoint_path(dir_, wing_.model().step);
  write_run_record(path, record);
  save_state(path, wing_.model(), w.bytes());
  prune_checkpoints(dir_, settings_.checkpoints_kept);
  last_checkpoint_ = Clock::now();
  return path;
}

std::size_t StageRunner::restore_run_block(const std::vector<char>& block, const std::optional<nlohmann::json>& record,
                                           std::optional<StageState>& runtime) {
  BinaryReader r(block.data(), block.size());
  const auto version = r.pod<std::uint32_t>();
  if (version != kRunBlockVersion)
    throw std::runtime_error(fmt::format("checkpoint run block version {} is not supported (this grainlab reads "
                                         "version {})", version, kRunBlockVersion));
  // The run record beside it says which run wrote it; without one it is no checkpoint of a run.
  const std::string run_id = record ? record->value("run_id", "") : "";
  if (!record || (!run_id_.empty() && run_id != run_id_))
    throw ForeignCheckpoint(record ? fmt::format("it belongs to another run (run id {}; manifest.json: {})", run_id, run_id_)
                                   : "it belongs to another run (no run record beside it)");
  if (run_id_.empty()) run_id_ = run_id;
  const auto hash = r.pod<std::uint64_t>();
  const std::string text = r.str();
  if (hash != fnv1a64(protocol_text_.data(), protocol_text_.size()))
    throw ConfigError(fmt::format("{}/protocol.toml was edited after the run started ({}); resume continues the run "
                                  "as it was: restore the file, or start a new run with the edited protocol",
                                  dir_, describe_changes(text, protocol_text_)));
  {
    const std::vector<char> lab = r.vec<char>();
    BinaryReader in(lab.data(), lab.size());
    wing_.read_lab_state(in);
  }
  const auto next_stage = static_cast<std::size_t>(r.pod<std::uint64_t>());
  runtime.reset();
  if (r.pod<std::uint8_t>()) runtime = read_stage_state(r);
  nlohmann::json completed = nlohmann::json::parse(r.str());
  put_back_key(completed, record->value("completed_stages", nlohmann::json()));
  completed_ = completed.get<std::vector<nlohmann::json>>();
  warnings_ = nlohmann::json::parse(r.str()).get<std::vector<std::string>>();
  preparation_report_ = nlohmann::json::parse(r.str());
  put_back_key(preparation_report_, record->value("preparation", nlohmann::json()));
  have_snapshot_ = r.pod<std::uint8_t>() != 0;
  last_snapshot_ = read_work_snapshot(r);
  {
    const std::vector<char> rows = r.vec<char>();
    BinaryReader in(rows.data(), rows.size());
    wing_.read_series_state(in);
  }
  checkpoint_series_bytes_ = r.pod<std::uint64_t>();
  if (r.pod<std::uint8_t>()) {
    std::vector<Vec3> reference = r.vec<Vec3>();
    const auto times = r.vec<double>();
    const auto indices = r.vec<std::int32_t>();
    std::vector<std::pair<double, int>> snapshots;
    for (std::size_t k = 0; k < times.size() && k < indices.size(); ++k) snapshots.push_back({times[k], indices[k]});
    vtk_ = std::make_unique<VtkSeries>(dir_, std::move(reference));
    vtk_->set_snapshots(std::move(snapshots));
  }
  return next_stage;
}

std::size_t StageRunner::resume_from_checkpoint(std::optional<StageState>& runtime) {
  const auto files = checkpoints_newest_first(dir_);
  if (files.empty()) throw std::runtime_error(fmt::format("{}: no checkpoint to resume from", dir_));
  for (const std::string& file : files) {
    std::size_t next_stage = 0;
    try {
      std::vector<char> block;
      load_state(file, wing_.model(), block);
      next_stage = restore_run_block(block, read_run_record(file), runtime);
    } catch (const ConfigError&) {
      throw;  // an edited protocol: every checkpoint would say the same
    } catch (const ForeignCheckpoint& e) {
      fmt::print(stderr, "warning: skipping checkpoint {}: {}\n", file, e.what());
      continue;
    } catch (const std::exception& e) {
      fmt::print(stderr, "warning: {}; trying an older checkpoint\n", e.what());
      continue;
    }
    series_ = CsvWriter::resume(dir_ + "/series.csv", checkpoint_series_bytes_);
    if (!quiet)
      fmt::print("resuming {} from {} (step {}, stage {})\n", dir_, file, wing_.model().step, next_stage + 1);
    return next_stage;
  }
  throw std::runtime_error(fmt::format("{}: no valid checkpoint (all {} unreadable)", dir_, files.size()));
}

}  // namespace grainlab
