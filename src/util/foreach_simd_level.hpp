// Compiles a file of kernels once per SIMD level (util/simd_level.hpp), each copy in its own
// namespace with the level's instruction set: the scheme of Google Highway's foreach_target.h
// and of GCC's function multi-versioning, with GCC's target pragmas. Use, in a .cpp file after
// every header the kernels need (a kernel file includes no headers of its own that are not
// kernel files too):
//
//   #define GRAINLAB_SIMD_KERNELS "contact/pair_forces-inl.hpp"
//   #include "util/foreach_simd_level.hpp"
//
// then call simd_baseline::f, simd_avx2::f or simd_avx512::f by simd_level() (the dispatch
// macro GRAINLAB_SIMD_DISPATCH below). In the kernel file GRAINLAB_SIMD_LEVEL is 0, 1 or 2 for
// the level being compiled. The copies have internal linkage (an unnamed namespace): an inline
// function compiled with AVX-512 can never be the one the linker keeps for a baseline caller.
// Functions defined outside the kernel files (Vec3's operators, the contact law) stay at the
// baseline and are inlined into each level's loops, where the vectoriser uses that level's
// registers; those called in a vectorised loop are always_inline for that reason.
//
// Only GCC on x86-64 builds the upper levels (GRAINLAB_SIMD_MULTILEVEL, set by CMakeLists.txt);
// elsewhere (aarch64, clang's fuzzing build) the baseline alone, compiled for the target's own
// baseline (NEON on aarch64), which the compiler vectorises.
#ifndef GRAINLAB_SIMD_KERNELS
#error "define GRAINLAB_SIMD_KERNELS (the kernel file) before including util/foreach_simd_level.hpp"
#endif

#include "util/simd_level.hpp"

#if defined(GRAINLAB_SIMD_MULTILEVEL)
#if defined(__GNUC__) && !defined(__clang__)
// GCC 12 warns inside its own AVX-512 intrinsics that their undefined pass-through operand may
// be used uninitialised (GCC bug 105593, fixed in GCC 13): a false positive.
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wuninitialized"
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#include <immintrin.h>
#pragma GCC diagnostic pop
#else
#include <immintrin.h>
#endif
#endif

namespace grainlab {
namespace {

namespace simd_baseline {
#define GRAINLAB_SIMD_LEVEL 0
#include GRAINLAB_SIMD_KERNELS
#undef GRAINLAB_SIMD_LEVEL
}  // namespace simd_baseline

#if defined(GRAINLAB_SIMD_MULTILEVEL)
// x86-64-v3 (AVX2, FMA, BMI1/2, F16C, LZCNT, MOVBE).
GRAINLAB_TARGET_BEGIN(GRAINLAB_SIMD_TARGET_AVX2)
#pragma GCC diagnostic push
// "AVX vector return without AVX enabled changes the ABI": these functions have internal
// linkage and are called only from this level's code.
#pragma GCC diagnostic ignored "-Wpsabi"
namespace simd_avx2 {
#define GRAINLAB_SIMD_LEVEL 1
#include GRAINLAB_SIMD_KERNELS
#undef GRAINLAB_SIMD_LEVEL
}  // namespace simd_avx2
#pragma GCC diagnostic pop
GRAINLAB_TARGET_END

// x86-64-v4.
GRAINLAB_TARGET_BEGIN(GRAINLAB_SIMD_TARGET_AVX512)
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wuninitialized"
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#pragma GCC diagnostic ignored "-Wpsabi"  // as above
namespace simd_avx512 {
#define GRAINLAB_SIMD_LEVEL 2
#include GRAINLAB_SIMD_KERNELS
#undef GRAINLAB_SIMD_LEVEL
}  // namespace simd_avx512
#pragma GCC diagnostic pop
GRAINLAB_TARGET_END
#endif

}  // namespace
}  // namespace grainlab

#undef GRAINLAB_SIMD_KERNELS

// `return simd_<level>::CALL;` for the active level (CALL may hold commas).
#if defined(GRAINLAB_SIMD_MULTILEVEL)
#define GRAINLAB_SIMD_DISPATCH(...)                                         \
  switch (::grainlab::simd_level()) {                                       \
    case ::grainlab::SimdLevel::avx512: return simd_avx512::__VA_ARGS__;    \
    case ::grainlab::SimdLevel::avx2: return simd_avx2::__VA_ARGS__;        \
    case ::grainlab::SimdLevel::baseline: break;                            \
  }                                                                         \
  return simd_baseline::__VA_ARGS__
#else
#define GRAINLAB_SIMD_DISPATCH(...) return simd_baseline::__VA_ARGS__
#endif
