#!/usr/bin/env bash
# The engine built for aarch64 (64-bit ARM) with Debian's cross compiler, and its tests run under
# user-mode emulation: a check of correctness on a CPU other than x86-64, with no claim on
# speed. There the engine builds its baseline SIMD level only (util/foreach_simd_level.hpp),
# which GCC vectorises for NEON, aarch64's baseline.
#
# Built: the engine library's sources (util, geometry, model, contact, walls, integrate,
# engine) and the tests of those layers that need nothing above the engine (no state files, no
# lab, no command). Run: all of them, under qemu-aarch64.
#
# Linked statically: under Debian 12's qemu-aarch64 (7.2) a dynamically linked aarch64 program
# hangs at its first thread start (a ten-line std::thread program does, with or without OpenMP),
# while the same program linked statically runs. fmt is used header-only for that (Debian's
# arm64 libfmt has no static library).
#
# usage (as root, once): dpkg --add-architecture arm64 && apt-get update &&
#   apt-get install g++-aarch64-linux-gnu qemu-user libfmt-dev:arm64 libgtest-dev:arm64
# then: scripts/cross-aarch64.sh            (from the repository root; JOBS=2 by default)
set -euo pipefail
cd "$(dirname "$0")/.."
CXX=${CXX:-aarch64-linux-gnu-g++}
OUT=${OUT:-build-aarch64}
JOBS=${JOBS:-2}
command -v "$CXX" >/dev/null || { echo "error: $CXX not found (apt-get install g++-aarch64-linux-gnu)" >&2; exit 1; }
command -v qemu-aarch64 >/dev/null || { echo "error: qemu-aarch64 not found (apt-get install qemu-user)" >&2; exit 1; }
for lib in /usr/include/fmt/format-inl.h /usr/lib/aarch64-linux-gnu/libgtest.a; do
  [[ -e "$lib" ]] || { echo "error: $lib missing (apt-get install libfmt-dev:arm64 libgtest-dev:arm64)" >&2; exit 1; }
done
mkdir -p "$OUT/obj" "$OUT/generated"
cmake -DSOURCE_DIR="$PWD" -DOUTPUT="$OUT/generated/build_commit.hpp" -P cmake/build_commit.cmake
# The flags of CMakeLists.txt that decide the results: no FMA contraction, no errno, IEEE.
FLAGS=(-std=c++20 -O3 -DNDEBUG -Wall -Wextra -ffp-contract=off -fno-math-errno -fno-trapping-math -fopenmp
       -DFMT_HEADER_ONLY -Isrc -Itests -I/usr/include/eigen3 -I"$OUT/generated" "-DGRAINLAB_COMPILER=\"GNU $("$CXX" -dumpfullversion)\""
       "-DGRAINLAB_BUILD_TYPE=\"Release\"" "-DGRAINLAB_VERSION=\"$(sed -n 's/^project(grainlab VERSION \([0-9.]*\).*/\1/p' CMakeLists.txt)\"")
engine_sources=(src/util/*.cpp src/geometry/*.cpp src/model/*.cpp src/contact/*.cpp src/walls/*.cpp src/integrate/*.cpp
                src/engine/*.cpp)
tests=()
for f in tests/{engine,contact,geometry,integrate,walls}/*_test.cpp; do
  grep -qE '#include "(io|lab|measure|bench|cli)/|support/(files|process|tiny|source)|GRAINLAB_BINARY|GRAINLAB_SOURCE_DIR' "$f" ||
    tests+=("$f")
done
objects=()
for f in "${engine_sources[@]}" "${tests[@]}"; do objects+=("$OUT/obj/$(echo "$f" | tr / _).o"); done
FLAGS_TEXT=$(printf '%q ' "${FLAGS[@]}")
printf '%s\n' "${engine_sources[@]}" "${tests[@]}" |
  xargs -P "$JOBS" -I{} bash -c "\"$CXX\" $FLAGS_TEXT -c {} -o \"$OUT/obj/\$(echo {} | tr / _).o\""
"$CXX" -static -fopenmp "${objects[@]}" -o "$OUT/engine_tests" -lgtest -lgtest_main -lpthread
echo "== cross-aarch64: built for $("$CXX" -dumpmachine), ${#tests[@]} test files; running under qemu-aarch64"
qemu-aarch64 -L /usr/aarch64-linux-gnu "$OUT/engine_tests" "$@"
