#pragma once
// What this build of grainlab is: its version, the git commit it was built from, the compiler,
// the build type and the SIMD levels this CPU runs of those it carries. One source for
// `grainlab --version`, every run's manifest.json (its "build" object) and Python's
// grainlab.build_info().
#include <string>

namespace grainlab {

struct BuildInfo {
  std::string version;     // the project's version (CMakeLists.txt)
  std::string commit;      // `git describe --always --dirty` at build time, "unknown" outside git
  std::string compiler;    // e.g. "GNU 12.2.0"
  std::string build_type;  // e.g. "Release"
  std::string simd_levels; // the levels this build carries that this CPU runs, e.g. "baseline avx2"
};

BuildInfo build_info();

// The lines of `grainlab --version`.
std::string version_text();

}  // namespace grainlab
