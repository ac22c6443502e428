// Reproducible files: two identical protocol runs write byte-identical state files, and the
// same checkpoints; saving one model twice, or after a load, gives the same bytes; a state file
// keeps the periodic cell and the sort schedule (io/state_file.hpp, lab/checkpoint.hpp).
//
// Every comparison is exact (byte for byte, tolerance 0). What no two runs share, the run id
// and the wall-clock seconds, lives in the run record beside each checkpoint (step-N.run.json,
// lab/checkpoint.hpp), not in the state file: the records are checked to hold only those.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "io/binary_io.hpp"
#include "io/state_file.hpp"
#include "lab/checkpoint.hpp"
#include "lab/protocol.hpp"
#include "lab/run/protocol_run.hpp"
#include "support/files.hpp"
#include "support/models.hpp"
#include "support/tiny_specimen.hpp"

using namespace grainlab;

namespace {

std::string temp_dir() { return grainlab::test::temp_folder("grainlab-reproducibility-tests"); }

// The small specimen of tests/lab/triaxial_protocol_test.cpp (400 spheres, D/d_max ~ 5 with
// the override), a drained stage to q = 40 kPa and a CSD ramp of 600 steps, with periodic
// checkpoints (every 500 steps, all kept) and ParaView snapshots (in the run block).
const std::string kProtocol = grainlab::test::tiny_specimen(3) + R"(

[[stages]]
name = "shear"
type = "drained"
axial_strain_rate = 5.0
save_state = "sheared.state"
[stages.stop]
q_kPa = 40.0

[[stages]]
name = "csd"
type = "csd"
csd_mode = "mean_stress_ramp"
mean_stress_rate_kPa_s = 20000.0
save_state = "csd.state"
[stages.stop]
max_steps = 600

[output]
every = 100
vtk_every = 1000
checkpoint_every = 500
checkpoints_kept = 100
)";

std::vector<char> file_bytes(const std::string& path) {
  const std::string text = grainlab::test::read_file(path);
  return {text.begin(), text.end()};
}

std::string run_protocol(const std::string& name) {
  const std::string dir = temp_dir() + "/" + name;
  std::filesystem::remove_all(dir);
  const std::string file = grainlab::test::write_file(temp_dir(), "protocol.toml", kProtocol);
  TriaxialTest test(load_protocol(file), dir);
  test.quiet = true;
  test.run();
  return dir;
}

// The run record with its run id and every wall-clock value taken out: what must be equal.
nlohmann::json without_run_identity(const std::string& checkpoint) {
  std::optional<nlohmann::json> record = read_run_record(checkpoint);
  EXPECT_TRUE(record.has_value()) << checkpoint << ": no run record";
  if (!record) return {};
  EXPECT_TRUE(record->contains("run_id"));
  record->erase("run_id");
  take_key(*record, "wall_seconds");
  for (const char* key : {"completed_stages", "preparation", "trial_wall_seconds"}) record->erase(key);
  return *record;
}

std::vector<std::string> file_names(const std::string& dir) {
  std::vector<std::string> names;
  for (const auto& e : std::filesystem::directory_iterator(dir)) names.push_back(e.path().filename().string());
  std::sort(names.begin(), names.end());
  return names;
}

}  // namespace

TEST(StateReproducibility, TwoIdenticalRunsWriteIdenticalStatesAndCheckpoints) {
  const std::string first = run_protocol("first"), second = run_protocol("second");
  // State files: byte for byte.
  for (const char* name : {"consolidated.state", "sheared.state", "csd.state"}) {
    const std::vector<char> a = file_bytes(first + "/" + name), b = file_bytes(second + "/" + name);
    std::printf("  %s: %zu and %zu bytes, %s\n", name, a.size(), b.size(), a == b ? "identical" : "DIFFERENT");
    ASSERT_GT(a.size(), 1000u) << name;
    EXPECT_TRUE(a == b) << name;
  }
  EXPECT_EQ(grainlab::test::read_file(first + "/series.csv"), grainlab::test::read_file(second + "/series.csv"));
  // Checkpoints: the same files, the same bytes; their run records differ in the run id and
  // the wall-clock seconds only.
  const std::vector<std::string> names = file_names(first + "/checkpoints");
  EXPECT_EQ(names, file_names(second + "/checkpoints"));
  std::size_t states = 0;
  for (const std::string& name : names) {
    const std::string a = first + "/checkpoints/" + name, b = second + "/checkpoints/" + name;
    if (!name.ends_with(".state")) continue;
    ++states;
    const std::vector<char> bytes_a = file_bytes(a), bytes_b = file_bytes(b);
    std::printf("  checkpoints/%s: %zu and %zu bytes, %s\n", name.c_str(), bytes_a.size(), bytes_b.size(),
                bytes_a == bytes_b ? "identical" : "DIFFERENT");
    EXPECT_TRUE(bytes_a == bytes_b) << name;
    EXPECT_EQ(without_run_identity(a), without_run_identity(b)) << name;
    EXPECT_NE(read_run_record(a)->at("run_id"), read_run_record(b)->at("run_id")) << "two runs, two run ids";
  }
  EXPECT_GE(states, 5u) << "periodic and stage-end checkpoints";
}

