#pragma once
// A triaxial test protocol: material, specimen (or a saved state to start from), servo and
// output settings, and an ordered list of stages with stop conditions. Read from TOML; every
// key is documented in docs/protocol-reference.md.
#include <optional>
#include <string>
#include <vector>

#include "control/servo.hpp"
#include "engine/state.hpp"
#include "lab/psd.hpp"

namespace grainlab {

enum class StageType { isotropic, drained, csd, undrained, constant_p };
enum class CsdMode { radial_strain, mean_stress_ramp };

struct StopConditions {
  std::optional<double> q_at_least;         // Pa (control q reaches it)
  std::optional<double> q_below_fraction;   // CSD: q < fraction * held q
  std::optional<double> axial_strain;       // stage axial strain reaches it (compression +)
  std::optional<double> mean_stress_below;  // Pa
  std::optional<double> time;               // s of stage time
  std::optional<std::uint64_t> max_steps;
  bool equilibrium = false;                 // stresses on target and unbalanced force small
  bool instability = false;                 // sustained negative W2^P (physics.md §6.2)
};

struct StageSpec {
  std::string name;
  StageType type = StageType::isotropic;
  double axial_strain_rate = 0.0;           // 1/s, compression +
  std::optional<double> mean_stress;        // Pa: isotropic target; constant_p target (default: at stage start)
  std::optional<double> confining_stress;   // Pa: drained sigma_3 (default: radial stress at stage start)
  CsdMode csd_mode = CsdMode::radial_strain;
  double radial_expansion_rate = 0.0;       // 1/s, CSD radial_strain: dR/R per second outward
  double mean_stress_rate = 0.0;            // Pa/s, CSD mean_stress_ramp: dp'/dt magnitude
  std::optional<double> held_q;             // Pa, CSD (default: q at stage start)
  StopConditions stop;
  std::string save_state;                   // file name in the run directory ("" = none)
};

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
  std::optional<double> compaction_friction;  // used as is when no target is given
  int max_trials = 8;
  std::uint64_t growth_steps = 4000;        // radius expansion of the random cloud
  double stress_tolerance = 0.005;          // equilibrium: |sigma - target| / target
  double unbalanced_force_limit = 0.01;     // equilibrium: mean unbalanced force / mean contact force
  double compaction_unbalanced_force_limit = 0.05;  // the same while compacting at the reduced friction
  double compaction_damping = 0.7;          // local damping while compacting (PFC's default 0.7); the test value after
};

struct ProtocolSpec {
  std::string file;
  Material grain, wall;
  double time_step_factor = 0.25;           // x Rayleigh step of the smallest particle
  double local_damping = 0.1;               // the paper's value
  double density_scaling = 1.0;             // mass multiplier (off = 1)
  int threads = 0;
  double inertial_number_limit = 1e-3;      // quasi-static warning threshold (MiDi 2004)
  ServoSettings servo;
  ServoSettings preparation_servo{0.5, 100.0};
  std::optional<SpecimenSpec> specimen;     // prepare a new specimen ...
  std::string start_state;                  // ... or start from a saved state
  std::vector<StageSpec> stages;
  std::uint64_t output_every = 1000;        // steps between series rows
  std::uint64_t check_every = 10;           // steps between stop-condition checks
  std::uint64_t vtk_every = 0;              // steps between ParaView snapshots (0 = none)
  std::uint64_t checkpoint_every = 200000;  // steps between periodic checkpoints
  double checkpoint_minutes = 10.0;         // ... or wall-clock minutes, whichever comes first
  int checkpoints_kept = 3;
  double progress_seconds = 2.0;            // wall-clock seconds between progress lines
};

// Reads and validates; throws ConfigError with file, line, key and reason.
ProtocolSpec load_protocol(const std::string& file);

const char* stage_type_name(StageType t);

}  // namespace grainlab
