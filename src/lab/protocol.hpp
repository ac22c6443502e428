#pragma once
// A triaxial test protocol (the cylinder or the periodic-cell wing): material, specimen (or a saved state to start from), servo and
// output settings, and an ordered list of stages with stop conditions. Read from TOML; every
// key is documented in docs/protocol-reference.md.
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "control/servo.hpp"
#include "lab/psd.hpp"
#include "lab/run_settings.hpp"
#include "lab/stage.hpp"
#include "model/material.hpp"

namespace grainlab {

struct SpecimenSpec {
  std::size_t particle_count = 0;           // or diameter
  double diameter = 0.0;                    // m
  double height_to_diameter = 2.0;
  GradingCurve grading = GradingCurve::toyoura_like();
  double min_diameter_ratio = 10.0;         // D / d_max criterion (Head 1994, the paper)
  bool allow_small_diameter_ratio = false;
  std::uint64_t seed = 1;
  double confining_stress = 200e3;          // Pa, p'0 of the isotropic consolidation
  std::optional<double> target_void_ratio;  // e0 at p'0
  bool target_is_interior = false;          // which void ratio the target refers to
  double void_ratio_tolerance = 0.003;
  bool densest_if_unreachable = false;      // a target denser than the densest packing: use the densest
  std::optional<double> compaction_friction;  // used as is when no target is given
  int max_trials = 8;
  std::uint64_t growth_steps = 4000;        // radius expansion of the random cloud
  double stress_tolerance = 0.005;          // equilibrium: |sigma - target| / target
  double unbalanced_force_limit = 0.01;     // equilibrium: mean unbalanced force / mean contact force
  double compaction_unbalanced_force_limit = 0.05;  // the same while compacting at the reduced friction
  double compaction_damping = 0.7;          // local damping while compacting (PFC's default 0.7); the test value after
};

// The specimen's boundary: the rigid-wall cylinder (lab/triaxial/) or the deformable periodic
// cell (lab/periodic/, docs/physics.md §13). Key `boundary` of [specimen] or [start].
enum class Boundary { rigid_walls, periodic };

struct ProtocolSpec {
  std::string file;
  Boundary boundary = Boundary::rigid_walls;
  Material grain, wall;
  double time_step_factor = 0.5;            // x Rayleigh step of the smallest particle (docs/performance.md "The time step")
  double local_damping = 0.1;               // the paper's value
  double density_scaling = 1.0;             // mass multiplier (off = 1)
  ServoSettings servo;
  ServoSettings preparation_servo{0.5, 100.0};
  std::optional<SpecimenSpec> specimen;     // prepare a new specimen ...
  std::string start_state;                  // ... or start from a saved state
  std::string start_state_location;         // "file:line" of start.state, for errors about that file
  std::vector<StageSpec> stages;
  RunSettings run;                          // series, checkpoints, progress, threads, quasi-static limit
  // The model keys this file gives itself ("simulation.local_damping", "material", ...), each
  // with its "file:line": a [start] protocol applies them to its state or refuses them
  // (apply_start_protocol), never ignores them.
  std::map<std::string, std::string> given_model_keys;
  // How the protocol's stages are controlled: its servo and equilibrium criterion.
  StageControl stage_control() const;
};

// Reads and validates; throws ConfigError with file, line, key and reason.
ProtocolSpec load_protocol(const std::string& file);

// A [start] protocol's model keys on the state it starts from (lab/start_protocol.cpp):
// simulation.local_damping is applied; simulation.time_step_factor sets the time step to that
// factor of the Rayleigh step of the state's smallest sphere (the state's own step is kept
// where the two agree to 1e-12); simulation.density_scaling, [material] and [wall_material] must
// agree with the state (its masses and materials are the specimen's), and [compaction_servo]
// is refused (only a preparation uses it): ConfigError with the key, its line and the reason.
// `state_density_scaling`: the scaling the state's specimen was prepared with.
void apply_start_protocol(const ProtocolSpec& spec, Simulation& sim, double state_density_scaling);

}  // namespace grainlab