TEST(StateReproducibility, SavingOneModelTwiceOrAfterALoadGivesTheSameBytes) {
  const std::string dir = temp_dir() + "/first";
  if (!std::filesystem::exists(dir + "/sheared.state")) run_protocol("first");
  Simulation sim;
  std::vector<char> extra;
  load_state(dir + "/sheared.state", sim, extra);
  save_state(temp_dir() + "/once.state", sim, extra);
  save_state(temp_dir() + "/twice.state", sim, extra);
  const std::vector<char> original = file_bytes(dir + "/sheared.state");
  const std::vector<char> once = file_bytes(temp_dir() + "/once.state"), twice = file_bytes(temp_dir() + "/twice.state");
  std::printf("  %zu bytes: saved twice %s, saved after loading %s\n", once.size(), once == twice ? "identical" : "DIFFERENT",
              once == original ? "identical" : "DIFFERENT");
  EXPECT_TRUE(once == twice);
  EXPECT_TRUE(once == original) << "load + save must reproduce the file";
}

TEST(StateReproducibility, StateFileKeepsThePeriodicCellAndTheSortSchedule) {
  using namespace grainlab::test;
  Simulation sim;
  sim.materials = {grain_material(0.3)};
  PeriodicBox box;
  box.lo = {-1e-3, 0, 2e-3};
  box.hi = {1e-3, 1.5e-3, 4e-3};
  box.periodic = {true, false, true};
  sim.settings.periodic = box;
  sim.settings.sort_every = 37;
  sim.settings.time_step = 1e-8;
  sim.settings.skin = 1e-5;
  // Two spheres (R = 0.1 mm) 0.099 mm inside the x faces: touching across them, 2 um overlap.
  sim.particles.add({1e-3 - 0.99e-4, 0.5e-3, 3e-3}, 1e-4, {}, {}, 0, sim.materials[0].density);
  sim.particles.add({-1e-3 + 0.99e-4, 0.5e-3, 3e-3}, 1e-4, {}, {}, 0, sim.materials[0].density);
  sim.initialize();
  ASSERT_EQ(sim.contact_count(), 1u);
  const std::string path = temp_dir() + "/periodic.state";
  save_state(path, sim, {});
  Simulation loaded;
  std::vector<char> extra;
  load_state(path, loaded, extra);
  ASSERT_TRUE(loaded.settings.periodic.has_value());
  EXPECT_EQ(loaded.settings.periodic->lo, box.lo);
  EXPECT_EQ(loaded.settings.periodic->hi, box.hi);
  EXPECT_EQ(loaded.settings.periodic->periodic, box.periodic);
  EXPECT_EQ(loaded.settings.sort_every, 37u);
  EXPECT_EQ(loaded.contact_count(), 1u) << "the contact across the face is found again";
  // One step of each: the same state, bit for bit.
  sim.advance();
  loaded.advance();
  for (std::size_t i = 0; i < sim.particles.size(); ++i) {
    EXPECT_EQ(sim.particles.position[i], loaded.particles.position[i]);
    EXPECT_EQ(sim.particles.force[i], loaded.particles.force[i]);
  }
  // Without a cell, none comes back.
  Simulation open;
  open.materials = sim.materials;
  open.particles.add({0, 0, 0}, 1e-4, {}, {}, 0, sim.materials[0].density);
  open.settings.time_step = 1e-8;
  open.initialize();
  save_state(path, open, {});
  load_state(path, loaded, extra);
  EXPECT_FALSE(loaded.settings.periodic.has_value());
  EXPECT_EQ(loaded.settings.sort_every, open.settings.sort_every);
}
