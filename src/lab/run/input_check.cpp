#include "lab/run/input_check.hpp"

#include <algorithm>
#include <cmath>
#include <fmt/format.h>
#include <optional>

#include "io/scene_loader.hpp"
#include "io/toml_reader.hpp"
#include "lab/protocol.hpp"
#include "lab/run/protocol_run.hpp"
#include "lab/run/wing_registry.hpp"

namespace grainlab {

bool is_protocol_file(const std::string& file) {
  const toml::table t = parse_toml_file(file);
  return t.contains("specimen") || t.contains("start") || t.contains("stages");
}

namespace {

std::string check_protocol(const std::string& file) {
  const ProtocolSpec spec = load_protocol(file);
  if (spec.specimen) check_specimen_size(spec);  // before anything is drawn
  // [start]: the state, read and the protocol's model keys applied to it (or refused) as a run
  // does, before the protocol is called valid.
  std::optional<TriaxialTest> start;
  if (!spec.specimen) {
    start.emplace(spec, "");
    start->quiet = true;
    start->load_protocol_start_state();
  }
  std::size_t particles = 0;
  double time_step = 0.0;
  std::string specimen;
  if (spec.specimen) {
    // The sizes the preparation will draw (same seed, same function), the specimen they make,
    // and the refusals the preparation would make of it.
    const SpecimenSpec& s = *spec.specimen;
    Random random{s.seed};
    const SpecimenPlan plan = plan_specimen(spec, random);
    particles = plan.diameters.size();
    time_step = plan.time_step;
    const std::unique_ptr<TestWing> wing = make_wing(spec);
    wing->refuse_unpreparable(plan);
    specimen = "  specimen: " + wing->describe_plan(plan) + "\n";
  } else {
    const Simulation& state = start->sim();
    particles = state.particles.size();
    time_step = state.settings.time_step;
    specimen = fmt::format("  starts from {}: {} particles at step {}\n", spec.start_state, particles, state.step);
  }
  std::string out = fmt::format("{}: valid protocol, {} stages\n", file, spec.stages.size()) + specimen;
  if (spec.specimen || spec.given_model_keys.count("simulation.time_step_factor"))
    out += fmt::format("  time step {:.4g} s ({} x the Rayleigh step of the smallest sphere)\n", time_step,
                       spec.time_step_factor);
  else
    out += fmt::format("  time step {:.4g} s (the start state's)\n", time_step);
  // The length of each stage in steps where its stops fix it, and its cost in particle-steps:
  // `grainlab bench` measures this machine's microseconds per particle-step (docs/performance.md).
  for (const StageSpec& st : spec.stages) {
    double steps = NAN;
    if (st.stop.max_steps) steps = static_cast<double>(*st.stop.max_steps);
    if (st.stop.axial_strain && st.axial_strain_rate > 0 && st.type != StageType::cyclic)
      steps = std::min(std::isnan(steps) ? INFINITY : steps, *st.stop.axial_strain / (st.axial_strain_rate * time_step));
    if (st.stop.time) steps = std::min(std::isnan(steps) ? INFINITY : steps, *st.stop.time / time_step);
    // A strain-controlled cycle runs 4 amplitudes at the loading rate.
    if (st.type == StageType::cyclic && st.cyclic.control == CyclicControl::strain && st.stop.cycles)
      steps = std::min(std::isnan(steps) ? INFINITY : steps,
                       *st.stop.cycles * 4 * st.cyclic.axial_strain_amplitude / (st.axial_strain_rate * time_step));
    const std::string name = fmt::format("  stage {} ({})", st.name, stage_type_name(st.type));
    if (std::isnan(steps) && st.type == StageType::cyclic)
      out += fmt::format("{}: ends at liquefaction or after {}; a stress-controlled cycle lasts as long as the "
                         "specimen's strain takes at the loading rate\n", name,
                         st.stop.cycles ? fmt::format("{} cycles", *st.stop.cycles) : std::string("its other stops"));
    else if (std::isnan(steps))
      out += fmt::format("{}: ends on a stress or instability condition; length not known in advance\n", name);
    else
      out += fmt::format("{}: at most {:.3g} steps, {:.3g} particle-steps (times the microseconds per "
                         "particle-step `grainlab bench` measures here)\n", name, steps, steps * particles);
  }
  return out;
}

std::string check_scene(const std::string& file) {
  const Scene scene = load_scene(file);
  return fmt::format("{}: valid scene — {} particles, {} walls, {} materials, {} steps ({:.4g} s simulated)\n", file,
                     scene.simulation.particles.size(), scene.simulation.walls.size(), scene.simulation.materials.size(),
                     scene.steps, scene.steps * scene.simulation.settings.time_step) +
         scene_time_step_text(scene);
}

}  // namespace

void refuse_unpreparable_specimen(const ProtocolSpec& spec) {
  if (!spec.specimen) return;
  check_specimen_size(spec);  // before anything is drawn
  Random random{spec.specimen->seed};
  const SpecimenPlan plan = plan_specimen(spec, random);
  make_wing(spec)->refuse_unpreparable(plan);
}

void validate_protocol_file(const std::string& file) { refuse_unpreparable_specimen(load_protocol(file)); }

std::string check_input(const std::string& file) {
  return is_protocol_file(file) ? check_protocol(file) : check_scene(file);
}

}  // namespace grainlab
