#pragma once
// A protocol run stopped in mid-stage as Ctrl-C stops it: a SIGINT raised by the stage observer
// after `steps` steps of a stage; the runner finishes the step, writes a checkpoint and throws
// Interrupted. For the tests that resume it and compare with an uninterrupted run.
#include <gtest/gtest.h>

#include <csignal>
#include <cstdint>
#include <string>

#include "lab/protocol.hpp"
#include "lab/run/protocol_run.hpp"
#include "util/interrupt.hpp"

namespace grainlab::test {

inline void run_interrupted_after(const std::string& protocol_file, const std::string& directory, std::uint64_t steps) {
  TriaxialTest cut(load_protocol(protocol_file), directory);
  cut.quiet = true;
  cut.overwrite = true;
  cut.set_stage_observer([](std::uint64_t) {
    interrupt_signal().store(SIGINT);
    return false;
  }, steps);
  EXPECT_THROW(cut.run(), Interrupted);
  interrupt_signal().store(0);
}

}  // namespace grainlab::test
