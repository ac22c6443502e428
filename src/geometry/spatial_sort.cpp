#include "geometry/spatial_sort.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>

namespace grainlab {

namespace {
// A bin coordinate is clamped before its conversion; NaN (a model blowing up, reported by the
// health check at the next series row) is taken for 0, as std::clamp would pass it on.
double not_nan(double v) { return std::isnan(v) ? 0.0 : v; }
}  // namespace


namespace {
// Spreads the low 10 bits of v to every third bit (Morton encoding; "Bit Twiddling Hacks",
// S. E. Anderson).
std::uint32_t spread_bits(std::uint32_t v) {
  v &= 0x3ffu;
  v = (v | (v << 16)) & 0x030000ffu;
  v = (v | (v << 8)) & 0x0300f00fu;
  v = (v | (v << 4)) & 0x030c30c3u;
  v = (v | (v << 2)) & 0x09249249u;
  return v;
}
}  // namespace

std::vector<std::uint32_t> morton_order(const std::vector<Vec3>& position, const Vec3& lo, const Vec3& hi,
                                        double bin_size) {
  const std::size_t n = position.size();
  std::uint32_t bins[3];
  double edge[3];
  for (int k = 0; k < 3; ++k) {
    const double extent = std::max(hi[k] - lo[k], 0.0);
    bins[k] = static_cast<std::uint32_t>(std::clamp(not_nan(std::ceil(extent / bin_size)), 1.0, 1024.0));
    edge[k] = extent > 0 ? extent / bins[k] : 1.0;
  }
  std::vector<std::uint32_t> key(n);
  for (std::size_t i = 0; i < n; ++i) {
    std::uint32_t c[3];
    for (int k = 0; k < 3; ++k)
      c[k] = static_cast<std::uint32_t>(std::clamp(not_nan((position[i][k] - lo[k]) / edge[k]), 0.0, double(bins[k] - 1)));
    key[i] = spread_bits(c[0]) | (spread_bits(c[1]) << 1) | (spread_bits(c[2]) << 2);
  }
  std::vector<std::uint32_t> order(n);
  std::iota(order.begin(), order.end(), 0u);
  std::stable_sort(order.begin(), order.end(), [&](std::uint32_t a, std::uint32_t b) { return key[a] < key[b]; });
  return order;
}

}  // namespace grainlab
