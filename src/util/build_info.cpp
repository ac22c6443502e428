#include "util/build_info.hpp"

#include <fmt/format.h>

#include "util/simd_level.hpp"

// From the build: GRAINLAB_VERSION, GRAINLAB_COMPILER and GRAINLAB_BUILD_TYPE on the command
// line (CMakeLists.txt), the commit from a file the build rewrites whenever it changes
// (cmake/build_commit.cmake).
#include "build_commit.hpp"

namespace grainlab {

BuildInfo build_info() {
  return {GRAINLAB_VERSION, kBuildCommit, GRAINLAB_COMPILER, GRAINLAB_BUILD_TYPE, supported_simd_level_names()};
}

std::string version_text() {
  const BuildInfo b = build_info();
  return fmt::format("grainlab {}\ncommit:      {}\ncompiler:    {}\nbuild type:  {}\nSIMD levels: {} (this CPU runs "
                     "these of the levels built in)\n",
                     b.version, b.commit, b.compiler, b.build_type, b.simd_levels);
}

}  // namespace grainlab
