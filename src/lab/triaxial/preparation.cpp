#include "lab/triaxial/preparation.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fmt/format.h>
#include <fstream>
#include <sstream>

#include "integrate/time_step.hpp"
#include "io/state_file.hpp"
#include "io/toml_reader.hpp"
#include "lab/checkpoint.hpp"
#include "lab/triaxial/compaction_trial_cache.hpp"
#include "lab/friction_search.hpp"
#include "measure/anisotropy.hpp"
#include "util/interrupt.hpp"

namespace grainlab {

namespace {
constexpr double kPa = 1e3;
// The cloud is placed at 1/0.8 of its size, then compressed affinely to full size.
constexpr double kPlacementScale = 1.25;
double seconds_since(Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); }
}  // namespace
void refuse_small_diameter_ratio(const ProtocolSpec& spec, const SpecimenPlan& plan) {
  const SpecimenSpec& s = *spec.specimen;
  if (plan.diameter_ratio >= s.min_diameter_ratio || s.allow_small_diameter_ratio) return;
  throw ConfigError(fmt::format(
      "{}: key 'specimen.{}': the specimen diameter would be {:.3f} mm = {:.2f} d_max (d_max = {:.3f} mm), below the "
      "criterion D/d_max >= {} (Head 1994, the paper); use more particles or a narrower grading, or set "
      "specimen.allow_small_diameter_ratio = true",
      spec.file, s.particle_count > 0 ? "particles" : "diameter_mm", plan.diameter * 1e3, plan.diameter_ratio,
      plan.d_max * 1e3, s.min_diameter_ratio));
}

SpecimenPreparation::SpecimenPreparation(const ProtocolSpec& spec, TriaxialWing& wing, StageRunner& runner, bool quiet)
    : spec_(spec), wing_(wing), runner_(runner), sim(wing.sim), lab(wing.lab), quiet_(quiet) {}

