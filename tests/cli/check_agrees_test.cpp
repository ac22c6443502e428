// `grainlab check` and `grainlab run` refuse the same inputs (lab/run/input_check.hpp):
// the same readers and the same size limits, so a protocol that check passes is never refused
// by run, and one check refuses never starts. Periodic cells around the smallest edge a cell may
// have (2.5 (d_max + skin); check once allowed 2.5 d_max, which run refused), and a cylinder
// below its D/d_max criterion.
#include <gtest/gtest.h>

#include <filesystem>
#include <string>

#include "support/files.hpp"
#include "support/process.hpp"
#include "support/tiny_runs.hpp"

using namespace grainlab::test;

namespace {

std::string folder() { return temp_folder("grainlab-check-agrees-tests"); }

std::string protocol(const std::string& name, const std::string& specimen_keys) {
  return write_file(folder(), name + ".toml",
                    "[specimen]\n" + specimen_keys +
                        "grading_diameter_mm = [0.15, 0.30]\ngrading_passing_percent = [0.0, 100.0]\np0_kPa = 200.0\n"
                        "compaction_friction = 0.1\n[[stages]]\nname = \"s\"\ntype = \"drained\"\n"
                        "axial_strain_rate = 5.0\n[stages.stop]\nmax_steps = 10\n");
}

int exit_code(const std::string& args) {
  return shell("timeout -s KILL 120 " + kGrainlab + " " + args + " > " + folder() + "/last.log 2>&1");
}

}  // namespace

TEST(CheckAgreesWithRun, TheyRefuseTheSameSpecimens) {
  struct Case {
    std::string name, keys;
    int expected;  // both: 2 refused, 0 accepted (and run to its end)
  };
  const std::vector<Case> cases = {
      {"cell-40", "boundary = \"periodic\"\nparticles = 40\n", 2},  // below 2.5 d_max
      {"cell-60", "boundary = \"periodic\"\nparticles = 60\n", 2},  // 2.62 d_max: above 2.5 d_max, below 2.5 (d_max + skin)
      {"cell-80", "boundary = \"periodic\"\nparticles = 80\n", 0},
      {"cylinder-small", "particles = 400\n", 2},                   // D/d_max below 10, not allowed
  };
  for (const Case& c : cases) {
    const std::string file = protocol(c.name, c.keys);
    const int checked = exit_code("check " + file);
    const std::string check_log = read_file(folder() + "/last.log");
    std::filesystem::remove_all(folder() + "/" + c.name);
    const int ran = exit_code("run " + file + " -o " + folder() + "/" + c.name);
    const std::string run_log = read_file(folder() + "/last.log");
    EXPECT_EQ(checked, c.expected) << c.name << "\n" << check_log;
    EXPECT_EQ(ran, c.expected) << c.name << "\n" << run_log;
    if (c.expected == 2) {
      // The same reason, word for word (the line after "error: ").
      EXPECT_EQ(check_log.substr(check_log.find("error: ")), run_log.substr(run_log.find("error: "))) << c.name;
      EXPECT_FALSE(std::filesystem::exists(folder() + "/" + c.name + "/manifest.json")) << c.name;
    }
  }
}
