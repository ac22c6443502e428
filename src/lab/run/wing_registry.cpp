#include "lab/run/wing_registry.hpp"

#include <stdexcept>

#include "lab/periodic/cell_wing.hpp"
#include "lab/triaxial/triaxial_wing.hpp"

namespace grainlab {

namespace {
template <class Wing>
std::unique_ptr<TestWing> make(const ProtocolSpec& spec) {
  return std::make_unique<Wing>(spec);
}
}  // namespace

const std::vector<WingKind>& wing_kinds() {
  static const std::vector<WingKind> kinds = {
      {Boundary::rigid_walls, "rigid_walls", &make<TriaxialWing>},
      {Boundary::periodic, "periodic", &make<PeriodicCellWing>},
  };
  return kinds;
}

std::unique_ptr<TestWing> make_wing(const ProtocolSpec& spec) {
  for (const WingKind& kind : wing_kinds())
    if (kind.boundary == spec.boundary) return kind.make(spec);
  throw std::logic_error("make_wing: no wing for the protocol's boundary");
}

}  // namespace grainlab