nlohmann::json SpecimenPreparation::run() {
  const SpecimenSpec& s = *spec_.specimen;
  const auto start = Clock::now();
  Random random{s.seed};

  // 1. Particle sizes from the grading curve, and the specimen they make.
  const SpecimenPlan plan = plan_specimen(spec_, random);
  const std::vector<double>& diameters = plan.diameters;
  const double d_max = plan.d_max, d_min = plan.d_min, ratio = plan.diameter_ratio;
  lab.mean_diameter = plan.d_mean;
  lab.max_diameter = d_max;
  refuse_small_diameter_ratio(spec_, plan);
  nlohmann::json report;
  report["particles"] = diameters.size();
  report["diameter_ratio_D_over_dmax"] = ratio;
  report["d_max_m"] = d_max;
  report["d_min_m"] = d_min;
  report["d_mean_m"] = lab.mean_diameter;

  Saved saved;
  const bool resumed = resume && load_checkpoint(saved);
  // A checkpoint inside the growth or inside a trial (preparation_checkpoint.cpp).
  if (resume) progress_ = load_progress(resumed);
  Simulation grown;
  std::uint64_t growth_total = 0;
  if (resumed) {
    grown = sim;  // loaded with the lab state
    random.state = saved.random_state;
    growth_total = saved.growth_total;
  } else {
    std::uint64_t growth_done = 0;
    if (progress_ && progress_->growth) {  // stopped while growing: on from its step
      sim = std::move(progress_->model);
      apply_run_settings(sim, spec_.run);
      restore_lab_state(progress_->lab_bytes);
      random.state = progress_->random_state;
      growth_done = progress_->growth_steps_done;
      progress_.reset();
    } else {
      place_cloud(plan, random);
    }
    grow_cloud(growth_done, random.state);
    grown = sim;
    growth_total = sim.step;
    // The grown cloud is checkpointed at once: a stop in the first trial resumes there.
    write_checkpoint(grown, random.state, growth_total, 0, nullptr);
  }

  // 3. Isotropic compaction to p'0 with a compaction friction; friction search for a target e0.
  auto e_of = [&](const PreparationTrial& t) { return s.target_is_interior ? t.void_ratio_interior : t.void_ratio_chamber; };
  Simulation best;
  PreparationTrial best_trial{};
  double best_error = INFINITY;
  std::size_t best_index = 0;
  const std::uint64_t random_state = random.state;
  const CompactionTrialCache cache(trial_cache, runner_.protocol_text(), grown, [&] {
    BinaryWriter lab_bytes;
    wing_.write_lab_state(lab_bytes);
    return lab_bytes.bytes();
  }());
  auto trial = [&](double friction) {
    const std::size_t k = trials.size();
    PreparationTrial t{};
    Simulation result;
    const bool replayed = k < saved.trials.size();  // done before the checkpoint: its result as it was
    if (replayed) {
      t = saved.trials[k];
      if (t.compaction_friction != friction)
        throw std::runtime_error(fmt::format("{}: the preparation checkpoint's trial {} used friction {}, the search "
                                             "asks for {}; run again with --overwrite",
                                             preparation_checkpoint_path(run_directory), k + 1, t.compaction_friction,
                                             friction));
    } else if (const auto start = Clock::now(); const auto cached = cache.find(friction, result)) {
      t = *cached;
      t.wall_seconds = seconds_since(start);
    } else {
      compaction_trial(grown, friction, result, t);
      cache.store(t, result);
    }
    trials.push_back(t);
    if (!quiet_)
      fmt::print("  compaction trial {}: friction {:.4f} -> e = {:.4f} (chamber), {:.4f} (interior), {} steps, {:.1f} s{}\n",
                 trials.size(), friction, t.void_ratio_chamber, t.void_ratio_interior, t.steps, t.wall_seconds,
                 replayed ? " (from the checkpoint)" : t.from_cache ? " (from the compaction-trial cache)" : "");
    const double error = s.target_void_ratio ? std::abs(e_of(t) - *s.target_void_ratio) : 0.0;
    const bool better = error < best_error;
    if (better) {
      best_error = error, best_trial = t, best_index = k;
      if (!replayed) {
        best = std::move(result);
      } else if (k == saved.best_index) {  // the best of the replayed trials: its saved end state
        std::vector<char> extra;
        load_state(preparation_trial_path(run_directory, k + 1), best, extra);
      }
    }
    if (!replayed) write_checkpoint(grown, random_state, growth_total, best_index, better ? &best : nullptr);
    return e_of(t);
  };
  const std::string note = search_compaction_friction(
      spec_, trial, [&] { return std::pair<double, double>{e_of(best_trial), best_trial.compaction_friction}; });
  if (!note.empty()) {
    report["target_not_reached"] = note;
    if (!quiet_) fmt::print("  {}\n", note);
  }
  sim = std::move(best);
  lab.reference_height = lab.cell.height(sim);
  lab.reference_radius = lab.cell.radius(sim);
  lab.random_state = random.state;
  const TriaxialMeasures m = wing_.measure();
  const Anisotropy fabric = measure_anisotropy(sim, m.stress_contacts);
  report["growth_steps"] = growth_total;
  report["time_step_s"] = sim.settings.time_step;
  report["trials"] = nlohmann::json::array();
  for (const auto& t : trials) report["trials"].push_back(trial_json(t));
  report["compaction_friction"] = best_trial.compaction_friction;
  report["void_ratio_chamber"] = m.void_ratio_chamber;
  report["void_ratio_interior"] = m.void_ratio_interior;
  report["target_void_ratio"] = s.target_void_ratio ? nlohmann::json(*s.target_void_ratio) : nlohmann::json();
  report["target_definition"] = s.target_is_interior ? "interior" : "chamber";
  report["deviatoric_fabric"] = fabric.fabric_deviatoric;
  report["p_walls_kPa"] = m.walls.mean / kPa;
  report["p_contacts_kPa"] = m.contacts.mean / kPa;
  report["p_all_contacts_kPa"] = m.all_contacts.mean / kPa;
  report["coordination"] = m.coordination;
  report["specimen_diameter_m"] = 2 * m.radius;
  report["specimen_height_m"] = m.height;
  report["wall_seconds"] = seconds_since(start);
  if (!quiet_)
    fmt::print("prepared: {} particles, D = {:.3f} mm, H = {:.3f} mm, e0 = {:.4f} (chamber) / {:.4f} (interior), "
               "p' = {:.1f} kPa (walls), Phi_d = {:.4f}, {} trials, {:.1f} s\n",
               sim.particles.size(), 2e3 * m.radius, 1e3 * m.height, m.void_ratio_chamber, m.void_ratio_interior,
               m.walls.mean / kPa, fabric.fabric_deviatoric, trials.size(), seconds_since(start));
  return report;
}

