#pragma once
// How a lab run records and guards itself, for every kind of test: series and ParaView
// schedules, checkpoints, progress, the quasi-static check. From a protocol's [output] and
// [simulation] tables (docs/protocol-reference.md).
#include <algorithm>
#include <cstdint>
#include <optional>

#include "engine/simulation.hpp"
#include "lab/instability.hpp"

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
  // Verlet skin / smallest diameter ([simulation] verlet_skin_factor; LAMMPS `neighbor`): a
  // fixed skin. Unset: the engine chooses it at each rebuild within kSkinFactorRange.
  std::optional<double> skin_factor;
  OnsetCriterion instability;               // [instability]: the W2^P onset's windows (lab/instability.hpp)
};

// The range of the adaptive skin, as fractions of the smallest diameter (geometry/verlet_skin.hpp).
// The top is LAMMPS's granular examples' 0.1 d, which a compaction needs (its grains move fast:
// a list lives 5 steps at 0.02 d_min, 27 at 0.1); the shearing stages settle near 0.02
// (docs/performance.md "Round five").
struct SkinFactorRange { double min, max; };
inline constexpr SkinFactorRange kSkinFactorRange{0.01, 0.1};

// The skin of `factor` for a model whose smallest sphere has diameter d_min, m.
inline double verlet_skin(double factor, double d_min) { return factor * d_min; }

// The largest skin a run's model can have, m.
inline double largest_verlet_skin(const RunSettings& run, double d_min) {
  return verlet_skin(run.skin_factor.value_or(kSkinFactorRange.max), d_min);
}

// Sets the run's skin on `settings`: fixed at verlet_skin_factor, or the adaptive range.
inline void set_verlet_skin(Settings& settings, const RunSettings& run, double d_min) {
  settings.skin = largest_verlet_skin(run, d_min);
  settings.min_skin = run.skin_factor ? 0.0 : verlet_skin(kSkinFactorRange.min, d_min);
}

// The run's settings on a model read from a state (a start state, a checkpoint, a preparation
// checkpoint), which holds neither: the thread count and the skin. A list built with a skin
// outside the run's is rebuilt.
inline void apply_run_settings(Simulation& sim, const RunSettings& run) {
  sim.settings.threads = run.threads;
  if (sim.particles.size() == 0) return;
  const double d_min = 2 * *std::min_element(sim.particles.radius.begin(), sim.particles.radius.end());
  set_verlet_skin(sim.settings, run, d_min);
  const double lo = sim.settings.min_skin > 0 ? sim.settings.min_skin : sim.settings.skin;
  if (sim.neighbors.skin < lo || sim.neighbors.skin > sim.settings.skin) sim.invalidate_neighbors();
}

// A freshly placed cloud made a model of its own, as every boundary's preparer makes it: the
// density (mass) scaling applied (off by default: 1), the time step and local damping set, the
// run's skin and threads, the contact tables built.
inline void initialize_placed_model(Simulation& sim, double density_scaling, double time_step, double local_damping,
                                    const RunSettings& run, double d_min) {
  for (std::size_t i = 0; i < sim.particles.size(); ++i) {
    sim.particles.mass[i] *= density_scaling;
    sim.particles.inertia[i] *= density_scaling;
  }
  sim.settings.time_step = time_step;
  sim.settings.local_damping = local_damping;
  set_verlet_skin(sim.settings, run, d_min);
  sim.settings.threads = run.threads;
  sim.initialize();
}

}  // namespace grainlab
