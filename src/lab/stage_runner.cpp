#include "lab/stage_runner.hpp"

#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fmt/format.h>

#include "io/state_file.hpp"
#include "io/toml_reader.hpp"
#include "lab/checkpoint.hpp"
#include "lab/instability.hpp"
#include "measure/contact_stress.hpp"
#include "util/interrupt.hpp"

namespace grainlab {

namespace {
constexpr double kPa = 1e3;
double seconds_since(Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); }

}  // namespace

StageRunner::StageRunner(TestWing& wing, RunSettings settings, std::string run_directory, std::string protocol_file)
    : wing_(wing), settings_(settings), dir_(std::move(run_directory)), protocol_file_(std::move(protocol_file)) {}

StageRunner::~StageRunner() = default;

StageResult StageRunner::run_stage(const StageSpec& stage, std::size_t index, const StageControl& control,
                                   const StageState* resume) {
  Simulation& sim = wing_.model();
  StageResult result;
  result.name = stage.name;
  result.type = stage_type_name(stage.type);
  const auto start = Clock::now();
  StageState state;
  if (resume) {
    state = *resume;
    // The onset tracker from the rows the checkpoint saved: the same state as before the stop.
    state.onset = OnsetTracker{settings_.instability};
    for (const OnsetRow& row : state.onset_rows) state.onset.add(row);
  } else {
    state.onset = OnsetTracker{settings_.instability};
    state.start_time = sim.time;
    state.start_step = sim.step;
    state.last_time = sim.time;
    wing_.begin_stage(stage, state);
  }
  result.held_q = state.references.held_q;
  const bool recording = series_ != nullptr;
  // A model that blew up never ends a stage as if it had reached its stop: checked at every
  // series row and before any stop is accepted.
  const auto check_health = [&] {
    if (const std::string problem = sim.check_health(); !problem.empty())
      throw std::runtime_error(fmt::format("the simulation blew up in stage '{}' at {} — stopped{}", stage.name, problem,
                                           recording ? "; the last good checkpoint is in " + dir_ + "/checkpoints" : ""));
  };
  double last_progress = 0.0;
  std::uint64_t steps_this_session = 0;
  // The first periodic checkpoint of a stage comes early: after a tenth of checkpoint_every
  // steps or of checkpoint_minutes, whichever first; then every checkpoint_every steps or
  // checkpoint_minutes. Checkpoints only read the model: the results do not depend on them.
  const std::uint64_t first_checkpoint_at = std::max<std::uint64_t>(1, settings_.checkpoint_every / 10);
  int checkpoints_in_stage = 0;
  // A cyclic stage's rows: its closed cycles, and at its end the cycle it stopped in (unless it
  // stopped because its cycles were done: the steps after the last one are no cycle).
  const bool cyclic = stage.type == StageType::cyclic;
  const bool undrained = stage.cyclic.drainage == Drainage::undrained;
  const auto cycle_rows = [&](const StageState& s, bool with_partial) {
    std::vector<nlohmann::json> rows;
    for (const CycleRecord& c : s.cycle.done)
      rows.push_back(cycle_json(stage.name, c, s.references.mean_stress, undrained));
    const bool cycles_done = stage.stop.cycles && s.cycle.done.size() >= *stage.stop.cycles;
    if (with_partial && !cycles_done && s.cycle.started && s.cycle.last.step > s.cycle.current.start_step)
      rows.push_back(cycle_json(stage.name, partial_cycle(s.cycle), s.references.mean_stress, undrained));
    return rows;
  };
  std::size_t cycles_written = state.cycle.done.size();
  for (;;) {
    // Checkpoints (recorded stages only, not preparation): periodic, or on SIGINT/SIGTERM.
    const int signal = interrupt_signal().load();
    const std::uint64_t done = sim.step - state.start_step;
    const bool first = checkpoints_in_stage == 0;
    const bool due = done > 0 && (done % settings_.checkpoint_every == 0 || (first && done == first_checkpoint_at) ||
                                  seconds_since(last_checkpoint_) >
                                      60.0 * settings_.checkpoint_minutes * (first ? 0.1 : 1.0));
    if (recording) {
      if (signal || due) {
        const std::string path = write_checkpoint(index - 1, &state);
        ++checkpoints_in_stage;
        if (signal) {
          write_summary(seconds_since(run_start_));
          write_manifest(seconds_since(run_start_));
          throw Interrupted{signal, path, fmt::format("in stage '{}' at step {}", stage.name, sim.step)};
        }
      }
    } else if (preparation_checkpoint && (signal || due)) {
      const std::string path = preparation_checkpoint(stage, state);
      ++checkpoints_in_stage;
      last_checkpoint_ = Clock::now();
      if (signal)
        throw Interrupted{signal, path, fmt::format("while preparing the specimen ({}, step {})", stage.name, sim.step)};
    } else if (signal) {
      throw Interrupted{signal, "", fmt::format("while preparing the specimen ({})", stage.name)};
    }
    try {
      wing_.drive(stage, state, control);  // the stage law's boundary motion
      sim.advance();
    } catch (const std::exception& e) {
      // The engine refuses a geometry it cannot step (a periodic cell shrunk below twice the
      // contact cutoff, ...): said as the blow-up it is, with its stage and step.
      throw std::runtime_error(fmt::format(
          "the simulation blew up in stage '{}' at step {}: {} — the boundary moved too far for the time step (a "
          "strain rate, stress rate or servo gain far too high?); stopped{}", stage.name, sim.step, e.what(),
          recording ? "; the last good checkpoint is in " + dir_ + "/checkpoints" : ""));
    }
    ++steps_this_session;
    if (recording && state.cycle.done.size() != cycles_written) {  // a cycle closed in this step
      cycles_written = state.cycle.done.size();
      write_cycles(cycle_rows(state, false));
    }

    if (sim.step % settings_.output_every == 0) {
      check_health();
      if (recording) write_row(&stage, index, &state);
    }
    if (vtk_ && sim.step % settings_.vtk_every == 0) vtk_->write(sim);
    if (!quiet && seconds_since(start) - last_progress > settings_.progress_seconds) {
      last_progress = seconds_since(start);
      print_progress(stage, state, wing_.sample(stage, state, control), last_progress, steps_this_session);
    }
    if (observer && index > 0 && observer_every > 0 && (sim.step - state.start_step) % observer_every == 0 &&
        observer(sim.step)) {
      result.stop_reason = "stopped by callback";
      break;
    }
    if ((sim.step - state.start_step) % settings_.check_every != 0) continue;
    const StageSample sample = wing_.sample(stage, state, control);
    const std::string reason = stop_reason(stage, state, sample, control.unbalanced_force_limit,
                                           [&] { return unbalanced_force_ratio(sim); });
    if (!reason.empty()) {
      result.stop_reason = reason;
      break;
    }
  }
  check_health();
  if (!quiet && isatty(fileno(stdout))) fmt::print("\n");
  // The state each stage ends in is always in the ParaView series.
  if (vtk_ && sim.step % settings_.vtk_every != 0) vtk_->write(sim);
  result.start = state.start;
  result.first_negative = state.onset.first_negative;
  result.sustained = state.onset.sustained;
  if (stage.type != StageType::isotropic && stage.type != StageType::cyclic)
    result.instability = instability_report(state.onset_rows, settings_.instability,
                                            stage.type == StageType::csd ? state.references.held_q : 0.0);
  result.steps = sim.step - state.start_step;
  result.simulated_seconds = sim.time - state.start_time;
  result.wall_seconds = seconds_since(start);
  result.end = wing_.stage_end_summary();
  if (cyclic) {
    result.cycles = cycle_rows(state, true);
    if (recording) write_cycles(result.cycles);
  }
  if (series_) series_->flush();
  return result;
}

