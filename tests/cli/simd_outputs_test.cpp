// `grainlab run` writes byte-identical files at every SIMD level this CPU runs (GRAINLAB_SIMD,
// util/simd_level.hpp): the tiny specimen's preparation (compaction in the cylinder: the
// touching-pair picking of a loose list, the walls, the neighbour scan), its consolidation, then
// a drained stage and a CSD ramp. Compared: the consolidated state, the state at the end and the
// series, byte for byte. A bad GRAINLAB_SIMD is refused before any
// work, with the levels this CPU runs.
#include <gtest/gtest.h>

#include <filesystem>
#include <string>

#include "support/files.hpp"
#include "support/process.hpp"
#include "support/tiny_specimen.hpp"
#include "util/simd_level.hpp"

using namespace grainlab;
using namespace grainlab::test;

namespace {

const std::string kProtocol = std::string(kTinySpecimen) + R"(
[[stages]]
name = "shear"
type = "drained"
axial_strain_rate = 5.0
stop = { q_kPa = 60.0, max_steps = 3000 }

[[stages]]
name = "csd"
type = "csd"
csd_mode = "mean_stress_ramp"
mean_stress_rate_kPa_s = 40000.0
stop = { max_steps = 1500 }
save_state = "end.state"

[output]
every = 100
)";

std::string run_at(const std::string& folder, const std::string& level) {
  const std::string out = folder + "/out-" + level;
  std::filesystem::remove_all(out);
  const std::string command = "GRAINLAB_SIMD=" + level + " " + std::string(GRAINLAB_BINARY) + " run " + folder +
                              "/protocol.toml -o " + out + " > " + folder + "/" + level + ".log 2>&1";
  EXPECT_EQ(shell(command), 0) << command << "\n" << read_file(folder + "/" + level + ".log");
  return out;
}

}  // namespace

TEST(SimdOutputs, EveryLevelWritesTheSameFiles) {
  const std::string folder = temp_folder("grainlab-simd-outputs");
  write_file(folder, "protocol.toml", kProtocol);
  const std::string reference = run_at(folder, "baseline");
  int compared = 0;
  for (const SimdLevel level : supported_simd_levels()) {
    if (level == SimdLevel::baseline) continue;
    const std::string other = run_at(folder, simd_level_name(level));
    for (const char* file : {"consolidated.state", "end.state", "series.csv"}) {
      const std::string a = read_file(reference + "/" + file), b = read_file(other + "/" + file);
      EXPECT_GT(a.size(), 1000u) << file;
      EXPECT_TRUE(a == b) << file << " differs between baseline and " << simd_level_name(level);
    }
    ++compared;
  }
  std::printf("  baseline against %d other level(s) (this CPU runs: %s)\n", compared, supported_simd_level_names().c_str());
  std::filesystem::remove_all(folder);
}

TEST(SimdOutputs, AnUnknownOrUnavailableLevelIsRefusedBeforeAnyWork) {
  const std::string folder = temp_folder("grainlab-simd-refused");
  write_file(folder, "protocol.toml", kProtocol);
  for (const std::string level : {"sse9", "avx512"}) {
    if (level == "avx512" && simd_level_supported(SimdLevel::avx512)) continue;
    const std::string out = folder + "/out";
    const std::string command = "GRAINLAB_SIMD=" + level + " " + std::string(GRAINLAB_BINARY) + " run " + folder +
                                "/protocol.toml -o " + out + " > " + folder + "/log 2>&1";
    EXPECT_EQ(shell(command), 2) << command;
    const std::string log = read_file(folder + "/log");
    EXPECT_NE(log.find("GRAINLAB_SIMD=" + level), std::string::npos) << log;
    EXPECT_NE(log.find(supported_simd_level_names()), std::string::npos) << log;
    EXPECT_FALSE(std::filesystem::exists(out)) << "a run directory was made before the level was refused";
  }
  std::filesystem::remove_all(folder);
}
