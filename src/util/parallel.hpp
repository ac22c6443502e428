#pragma once
// Loops over particles, pairs or wall candidates. Each index writes only its own outputs, so
// results never depend on the thread count. Small loops run serially: an OpenMP region costs
// microseconds, more than a few hundred contacts.
//
// Thread counts: every parallel region of the engine takes its team size from the model
// (Settings::threads) through a `threads` argument and the OpenMP num_threads clause, never
// from omp_set_num_threads: two models with different thread counts can then run in one
// process, and the engine leaves the process-wide OpenMP setting to the application.
#include <cstddef>

#include <omp.h>

namespace grainlab {

constexpr std::size_t kParallelThreshold = 2048;

// The team size of a region for a requested thread count: `threads` when positive, otherwise
// (0 = "OpenMP default") the process's current default, omp_get_max_threads(). The clause
// num_threads(0) is not allowed, hence the translation.
inline int team_size(int threads) { return threads > 0 ? threads : omp_get_max_threads(); }

template <class Body>
inline void for_each_index(std::size_t n, int threads, Body&& body) {
  if (n >= kParallelThreshold) {
    // Contiguous ranges, one per thread: each thread then works on the same particles in every
    // loop of a step (and on the same force blocks, contact/pair_forces.cpp), so their data
    // stays in its core's cache instead of moving between cores.
#pragma omp parallel for schedule(static) num_threads(team_size(threads))
    for (std::size_t i = 0; i < n; ++i) body(i);
  } else {
    for (std::size_t i = 0; i < n; ++i) body(i);
  }
}

// Batches of a loop over `work` items (e.g. 64 wall candidates each): in parallel, one
// contiguous range of batches per thread, when the items are many enough.
template <class Body>
inline void for_each_batch(std::size_t batches, std::size_t work, int threads, Body&& body) {
  if (work >= kParallelThreshold) {
#pragma omp parallel for schedule(static) num_threads(team_size(threads))
    for (std::size_t b = 0; b < batches; ++b) body(b);
  } else {
    for (std::size_t b = 0; b < batches; ++b) body(b);
  }
}

}  // namespace grainlab
