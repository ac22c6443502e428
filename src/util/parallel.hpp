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
#pragma omp parallel for schedule(static, 256)
    for (std::size_t i = 0; i < n; ++i) body(i);
  } else {
    for (std::size_t i = 0; i < n; ++i) body(i);
  }
}

}  // namespace grainlab
