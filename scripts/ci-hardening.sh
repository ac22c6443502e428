#!/usr/bin/env bash
# Hardening checks run by CI after the test suite:
#  1. the test suite built with AddressSanitizer + UndefinedBehaviorSanitizer (gcc), less its
#     longest lab runs (listed below);
#  2. the libFuzzer targets (clang) for the TOML loaders, the state reader and the packing
#     importers, each for FUZZ_SECONDS (default 20; run longer by hand, e.g. FUZZ_SECONDS=3600).
# A crash found by a fuzzer is saved as fuzz/crash-* and fails this script; turn it into a
# regression input under fuzz/corpus/<target>/ once fixed.
set -euo pipefail
cd "$(dirname "$0")/.."
FUZZ_SECONDS="${FUZZ_SECONDS:-20}"

echo "== sanitizer build (ASan + UBSan) and test suite"
# Without the Python module: an instrumented extension cannot load into an uninstrumented
# interpreter (the Python tests run in the regular build); without the micro-benchmarks (never
# run here).
# -O1 (the optimisation AddressSanitizer's documentation asks for as the least) with line
# tables only (-g1): a sanitizer report still names file and line, and the build compiles
# faster than at -O2 -g (422 s against 490 s at -O2 -g1 and ~630 s at -O2 -g on this machine).
DEBUG_FLAGS='-DCMAKE_CXX_FLAGS_RELWITHDEBINFO=-O1 -g1 -DNDEBUG'
cmake -S . -B build-asan -DCMAKE_BUILD_TYPE=RelWithDebInfo "${DEBUG_FLAGS}" -DGRAINLAB_PYTHON=OFF -DGRAINLAB_SLURM_TESTS=OFF \
  -DCMAKE_DISABLE_FIND_PACKAGE_benchmark=ON \
  -DCMAKE_CXX_FLAGS="-fsanitize=address,undefined -fno-sanitize-recover=undefined -fno-omit-frame-pointer" >/dev/null
cmake --build build-asan -j2
echo "== sanitizer build done after ${SECONDS} s"
# Left out here: fifteen tests that run lab stages for many steps (together ~800 of the
# ~1,170 s the whole instrumented suite took on one core at -O2). What they run stays
# instrumented in shorter tests: the study runner in Study.RunsJobsSideBySide (kept although
# long), the state writer in StateReproducibility.SavingOneModelTwice,
# checkpoints and resume in the RunDirectory and TriaxialLab branch/resume tests, the stage
# laws (CSD included) in the StageLaws tests and the lab's drained and isotropic stages, the
# periodic cell in its preparation test. All of them run in the regular build.
ASAN_EXCLUDE='^(Study\.InterruptedAndResumedGivesTheSameReport'\
'|Resume\.(AfterSigintAndSigkillSeriesIsIdenticalAndCorruptCheckpointsAreRefused|PreparationStoppedAfterACompactionTrialContinuesFromItsCheckpoint)'\
'|TriaxialLab\.CsdHoldsQWhilePDecreasesInBothModes'\
'|TimeStepSafety\.LeapfrogEnergyErrorInAJammedPackingScalesWithTheSquareOfTheStep'\
'|StateReproducibility\.TwoIdenticalRunsWriteIdenticalStatesAndCheckpoints'\
'|PeriodicCell\.(ServoIsStableForDenseAndLooseSpecimens|CsdHoldsQWhileTheMeanStressFalls|WorkOfTheCellEqualsStoredPlusDissipatedEnergy'\
'|ConstantMeanStressHoldsP|UndrainedKeepsTheVolume|InterruptedRunResumesBitIdentical|IsotropicTargetHeldOnEachAxis'\
'|DrainedHoldsSigma2EqualSigma3|StateOfOneBoundaryIsRefusedByTheOther))$'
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
