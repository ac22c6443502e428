#!/usr/bin/env bash
# Hardening checks run by CI after the test suite:
#  1. the whole test suite built with AddressSanitizer + UndefinedBehaviorSanitizer (gcc);
#  2. the libFuzzer targets (clang) for the TOML loaders, the state reader and the packing
#     importers, each for FUZZ_SECONDS (default 20; run longer by hand, e.g. FUZZ_SECONDS=3600).
# A crash found by a fuzzer is saved as fuzz/crash-* and fails this script; turn it into a
# regression input under fuzz/corpus/<target>/ once fixed.
set -euo pipefail
cd "$(dirname "$0")/.."
FUZZ_SECONDS="${FUZZ_SECONDS:-20}"

echo "== sanitizer build (ASan + UBSan) and test suite"
# Without the Python module: an instrumented extension cannot load into an uninstrumented
# interpreter (the Python tests run in the regular build).
# Line tables only (-g1): a sanitizer report still names file and line, and the instrumented
# build compiles about a third faster than with full debug information (-g).
DEBUG_FLAGS='-DCMAKE_CXX_FLAGS_RELWITHDEBINFO=-O2 -g1 -DNDEBUG'
cmake -S . -B build-asan -DCMAKE_BUILD_TYPE=RelWithDebInfo "${DEBUG_FLAGS}" -DGRAINLAB_PYTHON=OFF -DGRAINLAB_SLURM_TESTS=OFF \
  -DCMAKE_CXX_FLAGS="-fsanitize=address,undefined -fno-sanitize-recover=undefined -fno-omit-frame-pointer" >/dev/null
cmake --build build-asan -j2
echo "== sanitizer build done after ${SECONDS} s"
# Two tests are left out here, the longest under the sanitizers (157 s and 111 s of the 1,173 s
# the instrumented suite took on one core): a whole study interrupted and resumed (its jobs run
# the lab code the Resume and Study tests already run instrumented) and the periodic cell's
# servo held for many steps on two specimens (the code of the other PeriodicCell tests).
# Both run in the regular build.
ASAN_EXCLUDE='^(Study\.InterruptedAndResumedGivesTheSameReport|PeriodicCell\.ServoIsStableForDenseAndLooseSpecimens)$'
ASAN_OPTIONS=detect_leaks=1 UBSAN_OPTIONS=print_stacktrace=1 ctest --test-dir build-asan --output-on-failure -j2 \
  -E "${ASAN_EXCLUDE}"
echo "== sanitizer suite done after ${SECONDS} s"

echo "== fuzzing, ${FUZZ_SECONDS} s per target"
cmake -S . -B build-fuzz -DCMAKE_BUILD_TYPE=RelWithDebInfo "${DEBUG_FLAGS}" -DCMAKE_CXX_COMPILER=clang++-14 -DGRAINLAB_FUZZ=ON \
  -DGRAINLAB_TESTS=OFF -DGRAINLAB_PYTHON=OFF >/dev/null
cmake --build build-fuzz -j2 --target fuzz_toml fuzz_state fuzz_packing
for target in fuzz_toml fuzz_state fuzz_packing; do
  corpus="fuzz/corpus/${target}"
  work="$(mktemp -d)"
  cp -r "${corpus}/." "${work}/" 2>/dev/null || true
  echo "-- ${target}"
  ./build-fuzz/${target} -max_total_time="${FUZZ_SECONDS}" -timeout=10 -rss_limit_mb=2048 \
    -artifact_prefix=fuzz/crash-${target}- "${work}" 2>&1 | tail -n 3
  rm -rf "${work}"
done
echo "hardening: sanitizer suite and fuzzers passed (${SECONDS} s)"
