#include "bench/core_to_core.hpp"

#include <algorithm>
#include <atomic>
#include <vector>

#include <omp.h>

namespace grainlab {

namespace {

// One run: thread 0 writes an odd value and waits for the next even one, thread 1 answers.
// Seconds per round trip, or a negative value when the deadline passed first.
double round_trip_seconds(std::uint32_t round_trips, double deadline) {
  alignas(64) std::atomic<std::uint64_t> ball{0};
  alignas(64) std::atomic<bool> abandoned{false};
  double seconds = -1.0;
#pragma omp parallel num_threads(2)
  {
    const bool server = omp_get_thread_num() == 0;
    if (omp_get_num_threads() == 2) {
      // Waits until the ball holds `value`; false when the run is abandoned.
      auto wait_for = [&](std::uint64_t value) {
        for (std::uint32_t spins = 1;; ++spins) {
          if (ball.load(std::memory_order_acquire) == value) return true;
          if (spins % 4096 == 0 && (abandoned.load(std::memory_order_relaxed) || omp_get_wtime() > deadline)) {
            abandoned.store(true, std::memory_order_relaxed);
            return false;
          }
        }
      };
#pragma omp barrier
      const double start = omp_get_wtime();
      bool complete = true;
      for (std::uint64_t r = 0; r < round_trips && complete; ++r) {
        if (server) {
          ball.store(2 * r + 1, std::memory_order_release);
          complete = wait_for(2 * r + 2);
        } else {
          complete = wait_for(2 * r + 1);
          if (complete) ball.store(2 * r + 2, std::memory_order_release);
        }
      }
      if (server && complete) seconds = (omp_get_wtime() - start) / round_trips;
    }
  }
  return seconds;
}

}  // namespace

CoreToCoreLatency measure_core_to_core_latency(std::uint32_t samples, std::uint32_t round_trips, double give_up_s) {
  CoreToCoreLatency result;
  if (omp_get_num_procs() < 2 || samples == 0 || round_trips == 0) return result;
  const double deadline = omp_get_wtime() + give_up_s;
  std::vector<double> runs;
  for (std::uint32_t s = 0; s < samples; ++s) {
    const double t = round_trip_seconds(round_trips, deadline);
    if (t < 0.0) return result;
    runs.push_back(t);
  }
  std::nth_element(runs.begin(), runs.begin() + runs.size() / 2, runs.end());
  result.measured = true;
  result.one_way_ns = 0.5e9 * runs[runs.size() / 2];
  return result;
}

}  // namespace grainlab
