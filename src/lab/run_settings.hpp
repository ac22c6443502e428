#pragma once
// How a lab run records and guards itself, for every kind of test: series and ParaView
// schedules, checkpoints, progress, the quasi-static check. From a protocol's [output] and
// [simulation] tables (docs/protocol-reference.md).
#include <algorithm>
#include <cstdint>
#include <optional>

#include "engine/simulation.hpp"

namespace grainlab {

struct RunSettings {
  std::uint64_t output_every = 1000;        // steps between series rows
  std::uint64_t check_every = 10;           // steps between stop-condition checks
  std::uint64_t vtk_every = 0;              // steps between ParaView snapshots (0 = none)
  std::uint64_t checkpoint_every = 200000;  // steps between periodic checkpoints
  double checkpoint_minutes = 10.0;         // ... or wall-clock minutes, whichever comes first
  int checkpoints_kept = 3;
  double progress_seconds = 2.0;            // wall-clock seconds between progress lines
  double inertial_number_limit = 1e-3;      // quasi-static warning threshold (MiDi 2004)
  int threads = 0;                          // 0 = OpenMP default
  // Verlet skin / smallest diameter ([simulation] verlet_skin_factor; LAMMPS `neighbor`). Unset:
  // a preparation uses kDefaultSkinFactor and a test keeps the skin its start state holds.
  std::optional<double> skin_factor;
};

// The preparations' Verlet skin, as a fraction of the smallest diameter: 0.02, 3 um at the quick
// job's 0.15 mm (LAMMPS granular examples use a skin of 0.1-0.3 d, the benchmark here ~1 % of
// the mean diameter). Measured against 0.1 in docs/performance.md ("Round four"): 11-15 %
// faster on a 3,000-sphere stage, 5 % at full size, the same series to the last bit.
inline constexpr double kDefaultSkinFactor = 0.02;

// The skin of `factor` for a model whose smallest sphere has diameter d_min, m.
inline double verlet_skin(double factor, double d_min) { return factor * d_min; }

// The run's settings on a model read from a state (a start state, a checkpoint, a preparation
// checkpoint), which holds neither: the thread count, and the skin of verlet_skin_factor when
// the protocol sets it (the list then rebuilt; without the key the state keeps its own skin).
inline void apply_run_settings(Simulation& sim, const RunSettings& run) {
  sim.settings.threads = run.threads;
  if (!run.skin_factor || sim.particles.size() == 0) return;
  const double d_min = 2 * *std::min_element(sim.particles.radius.begin(), sim.particles.radius.end());
  const double skin = verlet_skin(*run.skin_factor, d_min);
  if (skin == sim.settings.skin) return;
  sim.settings.skin = skin;
  sim.invalidate_neighbors();
}

}  // namespace grainlab
