#include "lab/periodic/cell_preparation.hpp"

#include <algorithm>
#include <cmath>
#include <fmt/format.h>
#include <set>

#include "lab/friction_search.hpp"
#include "measure/anisotropy.hpp"
#include "util/interrupt.hpp"

namespace grainlab {

namespace {
constexpr double kPa = 1e3;
double seconds_since(Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); }
}  // namespace

CellPreparation::CellPreparation(const ProtocolSpec& spec, PeriodicCellWing& wing, StageRunner& runner, bool quiet)
    : spec_(spec), wing_(wing), runner_(runner), sim(wing.sim), quiet_(quiet) {}

// Random sequential addition in the cubic cell [0, edge)^3, largest first, overlaps tested by
// minimum image over a grid of cells no smaller than d_max.
void CellPreparation::place_gas(const std::vector<double>& diameters, double edge, Random& random) {
  PeriodicBox box;
  box.hi = {edge, edge, edge};
  const int cells = std::max(1, static_cast<int>(edge / diameters.front()));
  std::vector<std::vector<std::uint32_t>> grid(static_cast<std::size_t>(cells) * cells * cells);
  auto coord = [&](double x) { return std::clamp(static_cast<int>(x / edge * cells), 0, cells - 1); };
  for (const double d : diameters) {
    if (const int signal = interrupt_signal().load()) throw Interrupted{signal, "", "while placing the particles"};
    const double r = 0.5 * d;
    bool placed = false;
    for (int attempt = 0; attempt < 20000 && !placed; ++attempt) {
      const Vec3 x{random.uniform() * edge, random.uniform() * edge, random.uniform() * edge};
      const int c[3] = {coord(x.x), coord(x.y), coord(x.z)};
      std::set<std::size_t> near;  // neighbouring cells, once each (fewer than 3 per axis wrap onto themselves)
      for (int dz = -1; dz <= 1; ++dz)
        for (int dy = -1; dy <= 1; ++dy)
          for (int dx = -1; dx <= 1; ++dx)
            near.insert((static_cast<std::size_t>((c[2] + dz + cells) % cells) * cells + (c[1] + dy + cells) % cells) *
                            cells + (c[0] + dx + cells) % cells);
      bool free = true;
      for (const std::size_t cell : near) {
        for (const std::uint32_t q : grid[cell]) {
          const double reach = r + sim.particles.radius[q];
          if (norm2(box.minimum_image(sim.particles.position[q] - x)) < reach * reach) { free = false; break; }
        }
        if (!free) break;
      }
      if (!free) continue;
      grid[(static_cast<std::size_t>(c[2]) * cells + c[1]) * cells + c[0]].push_back(
          static_cast<std::uint32_t>(sim.particles.size()));
      sim.particles.add(x, r, {}, {}, 0, spec_.grain.density);
      placed = true;
    }
    if (!placed) throw std::runtime_error("specimen generation: could not place a particle without overlap in the cell");
  }
  sim.settings.periodic = box;
}

double periodic_cell_edge(const ProtocolSpec& spec, const SpecimenPlan& plan) {
  // The cubic cell at e0: V_s (1 + e) = edge^3.
  return std::cbrt(plan.solid_volume * (1 + spec.specimen->target_void_ratio.value_or(0.6)));
}

double smallest_periodic_cell_edge(const ProtocolSpec& spec, const SpecimenPlan& plan) {
  // Minimum image needs every cutoff below half the edge (geometry/neighbor_list.hpp), with a
  // margin for the compaction's overshoot.
  return 2.5 * (plan.d_max + largest_verlet_skin(spec.run, plan.d_min));
}

double refuse_small_cell(const ProtocolSpec& spec, const SpecimenPlan& plan) {
  const double edge = periodic_cell_edge(spec, plan), smallest = smallest_periodic_cell_edge(spec, plan);
  if (edge < smallest)
    throw ConfigError(fmt::format("{}: key 'specimen.particles': the periodic cell would be {:.3f} mm = {:.2f} d_max at "
                                  "e0, below the {:.3f} mm (2.5 (d_max + skin)) a cell needs; use more particles",
                                  spec.file, edge * 1e3, edge / plan.d_max, smallest * 1e3));
  return edge;
}

