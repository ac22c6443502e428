// The wing registry (lab/run/wing_registry): every value of the `boundary` key that the protocol
// reader accepts makes its own wing, and the reader accepts no other (its message lists exactly
// the registry's keys), so that a new wing is one row of the registry and one word of the reader.
#include <gtest/gtest.h>

#include <fmt/format.h>
#include <fstream>
#include <string>

#include "io/toml_reader.hpp"
#include "lab/periodic/cell_wing.hpp"
#include "lab/protocol.hpp"
#include "lab/run/wing_registry.hpp"
#include "lab/triaxial/triaxial_wing.hpp"
#include "support/files.hpp"
#include "support/tiny_specimen.hpp"

namespace {

grainlab::ProtocolSpec protocol_with_boundary(const std::string& key) {
  const std::string path = grainlab::test::temp_folder("grainlab-wing-registry-tests") + "/" + key + ".toml";
  const std::string specimen = grainlab::test::kTinySpecimen;  // "[specimen]\n..."
  std::ofstream(path) << "[specimen]\nboundary = \"" << key << "\"\n" << specimen.substr(specimen.find('\n') + 1);
  return grainlab::load_protocol(path);
}

}  // namespace

TEST(WingRegistry, EveryBoundaryTheReaderAcceptsMakesItsOwnWing) {
  std::string keys;
  for (const grainlab::WingKind& kind : grainlab::wing_kinds()) {
    const grainlab::ProtocolSpec spec = protocol_with_boundary(kind.key);
    EXPECT_EQ(spec.boundary, kind.boundary) << kind.key;
    const std::unique_ptr<grainlab::TestWing> wing = grainlab::make_wing(spec);
    const bool cylinder = dynamic_cast<grainlab::TriaxialWing*>(wing.get()) != nullptr;
    const bool cell = dynamic_cast<grainlab::PeriodicCellWing*>(wing.get()) != nullptr;
    EXPECT_EQ(cylinder, kind.boundary == grainlab::Boundary::rigid_walls) << kind.key;
    EXPECT_EQ(cell, kind.boundary == grainlab::Boundary::periodic) << kind.key;
    if (!keys.empty()) keys += ", ";
    keys += fmt::format("\"{}\"", kind.key);
  }
  EXPECT_EQ(grainlab::wing_kinds().size(), 2u);
  try {
    protocol_with_boundary("membrane");
    FAIL() << "an unknown boundary was accepted";
  } catch (const grainlab::ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("unknown value \"membrane\"; expected one of " + keys), std::string::npos)
        << e.what();
  }
}
