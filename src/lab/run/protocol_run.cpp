#include "lab/run/protocol_run.hpp"

#include "lab/run/input_check.hpp"

#include <filesystem>
#include <fmt/format.h>
#include <fstream>
#include <sstream>

#include <nlohmann/json.hpp>

#include "lab/checkpoint.hpp"
#include "lab/preparation.hpp"
#include "lab/run/wing_registry.hpp"
#include "util/interrupt.hpp"

namespace grainlab {

namespace {

std::string read_text(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::runtime_error(fmt::format("cannot read {}", path));
  std::stringstream text;
  text << in.rdbuf();
  return text.str();
}

}  // namespace

TriaxialTest::TriaxialTest(ProtocolSpec spec, std::string output_directory)
    : spec_(std::make_unique<ProtocolSpec>(std::move(spec))),
      dir_(std::move(output_directory)),
      wing_(make_wing(*spec_)),
      runner_(std::make_unique<StageRunner>(*wing_, spec_->run, dir_, spec_->file)) {}

std::string TriaxialTest::boundary_key() const {
  for (const WingKind& kind : wing_kinds())
    if (kind.boundary == spec_->boundary) return kind.key;
  return "?";
}

void TriaxialTest::require_specimen(const char* what) const {
  if (wing_->model().particles.size() == 0)
    throw std::logic_error(fmt::format("TriaxialTest.{}: there is no specimen yet: run() prepares it (or loads the "
                                       "protocol's [start] state), load_start_state(path) loads a saved one", what));
}

TriaxialTest::~TriaxialTest() = default;
TriaxialTest::TriaxialTest(TriaxialTest&&) noexcept = default;

void TriaxialTest::load_start_state(const std::string& path) {
  runner_->load_model_state(path);
  adopt_loaded_state();
}

void TriaxialTest::load_protocol_start_state() {
  try {
    runner_->load_model_state(spec_->start_state);
  } catch (const std::exception& e) {
    throw ConfigError(fmt::format("{}: key 'start.state': {}", spec_->start_state_location, e.what()));
  }
  adopt_loaded_state();
}

void TriaxialTest::adopt_loaded_state() {
  apply_run_settings(sim(), spec_->run);
  apply_start_protocol(*spec_, sim(), wing_->density_scaling());
}

int TriaxialTest::run() {
  const auto start = Clock::now();
  runner_->quiet = quiet;
  // Bad input first, before the output directory is touched: a specimen too large to prepare,
  // a start state that cannot be read.
  if (spec_->specimen) {
    refuse_unpreparable_specimen(*spec_);  // the refusals of `grainlab check` (input_check.hpp)
  } else {
    load_protocol_start_state();
  }
  const std::string text = read_text(spec_->file);
  // Its inputs never lie where it writes or removes (a [start] state inside the output directory).
  std::vector<std::string> inputs{spec_->file}, written;
  if (!spec_->specimen) inputs.push_back(spec_->start_state);
  for (const StageSpec& stage : spec_->stages)
    if (!stage.save_state.empty()) written.push_back(stage.save_state);
  directory_ = open_new_run_directory(dir_, overwrite, inputs, written);
  if (!quiet && !directory_.removed.empty())
    fmt::print("--overwrite: removed {} files and folders of the earlier run in {}{}\n", directory_.removed.size(), dir_,
               directory_.kept.empty() ? "" : " (folders with other files kept)");
  // The protocol travels with its outputs: `grainlab resume` reads it from there (written
  // from the text read above, also when the input was DIR/protocol.toml itself).
  {
    std::ofstream copy(dir_ + "/protocol.toml", std::ios::binary | std::ios::trunc);
    copy << text;
    copy.flush();
    if (!copy) throw std::runtime_error(fmt::format("cannot write {}/protocol.toml", dir_));
  }
  runner_->set_run_identity(new_run_id(), text);
  runner_->write_manifest(0.0);  // the run id from the start; rewritten after preparation and at the end
  // The lock is held for the call, not for the object's life: a script that keeps the object
  // (or an exception that refers to it) can resume the run in the same process.
  struct ReleaseLock {
    NewRunDirectory& directory;
    ~ReleaseLock() { directory.lock.reset(); }
  } release{directory_};
  return prepare_and_run(start, false);
}

int TriaxialTest::prepare_and_run(Clock::time_point start, bool resume_preparation) {
  if (spec_->specimen) {
    SpecimenPreparation preparation(*spec_, *wing_, *runner_, quiet);
    preparation.run_directory = dir_;
    preparation.resume = resume_preparation;
    preparation.trial_cache = trial_cache;
    try {
      runner_->set_preparation_report(preparation.run());
    } catch (const Interrupted& e) {
      trials_ = preparation.trials;
      // Stopped inside the growth or a trial at its own checkpoint, or before any: as it is.
      if (!e.checkpoint.empty() || preparation.checkpoint.empty()) throw;
      throw Interrupted{e.signal, preparation.checkpoint,
                        fmt::format("{}; the preparation resumes after compaction trial {}", e.during,
                                    preparation.trials.size())};
    } catch (...) {
      trials_ = preparation.trials;  // what the search tried before it gave up
      throw;
    }
    trials_ = preparation.trials;
    runner_->save_model_state(dir_ + "/consolidated.state");
  } else {
    runner_->set_start_state(spec_->start_state);
  }
  runner_->write_manifest(std::chrono::duration<double>(Clock::now() - start).count());  // rewritten at the end
  runner_->start_recording();
  // A checkpoint before the first stage: a run killed early resumes without preparing again;
  // the preparation's own checkpoints are no longer needed.
  if (!spec_->stages.empty()) runner_->write_checkpoint(0, nullptr);
  remove_preparation_checkpoints(dir_);
  return runner_->run_stages(spec_->stages, spec_->stage_control(), 0, nullptr, start);
}

int TriaxialTest::resume(const std::string& directory, bool quiet, int threads, const std::string& trial_cache) {
  const auto start = Clock::now();
  const std::string protocol = directory + "/protocol.toml";
  std::error_code ec;
  if (!std::filesystem::is_directory(directory, ec))
    throw ConfigError(fmt::format("{}: no such run directory", directory));
  if (!std::filesystem::exists(protocol))
    throw ConfigError(fmt::format("{}: no protocol.toml — not a grainlab protocol run directory", directory));
  RunDirectoryLock lock(directory);  // before anything is read or written
  ProtocolSpec spec = load_protocol(protocol);
  if (threads > 0) spec.run.threads = threads;
  TriaxialTest test(std::move(spec), directory);
  test.quiet = quiet;
  test.trial_cache = trial_cache;
  StageRunner& runner = *test.runner_;
  runner.quiet = quiet;
  // The run id the checkpoints must carry (manifest.json), and the protocol they were taken with.
  std::string run_id;
  try {
    std::ifstream in(directory + "/manifest.json");
    if (in) run_id = nlohmann::json::parse(in).value("run_id", "");
  } catch (const std::exception&) {
  }
  runner.set_run_identity(run_id, read_text(protocol));
  if (!test.spec_->specimen) runner.set_start_state(test.spec_->start_state);
  // Stopped while preparing the specimen (growing, in a compaction trial or after one): the
  // preparation continues.
  if (test.spec_->specimen && checkpoints_newest_first(directory).empty() &&
      (std::filesystem::exists(preparation_checkpoint_path(directory)) ||
       std::filesystem::exists(preparation_progress_path(directory))))
    return test.prepare_and_run(start, true);
  std::optional<StageState> runtime;
  const std::size_t next_stage = runner.resume_from_checkpoint(runtime);
  apply_run_settings(test.sim(), test.spec_->run);
  return runner.run_stages(test.spec_->stages, test.spec_->stage_control(), next_stage, runtime ? &*runtime : nullptr,
                           start);
}

}  // namespace grainlab