// One series row with the second-order work of the window since the previous row, the
// quasi-static check and the instability windows (docs/physics.md §6.2).
void StageRunner::write_row(const StageSpec* stage, std::size_t index, StageState* state) {
  WorkWindow window;
  WorkSnapshot now = take_work_snapshot(wing_.model());
  if (have_snapshot_) {
    window.valid = true;
    const auto& cell = wing_.model().settings.periodic;
    window.work = second_order_work(last_snapshot_, now, cell ? &*cell : nullptr);
    window.steps = now.step - last_snapshot_.step;
  }
  last_snapshot_ = std::move(now);
  have_snapshot_ = true;
  const SeriesRecord record = wing_.series_row(stage, index, state, window);
  series_->row(record.csv);
  if (!stage || stage->type == StageType::isotropic) return;
  if (record.inertial_number > settings_.inertial_number_limit && !state->warned_inertia) {
    const std::string w = fmt::format("stage '{}': inertial number I = {:.2e} exceeds the quasi-static limit {:.1e} "
                                      "(reduce the strain rate)", stage->name, record.inertial_number,
                                      settings_.inertial_number_limit);
    warnings_.push_back(w);
    if (!quiet) fmt::print(stderr, "warning: {}\n", w);
    state->warned_inertia = true;
  }
  // A cyclic stage's W2^P changes sign at every reversal: no onset is sought there.
  if (window.steps > 0 && stage->type != StageType::cyclic) {
    const OnsetRow row{record.boundary_mean_stress, record.boundary_deviator_stress, record.stage_axial_strain,
                       wing_.model().time,          window.work.particle_scale,      window.work.scale,
                       record.point};
    state->onset_rows.push_back(row);
    state->onset.add(row);
  }
}

void StageRunner::print_progress(const StageSpec& stage, const StageState& state, const StageSample& s,
                                 double elapsed, std::uint64_t steps_this_session) {
  const double done = stage_progress(stage, state, s);
  const std::string eta = done > 0.001 ? fmt::format("ETA {:.0f} s", elapsed * (1 - done) / done) : "ETA n/a";
  const double p = s.mean_stress, q = s.deviator_stress;
  const std::string line = fmt::format(
      "[{} {}] step {} t = {:.4e} s  eps_a = {:.4f} %  p' = {:.1f} kPa  q = {:.1f} kPa  eta = {:.3f}  "
      "unbalanced {:.1e}  {:.0f} steps/s  {}",
      stage_type_name(stage.type), stage.name, s.stage_steps, s.stage_time, 100 * s.stage_axial_strain, p / kPa,
      q / kPa, p > 0 ? q / p : 0.0, unbalanced_force_ratio(wing_.model()), steps_this_session / elapsed, eta);
  // A live line on a terminal, plain periodic lines otherwise (logs, pipes).
  if (isatty(fileno(stdout))) fmt::print("\r{}\x1b[K", line);
  else fmt::print("{}\n", line);
  std::fflush(stdout);
}

