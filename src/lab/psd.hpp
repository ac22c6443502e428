#pragma once
// Particle size distribution as a grading table (diameter, percent passing by mass) and
// seeded sampling of particle diameters from it.
#include <cstdint>
#include <string>
#include <vector>

namespace grainlab {

// Deterministic 64-bit generator (SplitMix64, Steele et al. 2014): same numbers on every
// platform and compiler, unlike std:: distributions. Its state is one integer, saved in states.
struct Random {
  std::uint64_t state = 0;
  std::uint64_t next() {
    std::uint64_t z = (state += 0x9E3779B97F4A7C15ull);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    return z ^ (z >> 31);
  }
  double uniform() { return static_cast<double>(next() >> 11) * 0x1.0p-53; }  // [0, 1)
};

struct GradingCurve {
  std::vector<double> diameter;         // m, strictly increasing
  std::vector<double> passing_fraction; // by mass, non-decreasing, first 0, last 1

  // Toyoura-like default (docs/physics.md §8.3: D50 ~ 0.17 mm, Cu ~ 1.7 [from the literature as
  // remembered there, Verdugo & Ishihara 1996]): d10 = 0.115 mm, d50 = 0.17 mm, d60 = 0.185 mm
  // (Cu = 1.6), truncated at 0.08 and 0.30 mm. The paper's Fig. 1a is not tabulated.
  static GradingCurve toyoura_like();

  // Empty string if valid, otherwise the reason.
  std::string validate() const;
  double max_diameter() const { return diameter.back(); }
  double min_diameter() const { return diameter.front(); }
  // Diameter at a mass fraction passing (linear interpolation of the table).
  double diameter_at(double fraction) const;
  // Samples particle diameters so that their mass distribution follows the curve: draw from
  // the mass distribution, accept with probability (d_min/d)^3 (number density ~ mass density / d^3).
  std::vector<double> sample(std::size_t count, Random& random) const;
};

}  // namespace grainlab
