#pragma once
// Loops over particles, pairs or wall candidates. Each index writes only its own outputs, so
// results never depend on the thread count. Small loops run serially: an OpenMP region costs
// microseconds, more than a few hundred contacts.
#include <cstddef>

namespace grainlab {

constexpr std::size_t kParallelThreshold = 2048;

template <class Body>
inline void for_each_index(std::size_t n, Body&& body) {
  if (n >= kParallelThreshold) {
    // Contiguous ranges, one per thread: each thread then works on the same particles in every
    // loop of a step (and on the same force blocks, contact/pair_forces.cpp), so their data
    // stays in its core's cache instead of moving between cores.
#pragma omp parallel for schedule(static)
    for (std::size_t i = 0; i < n; ++i) body(i);
  } else {
    for (std::size_t i = 0; i < n; ++i) body(i);
  }
}

}  // namespace grainlab