void StageRunner::start_recording() {
  const Simulation& sim = wing_.model();
  series_ = std::make_unique<CsvWriter>(dir_ + "/series.csv", wing_.series_header());
  if (settings_.vtk_every > 0) {
    std::vector<Vec3> reference(sim.particles.size());
    for (std::size_t i = 0; i < sim.particles.size(); ++i) reference[sim.particles.id[i]] = sim.particles.position[i];
    vtk_ = std::make_unique<VtkSeries>(dir_, std::move(reference));
    vtk_->write(sim);
  }
  write_row(nullptr, 0, nullptr);
}

int StageRunner::run_stages(const std::vector<StageSpec>& stages, const StageControl& control, std::size_t first,
                            const StageState* runtime, Clock::time_point start) {
  for (std::size_t i = first; i < stages.size(); ++i) {
    const StageSpec& stage = stages[i];
    if (!quiet) fmt::print("stage {}/{}: {} ({})\n", i + 1, stages.size(), stage.name, stage_type_name(stage.type));
    stage_results_.push_back(run_stage(stage, i + 1, control, i == first ? runtime : nullptr));
    const StageResult& r = stage_results_.back();
    if (!quiet)
      fmt::print("  end of {}: {} after {} steps ({:.2f} s wall): {}\n", stage.name, r.stop_reason, r.steps,
                 r.wall_seconds, wing_.describe_state());
    completed_.push_back(stage_json(r));
    if (!stage.save_state.empty()) save_model_state(dir_ + "/" + stage.save_state);
    write_summary(seconds_since(start));
    write_checkpoint(i + 1, nullptr);  // at every stage end
  }
  series_->flush();
  write_summary(seconds_since(start));
  write_manifest(seconds_since(start));
  return 0;
}

nlohmann::json StageRunner::stage_json(const StageResult& r) const {
  nlohmann::json j{{"name", r.name},
                   {"start", state_point_json(r.start)},
                   {"instability", r.instability},
                   {"type", r.type},
                   {"stop_reason", r.stop_reason},
                   {"steps", r.steps},
                   {"simulated_seconds", r.simulated_seconds},
                   {"wall_seconds", r.wall_seconds},
                   {"end", r.end}};
  if (r.type == "csd") j["held_q_kPa"] = r.held_q / kPa;
  if (r.type == "cyclic") {
    // N_L: the number of the cycle in which a liquefaction criterion stopped the stage.
    std::size_t complete = 0;
    for (const nlohmann::json& c : r.cycles) complete += c.at("complete").get<double>() == 1.0;
    j["cycles_completed"] = complete;
    j["liquefaction_cycle"] = r.stop_reason.rfind("liquefaction", 0) == 0 && !r.cycles.empty()
                                  ? r.cycles.back().at("cycle")
                                  : nlohmann::json();
    j["cycles"] = r.cycles;
  }
  return j;
}

void StageRunner::write_cycles(const std::vector<nlohmann::json>& current) const {
  std::vector<nlohmann::json> rows;
  for (const nlohmann::json& stage : completed_)
    if (const auto c = stage.find("cycles"); c != stage.end())
      for (const nlohmann::json& row : *c) rows.push_back(row);
  rows.insert(rows.end(), current.begin(), current.end());
  write_text_file(dir_ + "/cycles.csv", cycle_table_csv(rows));
}

void StageRunner::write_summary(double wall_seconds) const {
  nlohmann::json s;
  s["protocol"] = protocol_file_;
  if (start_state_.empty()) s["preparation"] = preparation_report_;
  else s["start_state"] = start_state_;
  s["stages"] = completed_;
  s["warnings"] = warnings_;
  s["wall_seconds"] = wall_seconds;
  write_json(dir_ + "/summary.json", s);
}

void StageRunner::write_manifest(double wall_seconds) const {
  nlohmann::json m = manifest_base(protocol_file_, wing_.model());
  m.update(wing_.manifest_fields());
  if (!run_id_.empty()) m["run_id"] = run_id_;
  m["wall_clock_s"] = wall_seconds;
  write_json(dir_ + "/manifest.json", m);
}

void StageRunner::save_model_state(const std::string& path) const {
  BinaryWriter lab;
  wing_.write_lab_state(lab);
  save_state(path, wing_.model(), lab.bytes());
}

void StageRunner::load_model_state(const std::string& path) {
  std::vector<char> extra;
  load_state(path, wing_.model(), extra);
  BinaryReader in(extra.data(), extra.size());
  wing_.read_lab_state(in);
}

}  // namespace grainlab