void SpecimenPreparation::compaction_trial(const Simulation& grown, double friction, Simulation& out,
                                           PreparationTrial& trial) {
  const auto start = Clock::now();
  const std::size_t k = trials.size();
  Simulation keep = std::move(sim);
  // A trial stopped at a checkpoint of its own goes on from there (the same bits).
  std::optional<CompactionTrialResume> resumed;
  if (progress_ && !progress_->growth && progress_->trial == k && progress_->friction == friction) {
    sim = std::move(progress_->model);
    apply_run_settings(sim, spec_.run);
    restore_lab_state(progress_->lab_bytes);
    resumed = CompactionTrialResume{progress_->phase, progress_->runtime};
    if (!quiet_) fmt::print("  compaction trial {}: resumed at step {}\n", k + 1, sim.step);
  } else {
    sim = grown;
  }
  progress_.reset();
  const std::uint64_t step0 = grown.step;
  runner_.preparation_checkpoint = [&](const StageSpec& stage, const StageState& runtime) {
    return write_progress_trial(k, friction, stage.name == kReequilibrationStageName ? 1 : 0, runtime);
  };
  struct Unhook {
    StageRunner& runner;
    ~Unhook() { runner.preparation_checkpoint = nullptr; }
  } unhook{runner_};
  run_compaction_trial(runner_, sim, spec_, friction, lab.grain_friction, resumed ? &*resumed : nullptr);
  const TriaxialMeasures m = wing_.measure();
  trial = {friction, m.void_ratio_chamber, m.void_ratio_interior, sim.step - step0, seconds_since(start)};
  out = std::move(sim);
  sim = std::move(keep);
}

// 2. Random non-overlapping cloud: full-size solid fraction 0.5 in the container, particles
//    placed at 0.8 of their size (solid fraction 0.26), then (grow_cloud) the cloud and the
//    container are compressed affinely to full size (equivalent to PFC's radius expansion),
//    frictionless.
void SpecimenPreparation::place_cloud(const SpecimenPlan& plan, Random& random) {
  const SpecimenSpec& s = *spec_.specimen;
  const double d_max = plan.d_max, diameter = plan.diameter;
  const double phi_target = 1.0 / (1.0 + s.target_void_ratio.value_or(0.6));
  const double scale_loose = std::cbrt(phi_target / 0.5);
  const double radius_c = 0.5 * diameter * scale_loose * kPlacementScale;
  const double height_c = s.height_to_diameter * diameter * scale_loose * kPlacementScale;

  sim = Simulation{};
  Material prep_grain = spec_.grain;
  prep_grain.friction = 0.0;
  sim.materials = {prep_grain, spec_.wall};
  lab.grain_friction = spec_.grain.friction;
  lab.density_scaling = spec_.density_scaling;
  lab.cell = TriaxialCell::create(sim, radius_c, 0.0, height_c, 1);
  {
    // Uniform grid for the overlap test; cell edge = d_max.
    const int nxy = std::max(1, static_cast<int>(2 * radius_c / d_max));
    const int nz = std::max(1, static_cast<int>(height_c / d_max));
    std::vector<std::vector<std::uint32_t>> grid(static_cast<std::size_t>(nxy) * nxy * nz);
    auto cell_of = [&](const Vec3& x, int& i, int& j, int& k) {
      i = std::clamp(static_cast<int>((x.x + radius_c) / (2 * radius_c) * nxy), 0, nxy - 1);
      j = std::clamp(static_cast<int>((x.y + radius_c) / (2 * radius_c) * nxy), 0, nxy - 1);
      k = std::clamp(static_cast<int>(x.z / height_c * nz), 0, nz - 1);
    };
    for (double d : plan.diameters) {
      if (const int signal = interrupt_signal().load()) throw Interrupted{signal, "", "while placing the particles"};
      const double r = 0.5 * d;
      bool placed = false;
      for (int attempt = 0; attempt < 20000 && !placed; ++attempt) {
        const double rx = (2 * random.uniform() - 1) * (radius_c - r), ry = (2 * random.uniform() - 1) * (radius_c - r);
        if (rx * rx + ry * ry > (radius_c - r) * (radius_c - r)) continue;
        const Vec3 x{rx, ry, r + random.uniform() * (height_c - 2 * r)};
        int ci, cj, ck;
        cell_of(x, ci, cj, ck);
        bool free = true;
        for (int k = std::max(0, ck - 1); k <= std::min(nz - 1, ck + 1) && free; ++k)
          for (int j = std::max(0, cj - 1); j <= std::min(nxy - 1, cj + 1) && free; ++j)
            for (int i = std::max(0, ci - 1); i <= std::min(nxy - 1, ci + 1) && free; ++i)
              for (std::uint32_t q : grid[(static_cast<std::size_t>(k) * nxy + j) * nxy + i]) {
                const double reach = r + sim.particles.radius[q];
                if (norm2(sim.particles.position[q] - x) < reach * reach) { free = false; break; }
              }
        if (!free) continue;
        grid[(static_cast<std::size_t>(ck) * nxy + cj) * nxy + ci].push_back(static_cast<std::uint32_t>(sim.particles.size()));
        sim.particles.add(x, r, {}, {}, 0, spec_.grain.density);
        placed = true;
      }
      if (!placed) throw std::runtime_error("specimen generation: could not place a particle without overlap");
    }
  }
  initialize_placed_model(sim, spec_.density_scaling, plan.time_step, spec_.local_damping, spec_.run, plan.d_min);
}

