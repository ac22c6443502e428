# Writes OUTPUT (build_commit.hpp) with the source tree's git commit, only when it changed, so
# that a new commit recompiles one small file and nothing else. Run at every build by the
# custom target grainlab_build_commit (CMakeLists.txt): cmake -DSOURCE_DIR=... -DOUTPUT=... -P.
set(commit "unknown")
find_program(GIT git)
if(GIT AND EXISTS "${SOURCE_DIR}/.git")
  execute_process(COMMAND "${GIT}" -C "${SOURCE_DIR}" describe --always --dirty --abbrev=12
                  OUTPUT_VARIABLE described RESULT_VARIABLE failed OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET)
  if(NOT failed AND described)
    set(commit "${described}")
  endif()
endif()
set(text "#pragma once\n// Written by cmake/build_commit.cmake at build time.\ninline constexpr const char* kBuildCommit = \"${commit}\";\n")
if(EXISTS "${OUTPUT}")
  file(READ "${OUTPUT}" old)
endif()
if(NOT old STREQUAL text)
  file(WRITE "${OUTPUT}" "${text}")
endif()
