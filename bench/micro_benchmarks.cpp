// Micro-benchmarks of the three stages of a step on the standard workload (bench/README:
// 33,480 Hertz–Mindlin spheres, dense periodic packing at ~200 kPa). Not run by ctest.
//   ./build/grainlab_micro_benchmarks [--benchmark_filter=...]   (from the repository root)
// GRAINLAB_PACKING overrides the packing path (default bench/packing-33480.txt).
#include <benchmark/benchmark.h>

#include <cstdlib>

#include "bench/standard_workload.hpp"
#include "contact/pair_forces.hpp"
#include "integrate/leapfrog.hpp"

using namespace grainlab;

namespace {

// The workload after 200 steps, so that tangential history and velocities are non-trivial.
Simulation& workload() {
  static Simulation sim = [] {
    const char* path = std::getenv("GRAINLAB_PACKING");
    Simulation s = make_standard_workload(read_packing(path ? path : "bench/packing-33480.txt"));
    for (int k = 0; k < 200; ++k) s.advance();
    return s;
  }();
  return sim;
}

void set_counters(benchmark::State& state, const Simulation& sim) {
  const double particles = static_cast<double>(sim.particles.size());
  state.counters["us_per_particle"] =
      benchmark::Counter(particles * 1e-6, benchmark::Counter::kIsIterationInvariantRate | benchmark::Counter::kInvert);
  state.counters["pairs_per_particle"] = static_cast<double>(sim.neighbors.pair_count()) / particles;
}

// Contact kernel: every listed pair (Hertz–Mindlin, tangential history), accumulated into the
// particle forces in fixed blocks, cross pairs included.
void BM_PairForces(benchmark::State& state) {
  Simulation& sim = workload();
  CrossPairForces cross;
  for (auto _ : state) {
    accumulate_pair_forces(sim.particles, sim.pair_properties(), sim.settings.contact_law, sim.settings.time_step,
                           sim.neighbors, cross, sim.settings.threads);
    benchmark::ClobberMemory();
  }
  set_counters(state, sim);
  state.counters["cross_pair_fraction"] =
      static_cast<double>(sim.neighbors.cross_pair_count()) / static_cast<double>(sim.neighbors.pair_count());
}
BENCHMARK(BM_PairForces)->Unit(benchmark::kMillisecond);

// Neighbour build from scratch (cell grid, Verlet list with skin, history carried over).
void BM_NeighborBuild(benchmark::State& state) {
  Simulation& sim = workload();
  NeighborList list = sim.neighbors;
  for (auto _ : state) {
    list.build(sim.particles.position, sim.particles.radius, sim.settings.skin, sim.settings.periodic,
               sim.settings.threads);
    benchmark::DoNotOptimize(list.partner.data());
  }
  set_counters(state, sim);
}
BENCHMARK(BM_NeighborBuild)->Unit(benchmark::kMillisecond);

// Spatial sort (Morton order, history and pair list carried over, pair list rebuilt), on a copy
// of the workload; LAMMPS-style every 1000 steps, so its cost per step is this / 1000.
void BM_SpatialSort(benchmark::State& state) {
  Simulation sim = workload();
  for (auto _ : state) {
    sim.sort_particles();
    benchmark::DoNotOptimize(sim.particles.position.data());
  }
  set_counters(state, sim);
}
BENCHMARK(BM_SpatialSort)->Unit(benchmark::kMillisecond);

// Leapfrog with local damping and periodic wrap; a copy of the particles, so that the
// workload itself does not drift.
void BM_Integrator(benchmark::State& state) {
  Simulation& sim = workload();
  Particles particles = sim.particles;
  const PeriodicBox box = *sim.settings.periodic;
  for (auto _ : state) {
    integrate_leapfrog(particles, sim.settings.time_step, sim.settings.local_damping, sim.settings.gravity, &box,
                       sim.settings.threads);
    benchmark::ClobberMemory();
  }
  set_counters(state, sim);
}
BENCHMARK(BM_Integrator)->Unit(benchmark::kMillisecond);

// One whole step (integrate, rebuild check, forces).
void BM_Step(benchmark::State& state) {
  Simulation& sim = workload();
  for (auto _ : state) sim.advance();
  set_counters(state, sim);
}
BENCHMARK(BM_Step)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