// Affine compression of the cloud and the container by 1/kPlacementScale, from step `done` of
// the growth on; checkpointed on the stages' schedule and on SIGINT/SIGTERM, so that a stop
// resumes where it was (the same bits as a growth that never stopped).
void SpecimenPreparation::grow_cloud(std::uint64_t done, std::uint64_t random_state) {
  const std::uint64_t growth_steps = spec_.specimen->growth_steps;
  const double factor_per_step = std::pow(1.0 / kPlacementScale, 1.0 / static_cast<double>(growth_steps));
  const std::uint64_t every = std::max<std::uint64_t>(1, spec_.run.checkpoint_every);
  const std::uint64_t first = std::max<std::uint64_t>(1, every / 10);
  auto last_checkpoint = Clock::now();
  for (std::uint64_t k = done; k < growth_steps; ++k) {
    const int signal = interrupt_signal().load();
    const bool due = k > done && (k % every == 0 || k == first ||
                                  seconds_since(last_checkpoint) > 60.0 * spec_.run.checkpoint_minutes);
    if (!run_directory.empty() && (signal || due)) {
      write_progress_growth(k, random_state);
      last_checkpoint = Clock::now();
    }
    if (signal)
      throw Interrupted{signal, run_directory.empty() ? "" : checkpoint,
                        fmt::format("while growing the particle cloud (growth step {} of {})", k, growth_steps)};
    const double z_mid = 0.5 * (sim.walls[lab.cell.bottom].point.z + sim.walls[lab.cell.top].point.z);
    for (Vec3& x : sim.particles.position) {
      x.x *= factor_per_step;
      x.y *= factor_per_step;
      x.z = z_mid + (x.z - z_mid) * factor_per_step;
    }
    const double dt = sim.settings.time_step;
    const double half_height = 0.5 * lab.cell.height(sim);
    sim.walls[lab.cell.bottom].normal_velocity = half_height * (1 - factor_per_step) / dt;
    sim.walls[lab.cell.top].normal_velocity = half_height * (1 - factor_per_step) / dt;
    sim.walls[lab.cell.lateral].radius_rate = -lab.cell.radius(sim) * (1 - factor_per_step) / dt;
    sim.advance();
  }
  for (Wall& w : sim.walls) w.normal_velocity = w.radius_rate = 0.0;
}

}  // namespace grainlab
