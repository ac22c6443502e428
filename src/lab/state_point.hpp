#pragma once
// A specimen state worth reporting (stage start, instability onsets), from contact stresses.
#include <cstdint>

namespace grainlab {

struct StatePoint {
  bool found = false;
  double time = 0, p = 0, q = 0, eta = 0, void_ratio = 0, coordination = 0, axial_strain = 0;
  std::uint64_t step = 0;
};

}  // namespace grainlab
