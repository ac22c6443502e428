#pragma once
// The instruction-set levels of the engine's hot loops, chosen at run time. One binary carries
// the pair pass, the wall pass, the integrator and the neighbour scan once per level
// (util/foreach_simd_level.hpp) and runs the best level the CPU has, or the one asked for:
//   baseline  x86-64-v2 (SSE4.2), or the target's own baseline (aarch64: NEON)
//   avx2      x86-64-v3: AVX2, FMA, BMI1/2 (FMA is never used: no contraction, the same bits)
//   avx512    x86-64-v4: AVX-512 F/VL/DQ/BW/CD
// Every level gives the same bits: the same operations in the same order, one rounding each
// (docs/performance.md, "SIMD levels"). GRAINLAB_SIMD=LEVEL in the environment, `grainlab bench
// --simd LEVEL` or set_simd_level() force a level, so that each path can be run and compared on
// a CPU that has it.
#include <optional>
#include <string>
#include <string_view>
#include <vector>

// The instruction sets of the upper levels, as GCC's target pragma takes them (no arch=: a
// callee of another arch is never inlined, and the baseline's inline functions must inline
// into each level's loops). For the vectoriser the AVX-512 level prefers 512-bit vectors (the
// generic tuning prefers 256). GRAINLAB_TARGET_BEGIN(GRAINLAB_SIMD_TARGET_AVX2) ...
// GRAINLAB_TARGET_END compiles the code between them for that level.
#define GRAINLAB_SIMD_TARGET_AVX2 "sse4.2,popcnt,avx,avx2,fma,bmi,bmi2,lzcnt,movbe,f16c,xsave"
#define GRAINLAB_SIMD_TARGET_AVX512 \
  "sse4.2,popcnt,avx,avx2,fma,bmi,bmi2,lzcnt,movbe,f16c,xsave,avx512f,avx512vl,avx512dq,avx512bw,avx512cd,prefer-vector-width=512"
#define GRAINLAB_PRAGMA(text) _Pragma(#text)
#define GRAINLAB_TARGET_BEGIN(isa) GRAINLAB_PRAGMA(GCC push_options) GRAINLAB_PRAGMA(GCC target(isa))
#define GRAINLAB_TARGET_END GRAINLAB_PRAGMA(GCC pop_options)

namespace grainlab {

enum class SimdLevel : int { baseline = 0, avx2 = 1, avx512 = 2 };

const char* simd_level_name(SimdLevel level);
std::optional<SimdLevel> parse_simd_level(std::string_view name);
// The levels this build has kernels for (baseline only on other CPUs than x86-64, or with a
// compiler other than GCC).
bool simd_level_compiled(SimdLevel level);
// Compiled, and the CPU (and its operating system) runs its instructions.
bool simd_level_supported(SimdLevel level);
std::vector<SimdLevel> supported_simd_levels();
SimdLevel best_simd_level();
// "baseline, avx2" (the supported levels, for messages).
std::string supported_simd_level_names();

// The level the hot loops run at: the one set_simd_level chose, otherwise GRAINLAB_SIMD's,
// otherwise the best supported. Cheap (one relaxed atomic load once resolved).
SimdLevel simd_level();
// Forces a level for the whole process; throws std::invalid_argument for a level this CPU or
// build lacks, naming the supported ones.
void set_simd_level(SimdLevel level);
// The same by name ("baseline", "avx2", "avx512"), for the command line, the environment and
// Python: throws std::invalid_argument naming the value, the known levels and those this CPU runs.
void set_simd_level(std::string_view name);
// Reads GRAINLAB_SIMD now (the CLI and the Python module call it at start, so that a bad value
// is refused before any work): throws std::invalid_argument for an unknown or unsupported one.
void apply_simd_level_from_environment();

}  // namespace grainlab
