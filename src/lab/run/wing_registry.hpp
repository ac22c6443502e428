#pragma once
// The wings a protocol's `boundary` key can name, and the wing made for a protocol: the one place
// above the wings that knows them all (a new wing adds one row here, docs/architecture.md §6).
#include <memory>
#include <vector>

#include "lab/protocol.hpp"
#include "lab/test_wing.hpp"

namespace grainlab {

struct WingKind {
  Boundary boundary;
  const char* key;  // the `boundary` key's value
  std::unique_ptr<TestWing> (*make)(const ProtocolSpec& spec);
};

const std::vector<WingKind>& wing_kinds();

// The protocol's wing, referring to `spec` (which must outlive it).
std::unique_ptr<TestWing> make_wing(const ProtocolSpec& spec);

}  // namespace grainlab
