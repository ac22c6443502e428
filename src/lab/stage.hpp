#pragma once
// A lab test stage as data: its type (the stress path), rates, targets and stop conditions.
// Shared by every kind of element test (the boundary that applies it is the wing's business).
// Every key is documented in docs/protocol-reference.md.
#include <cstdint>
#include <optional>
#include <string>

#include "control/servo.hpp"

namespace grainlab {

enum class StageType { isotropic, drained, csd, undrained, constant_p, cyclic };
enum class CsdMode { radial_strain, mean_stress_ramp };
// Cyclic loading (lab/cyclic_law.hpp): the axial strain rate is reversed at a deviator stress
// (stress-controlled, q between q_min and q_max) or at an axial strain (strain-controlled, the
// stage axial strain between -amplitude and +amplitude).
enum class CyclicControl { stress, strain };
enum class Drainage { drained, undrained };

const char* stage_type_name(StageType t);

struct StopConditions {
  std::optional<double> q_at_least;         // Pa (control q reaches it)
  std::optional<double> q_below_fraction;   // CSD: q < fraction * held q
  std::optional<double> axial_strain;       // stage axial strain reaches it (compression +)
  std::optional<double> mean_stress_below;  // Pa
  std::optional<double> time;               // s of stage time
  std::optional<std::uint64_t> max_steps;
  bool equilibrium = false;                 // stresses on target and unbalanced force small
  bool instability = false;                 // sustained negative W2^P (docs/physics.md §6.2)
  // Cyclic stages (lab/cyclic_law.hpp):
  std::optional<std::uint64_t> cycles;                // this many full cycles done
  std::optional<double> mean_stress_below_fraction;   // liquefaction: p' < fraction * p' at the stage start
  std::optional<double> double_amplitude_strain;      // liquefaction: eps_a,max - eps_a,min in a cycle reaches it
};

// What a cyclic stage reverses at, and how its lateral boundary is drained.
struct CyclicSpec {
  CyclicControl control = CyclicControl::stress;
  Drainage drainage = Drainage::undrained;
  double q_max = 0.0, q_min = 0.0;          // Pa, stress control (q_min < 0: extension)
  double axial_strain_amplitude = 0.0;      // strain control: single amplitude about the stage start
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
  CyclicSpec cyclic;                        // cyclic stages: axial_strain_rate is the loading speed
  StopConditions stop;
  std::string save_state;                   // file name in the run directory ("" = none)
};

// How a stage is controlled, besides its law: the servo and the equilibrium criterion. The
// protocol's values for its stages; preparation runs its compaction stages with its own.
struct StageControl {
  ServoSettings servo;
  double stress_tolerance = 0.005;        // equilibrium: |sigma - target| / target for every controlled stress
  double unbalanced_force_limit = 0.01;   // equilibrium: mean unbalanced force / mean contact force
};

}  // namespace grainlab
