// Kernel file (util/foreach_simd_level.hpp): the lanes of the level being compiled — four
// doubles at the AVX2 level (geometry/vec3x4-inl.hpp), eight at the AVX-512 level
// (geometry/vec3x8-inl.hpp), none at the baseline — and what a kernel does with 3-vectors in
// lanes whatever their width. A kernel includes this file once, first; its vector code, under
// `#if GRAINLAB_SIMD_LEVEL >= 1`, is then written once for both widths (simd::kLanes records at
// a time), with the scalar code's operations in its order.
#if GRAINLAB_SIMD_LEVEL == 2
#include "geometry/vec3x8-inl.hpp"
#elif GRAINLAB_SIMD_LEVEL == 1
#include "geometry/vec3x4-inl.hpp"
#endif

#if GRAINLAB_SIMD_LEVEL >= 1
namespace simd {

// a - b, component by component.
[[gnu::always_inline]] inline Components difference(const Components& a, const Components& b) {
  return {sub(a.x, b.x), sub(a.y, b.y), sub(a.z, b.z)};
}
// |d|^2 as Vec3's norm2: (x x + y y) + z z, one rounding each.
[[gnu::always_inline]] inline Lanes norm2(const Components& d) {
  return add(add(mul(d.x, d.x), mul(d.y, d.y)), mul(d.z, d.z));
}
// The components into three aligned arrays at the same offset, and back.
[[gnu::always_inline]] inline void store(const Components& c, double* x, double* y, double* z) {
  store(x, c.x), store(y, c.y), store(z, c.z);
}
[[gnu::always_inline]] inline Components load(const double* x, const double* y, const double* z) {
  return {load(x), load(y), load(z)};
}
// lo + (x - lo) stretch (PeriodicBox::affine_image), lane by lane.
[[gnu::always_inline]] inline Components affine_image(const PeriodicBox& cell, const Components& x, const Vec3& stretch) {
  auto axis = [](Lanes c, double lo, double s) { return add(broadcast(lo), mul(sub(c, broadcast(lo)), broadcast(s))); };
  return {axis(x.x, cell.lo.x, stretch.x), axis(x.y, cell.lo.y, stretch.y), axis(x.z, cell.lo.z, stretch.z)};
}

}  // namespace simd
#endif
