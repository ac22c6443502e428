// The cache-line latency that `grainlab bench` prints beside its rate (bench/core_to_core.hpp).
// Only what the measurement promises is checked, never a time it should take: no work asked
// for gives no figure, and a figure, where there is one, is a one-way latency of a machine
// (above 1 ns, the fastest core-to-core transfer there is, and below 1 ms, a scheduler's slice).
#include <gtest/gtest.h>

#include <cmath>

#include "bench/core_to_core.hpp"

using namespace grainlab;

TEST(CoreToCore, NoRoundTripsGiveNoFigure) {
  EXPECT_FALSE(measure_core_to_core_latency(5, 0).measured);
  EXPECT_FALSE(measure_core_to_core_latency(0, 1000).measured);
}

TEST(CoreToCore, AFigureIsAOneWayLatency) {
  const CoreToCoreLatency c = measure_core_to_core_latency(3, 2000, 2.0);
  if (!c.measured) GTEST_SKIP() << "one processor, or the two threads could not run at once";
  EXPECT_TRUE(std::isfinite(c.one_way_ns));
  EXPECT_GT(c.one_way_ns, 1.0);
  EXPECT_LT(c.one_way_ns, 1e6);
}
