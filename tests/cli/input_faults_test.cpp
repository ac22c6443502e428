// Inputs that used to pass and fail late, hang, or cost a run its own input (reliability, round
// three): files that are not regular files, a save_state name longer than a file system holds,
// a [start] state inside the output directory, and state files whose checksum is right but
// whose values are impossible.
#include <gtest/gtest.h>

#include <sys/stat.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <string>

#include "engine/simulation.hpp"
#include "io/state_file.hpp"
#include "support/files.hpp"
#include "support/models.hpp"
#include "support/process.hpp"
#include "support/tiny_runs.hpp"

namespace fs = std::filesystem;
using namespace grainlab;
using namespace grainlab::test;

namespace {

std::string folder() { return temp_folder("grainlab-input-fault-tests"); }

// `grainlab ARGS`, killed after 30 s (far above what it takes); the exit code and the output.
int run_grainlab(const std::string& args, std::string& log) {
  return run_grainlab_logged(folder(), args, log, 30);
}

}  // namespace

// Class 19: a FIFO or a device given as an input is refused at once, exit 2; it is never
// opened (a FIFO would block the reader, /dev/zero never ends).
TEST(InputFaults, FifosAndDevicesAreRefusedBeforeTheyAreOpened) {
  const std::string fifo = folder() + "/protocol.fifo";
  fs::remove(fifo);
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  std::string log;
  const auto start = std::chrono::steady_clock::now();
  EXPECT_EQ(run_grainlab("check " + fifo, log), 2) << log;
  EXPECT_NE(log.find(fifo + ": is a FIFO (named pipe), not a regular file"), std::string::npos) << log;
  EXPECT_EQ(run_grainlab("check /dev/zero", log), 2) << log;
  EXPECT_NE(log.find("/dev/zero: is a device, not a regular file"), std::string::npos) << log;
  // As a start state: named by the protocol's key.
  const std::string protocol = write_file(folder(), "fifo-start.toml", "[start]\nstate = \"" + fifo + "\"\n"
                                          "[[stages]]\nname = \"s\"\ntype = \"drained\"\naxial_strain_rate = 5.0\n"
                                          "[stages.stop]\nmax_steps = 10\n");
  EXPECT_EQ(run_grainlab("check " + protocol, log), 2) << log;
  EXPECT_NE(log.find("key 'start.state': cannot read state " + fifo + ": is a FIFO"), std::string::npos) << log;
  EXPECT_EQ(run_grainlab("bench --packing /dev/zero --steps 1", log), 2) << log;
  EXPECT_NE(log.find("/dev/zero: is a device"), std::string::npos) << log;
  // Far below the 30 s guard: nothing waited for a writer.
  EXPECT_LT(std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count(), 25.0);
}

// Class 12: a save_state name longer than a file name may be is refused by `check`, before any
// work, not after the stage by the file system.
TEST(InputFaults, ASaveStateNameTooLongForTheFileSystemFailsTheCheck) {
  const std::string name = std::string(300, 'q') + ".state";
  const std::string protocol = write_file(
      folder(), "long-name.toml",
      "[start]\nstate = \"" + tiny_consolidated_state() + "\"\n[[stages]]\nname = \"shear\"\ntype = \"drained\"\n"
      "axial_strain_rate = 5.0\nsave_state = \"" + name + "\"\n[stages.stop]\nmax_steps = 10\n");
  std::string log;
  EXPECT_EQ(run_grainlab("check " + protocol, log), 2) << log;
  EXPECT_NE(log.find("is 306 bytes long; a file name here has at most 251"), std::string::npos) << log;
}

// Class 2: a [start] state that lies in the output directory under a name the run writes, or
// that --overwrite removes, is refused before anything is removed; the file is still there.
TEST(InputFaults, OverwriteNeverRemovesTheRunsOwnInput) {
  const std::string out = folder() + "/own-input";
  fs::remove_all(out);
  std::string log;
  ASSERT_EQ(run_grainlab("run " + write_file(folder(), "first.toml", tiny_protocol(10)) + " -o " + out, log), 0) << log;
  // The earlier run's consolidated.state is not written by a [start] run: copy the tiny one in.
  fs::copy_file(tiny_consolidated_state(), out + "/consolidated.state", fs::copy_options::overwrite_existing);
  const std::string inside = "[start]\nstate = \"" + out + "/consolidated.state\"\n[[stages]]\nname = \"shear\"\n"
                             "type = \"drained\"\naxial_strain_rate = 5.0\nsave_state = \"q.state\"\n"
                             "[stages.stop]\nmax_steps = 10\n";
  const std::string again = write_file(folder(), "again.toml", inside);
  const std::string bytes = read_file(out + "/consolidated.state");
  EXPECT_EQ(run_grainlab("run " + again + " -o " + out + " --overwrite", log), 2) << log;
  EXPECT_NE(log.find("this input lies in the output directory"), std::string::npos) << log;
  EXPECT_EQ(read_file(out + "/consolidated.state"), bytes);
  EXPECT_TRUE(fs::exists(out + "/series.csv"));  // nothing of the earlier run was removed
  // A stage's own save_state as the input: the run would replace it.
  fs::copy_file(tiny_consolidated_state(), out + "/q.state", fs::copy_options::overwrite_existing);
  std::string from_q = inside;
  from_q.replace(from_q.find("consolidated.state"), 18, "q.state");
  EXPECT_EQ(run_grainlab("run " + write_file(folder(), "from-q.toml", from_q) + " -o " + out + " --overwrite", log), 2) << log;
  EXPECT_NE(log.find("as q.state, which the run removes (--overwrite) or writes"), std::string::npos) << log;
  EXPECT_EQ(read_file(out + "/q.state"), bytes);
}

// Class 10: a state file whose checksum is right but whose values are impossible is refused on
// load, with the value named, as a scene file would be.
TEST(InputFaults, StateFilesWithImpossibleValuesAreRefusedOnLoad) {
  const auto saved_with = [](auto change) {
    Simulation sim;
    sim.materials.push_back(grain_material());
    sim.particles.add({0, 0, 0}, 1e-3, {}, {}, 0, sim.materials[0].density);
    sim.settings.time_step = 1e-8;
    sim.settings.skin = 1e-4;
    change(sim);
    const std::string path = folder() + "/impossible.state";
    save_state(path, sim, {});
    return path;
  };
  const auto refusal = [](const std::string& path) {
    Simulation loaded;
    std::vector<char> extra;
    try {
      load_state(path, loaded, extra);
    } catch (const std::exception& e) {
      return std::string(e.what());
    }
    return std::string("loaded");
  };
  EXPECT_EQ(refusal(saved_with([](Simulation&) {})), "loaded");
  EXPECT_NE(refusal(saved_with([](Simulation& s) { s.settings.time_step = -1e-8; })).find(
                "holds an impossible value: time_step must be > 0 (got -1e-08)"),
            std::string::npos);
  EXPECT_NE(refusal(saved_with([](Simulation& s) { s.settings.contact_law = static_cast<ContactLaw>(99); }))
                .find("contact_law 99 is not a contact law"),
            std::string::npos);
  EXPECT_NE(refusal(saved_with([](Simulation& s) { s.settings.local_damping = 5; })).find("local_damping must be in [0, 1)"),
            std::string::npos);
  EXPECT_NE(refusal(saved_with([](Simulation& s) { s.particles.mass[0] = INFINITY; })).find("mass must be > 0 kg (got inf)"),
            std::string::npos);
  EXPECT_NE(refusal(saved_with([](Simulation& s) { s.materials[0].poisson_ratio = 0.7; })).find("poisson_ratio must be in"),
            std::string::npos);
}
