#pragma once
// How long one cache line takes to travel between the cores that two threads run on: the
// latency that every value one thread writes and the other then reads pays, so the price of
// the data that crosses between the threads' particles at each step (the pair pass reads the
// partners a neighbouring thread has just moved; docs/performance.md, round nine). On one VM it
// ranged from 56 to 257 ns within an hour, and the 2-thread benchmark moved with it: `grainlab
// bench` prints it beside its rate so that 2-thread figures can be compared.
#include <cstdint>

namespace grainlab {

struct CoreToCoreLatency {
  bool measured = false;  // false: fewer than two processors, or the two threads shared one
  double one_way_ns = 0.0;  // half the median round trip of a cache line, ns
};

// Two threads pass a counter back and forth through one cache line, `round_trips` times in
// `samples` runs; the median run's time per round trip, halved. Gives up (measured = false)
// within about `give_up_s` seconds when the threads cannot run at the same time.
CoreToCoreLatency measure_core_to_core_latency(std::uint32_t samples = 5, std::uint32_t round_trips = 20000,
                                               double give_up_s = 0.5);

}  // namespace grainlab
