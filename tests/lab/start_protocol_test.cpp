// A [start] protocol's model keys (lab/start_protocol.cpp): each is applied to the
// state or refused with its line and reason, never ignored. local_damping and
// time_step_factor are applied (the step from the state's smallest sphere; the state's own
// kept to the bit where they agree); density_scaling, [material] and [wall_material] must agree
// with the state; [compaction_servo] is refused. `grainlab check` reports the same.
#include <gtest/gtest.h>

#include <string>

#include "io/state_file.hpp"
#include "io/toml_reader.hpp"
#include "lab/protocol.hpp"
#include "lab/run/protocol_run.hpp"
#include "support/files.hpp"
#include "support/tiny_runs.hpp"

using namespace grainlab;
using namespace grainlab::test;

namespace {

std::string folder() { return temp_folder("grainlab-start-protocol-tests"); }

// The tiny specimen's state with `keys` before its one short stage; the loaded model.
TriaxialTest loaded(const std::string& name, const std::string& keys) {
  const std::string file = write_file(folder(), name + ".toml", keys + "\n" + tiny_protocol(10));
  TriaxialTest test(load_protocol(file), folder() + "/" + name);
  test.quiet = true;
  test.load_protocol_start_state();
  return test;
}

std::string refusal(const std::string& name, const std::string& keys) {
  try {
    loaded(name, keys);
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "accepted";
}

Simulation saved_state() {
  Simulation sim;
  std::vector<char> extra;
  load_state(tiny_consolidated_state(), sim, extra);
  return sim;
}

}  // namespace

TEST(StartProtocol, DampingAndTimeStepFactorAreAppliedToTheState) {
  const Simulation state = saved_state();
  // The tiny specimen was prepared with the defaults: damping 0.1, factor 0.5.
  TriaxialTest same = loaded("same", "[simulation]\nlocal_damping = 0.1\ntime_step_factor = 0.5\n");
  EXPECT_EQ(same.sim().settings.time_step, state.settings.time_step);  // agrees: the state's own, to the bit
  EXPECT_EQ(same.sim().settings.local_damping, 0.1);
  TriaxialTest changed = loaded("changed", "[simulation]\nlocal_damping = 0.3\ntime_step_factor = 0.25\n");
  EXPECT_EQ(changed.sim().settings.local_damping, 0.3);
  EXPECT_NEAR(changed.sim().settings.time_step / state.settings.time_step, 0.5, 1e-12);
  TriaxialTest untouched = loaded("untouched", "");
  EXPECT_EQ(untouched.sim().settings.time_step, state.settings.time_step);
  EXPECT_EQ(untouched.sim().settings.local_damping, state.settings.local_damping);
}

TEST(StartProtocol, KeysThatWouldChangeTheSpecimenAreRefusedWithTheReason) {
  EXPECT_NE(refusal("scaling", "[simulation]\ndensity_scaling = 100.0\n")
                .find("key 'simulation.density_scaling': 100 differs from the 1 the start state's specimen was prepared "
                      "with; a [start] run keeps the masses of its state"),
            std::string::npos);
  EXPECT_NE(refusal("grain", "[material]\nfriction = 0.5\n")
                .find("key 'material': the grain's friction (0.5 here, 0.3 in the state) differs"),
            std::string::npos);
  EXPECT_NE(refusal("walls", "[wall_material]\nfriction = 0.2\n")
                .find("key 'wall_material': the walls' friction (0.2 here, 0 in the state) differs"),
            std::string::npos);
  EXPECT_NE(refusal("servo", "[compaction_servo]\ngain_factor = 0.4\n")
                .find("key 'compaction_servo': only a specimen's preparation uses it"),
            std::string::npos);
  // The same values as the state's are no change: accepted.
  EXPECT_EQ(refusal("agree", "[material]\nfriction = 0.3\n[simulation]\ndensity_scaling = 1.0\n"), "accepted");
}

TEST(StartProtocol, CheckSaysWhatTheRunWillDo) {
  const std::string file = write_file(folder(), "check.toml", "[simulation]\ntime_step_factor = 0.25\n" + tiny_protocol(10));
  const std::string log = folder() + "/check.log";
  ASSERT_EQ(shell(kGrainlab + " check " + file + " > " + log + " 2>&1"), 0) << read_file(log);
  EXPECT_NE(read_file(log).find("(0.25 x the Rayleigh step of the smallest sphere)"), std::string::npos) << read_file(log);
  const std::string plain = write_file(folder(), "plain.toml", tiny_protocol(10));
  ASSERT_EQ(shell(kGrainlab + " check " + plain + " > " + log + " 2>&1"), 0) << read_file(log);
  EXPECT_NE(read_file(log).find("(the start state's)"), std::string::npos) << read_file(log);
  const std::string bad = write_file(folder(), "bad.toml", "[material]\nfriction = 0.5\n" + tiny_protocol(10));
  EXPECT_EQ(shell(kGrainlab + " check " + bad + " > " + log + " 2>&1"), 2) << read_file(log);
  EXPECT_NE(read_file(log).find("key 'material': the grain's friction"), std::string::npos) << read_file(log);
}
