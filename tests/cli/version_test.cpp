// `grainlab --version` (util/build_info.hpp): the version, the git commit, the compiler, the
// build type and the SIMD levels this CPU runs; every run's manifest.json carries the same
// fields (its "build" object), so that a result names the build that made it.
#include <gtest/gtest.h>

#include <string>

#include <nlohmann/json.hpp>

#include "support/files.hpp"
#include "support/process.hpp"
#include "support/tiny_runs.hpp"
#include "util/build_info.hpp"
#include "util/host_info.hpp"

using namespace grainlab::test;

TEST(Version, TheCommandAndEveryManifestNameTheirBuildAndMachine) {
  const std::string folder = temp_folder("grainlab-version-tests");
  ASSERT_EQ(shell(kGrainlab + " --version > " + folder + "/version.txt 2>&1"), 0);
  const std::string text = read_file(folder + "/version.txt");
  const grainlab::BuildInfo build = grainlab::build_info();
  EXPECT_EQ(build.version, GRAINLAB_VERSION);
  EXPECT_NE(text.find("grainlab " GRAINLAB_VERSION "\n"), std::string::npos) << text;
  EXPECT_NE(text.find("commit:      " + build.commit + "\n"), std::string::npos) << text;
  EXPECT_NE(text.find("compiler:    " + build.compiler + "\n"), std::string::npos) << text;
  EXPECT_NE(text.find("build type:  " + build.build_type + "\n"), std::string::npos) << text;
  EXPECT_NE(text.find("SIMD levels: " + build.simd_levels), std::string::npos) << text;
  EXPECT_NE(build.commit, "") << "the commit is 'unknown' outside git, never empty";
  EXPECT_NE(build.simd_levels.find("baseline"), std::string::npos);

  const std::string run = folder + "/run";
  std::filesystem::remove_all(run);
  ASSERT_EQ(shell(kGrainlab + " run " + write_file(folder, "tiny.toml", tiny_protocol(10)) + " -o " + run + " > " + folder +
                  "/run.log 2>&1"),
            0)
      << read_file(folder + "/run.log");
  const nlohmann::json manifest = nlohmann::json::parse(read_file(run + "/manifest.json"));
  EXPECT_EQ(manifest.at("build").at("version"), build.version);
  EXPECT_EQ(manifest.at("build").at("commit"), build.commit);
  EXPECT_EQ(manifest.at("build").at("compiler"), build.compiler);
  EXPECT_EQ(manifest.at("build").at("build_type"), build.build_type);
  EXPECT_EQ(manifest.at("build").at("simd_levels"), build.simd_levels);

  // The machine too (util/host_info.hpp): the CPU as /proc/cpuinfo's first processor gives it
  // ("model name", or the ARM implementer and part), and the logical cores.
  const grainlab::HostInfo host = grainlab::host_info();
  const std::string cpuinfo = read_file("/proc/cpuinfo");
  if (const std::size_t name = cpuinfo.find("model name"); name != std::string::npos) {
    const std::size_t colon = cpuinfo.find(':', name), end = cpuinfo.find('\n', name);
    EXPECT_EQ(host.cpu, cpuinfo.substr(colon + 2, end - colon - 2));
    EXPECT_GE(host.cpu_family, 0);
    EXPECT_GE(host.cpu_model, 0);
  }
  EXPECT_NE(host.cpu, "");
  EXPECT_GE(host.cores, 1u);
  EXPECT_EQ(manifest.at("host").at("cpu"), host.cpu);
  EXPECT_EQ(manifest.at("host").at("cores"), host.cores);
  EXPECT_EQ(manifest.at("host").at("text"), grainlab::host_text(host));
  std::printf("  host: %s\n", grainlab::host_text(host).c_str());
}