nlohmann::json CellPreparation::run() {
  const SpecimenSpec& s = *spec_.specimen;
  const auto start = Clock::now();
  Random random{s.seed};
  CellLabState& lab = wing_.lab;

  // 1. Particle sizes: the cylinder's plan, the same draw.
  const SpecimenPlan plan = plan_specimen(spec_, random);
  lab.mean_diameter = plan.d_mean;
  lab.max_diameter = plan.d_max;
  lab.grain_friction = spec_.grain.friction;
  lab.density_scaling = spec_.density_scaling;
  const double edge_final = refuse_small_cell(spec_, plan);
  nlohmann::json report;
  report["boundary"] = "periodic";
  report["particles"] = plan.diameters.size();
  report["cell_edge_over_dmax"] = edge_final / plan.d_max;
  report["d_max_m"] = plan.d_max;
  report["d_min_m"] = plan.d_min;
  report["d_mean_m"] = plan.d_mean;

  // 2. The random gas, frictionless.
  sim = Simulation{};
  Material prep_grain = spec_.grain;
  prep_grain.friction = 0.0;
  sim.materials = {prep_grain};
  place_gas(plan.diameters, std::cbrt(plan.solid_volume / kCellGasSolidFraction), random);
  initialize_placed_model(sim, spec_.density_scaling, plan.time_step, spec_.local_damping, spec_.run, plan.d_min);
  const Simulation gas = sim;

  // 3. Compaction to p'0 and the friction search for a target e0 (the same as the cylinder's).
  Simulation best;
  PreparationTrial best_trial{};
  double best_error = INFINITY;
  auto trial = [&](double friction) {
    Simulation result;
    const PreparationTrial t = compaction_trial(gas, friction, result);
    trials.push_back(t);
    if (!quiet_)
      fmt::print("  compaction trial {}: friction {:.4f} -> e = {:.4f} (cell), {} steps, {:.1f} s\n", trials.size(),
                 friction, t.void_ratio_chamber, t.steps, t.wall_seconds);
    const double error = s.target_void_ratio ? std::abs(t.void_ratio_chamber - *s.target_void_ratio) : 0.0;
    if (error < best_error) best_error = error, best_trial = t, best = std::move(result);
    return t.void_ratio_chamber;
  };
  const std::string note = search_compaction_friction(
      spec_, trial, [&] { return std::pair<double, double>{best_trial.void_ratio_chamber, best_trial.compaction_friction}; });
  if (!note.empty()) {
    report["target_not_reached"] = note;
    if (!quiet_) fmt::print("  {}\n", note);
  }
  sim = std::move(best);
  sim.settings.periodic->velocity_gradient = {};  // the cell stands still between stages
  lab.reference_length = sim.settings.periodic->length();
  lab.random_state = random.state;
  const CellMeasures m = wing_.measure();
  const Anisotropy fabric = measure_anisotropy(sim, m.stress_contacts);
  report["time_step_s"] = sim.settings.time_step;
  report["trials"] = nlohmann::json::array();
  for (const auto& t : trials) report["trials"].push_back(trial_json(t));
  report["compaction_friction"] = best_trial.compaction_friction;
  // No wall layer: the chamber and interior void ratios are both the cell's.
  report["void_ratio_chamber"] = m.void_ratio;
  report["void_ratio_interior"] = m.void_ratio;
  report["target_void_ratio"] = s.target_void_ratio ? nlohmann::json(*s.target_void_ratio) : nlohmann::json();
  report["deviatoric_fabric"] = fabric.fabric_deviatoric;
  report["p_contacts_kPa"] = m.contacts.mean / kPa;
  report["coordination"] = m.coordination;
  report["cell_edges_m"] = {m.length.x, m.length.y, m.length.z};
  report["wall_seconds"] = seconds_since(start);
  if (!quiet_)
    fmt::print("prepared: {} particles in a periodic cell of {:.3f} x {:.3f} x {:.3f} mm, e0 = {:.4f}, p' = {:.1f} kPa "
               "(contacts), Phi_d = {:.4f}, {} trials, {:.1f} s\n",
               sim.particles.size(), 1e3 * m.length.x, 1e3 * m.length.y, 1e3 * m.length.z, m.void_ratio,
               m.contacts.mean / kPa, fabric.fabric_deviatoric, trials.size(), seconds_since(start));
  return report;
}

// One compaction trial (lab/friction_search) on a copy of the gas; the model is restored after.
PreparationTrial CellPreparation::compaction_trial(const Simulation& gas, double friction, Simulation& out) {
  const auto start = Clock::now();
  Simulation keep = std::move(sim);
  sim = gas;
  const std::uint64_t step0 = sim.step;
  run_compaction_trial(runner_, sim, spec_, friction, wing_.lab.grain_friction);
  const CellMeasures m = wing_.measure();
  const PreparationTrial trial{friction, m.void_ratio, m.void_ratio, sim.step - step0, seconds_since(start)};
  out = std::move(sim);
  sim = std::move(keep);
  return trial;
}

}  // namespace grainlab
