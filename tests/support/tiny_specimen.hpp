#pragma once
// The tests' tiny specimen: 400 spheres of a narrow grading (D/d_max ~ 5, allowed by the
// override), compacted at a grain friction of 0.1 to p'0 = 200 kPa in about a second.
#include <string>

namespace grainlab::test {

inline const char* kTinySpecimen = R"([specimen]
particles = 400
grading_diameter_mm = [0.15, 0.30]
grading_passing_percent = [0.0, 100.0]
allow_small_diameter_ratio = true
p0_kPa = 200.0
compaction_friction = 0.1
growth_steps = 2000
)";

// The same with its own seed (a second, independent specimen).
inline std::string tiny_specimen(int seed) { return std::string(kTinySpecimen) + "seed = " + std::to_string(seed) + "\n"; }

// The tests' small periodic cell: 300 spheres of the same grading at p'0 = 200 kPa, compacted at
// `compaction_friction` (a [specimen] table; the grain friction is the protocol's).
inline std::string tiny_cell_specimen(double compaction_friction) {
  return "[specimen]\nboundary = \"periodic\"\nparticles = 300\ngrading_diameter_mm = [0.15, 0.30]\n"
         "grading_passing_percent = [0.0, 100.0]\np0_kPa = 200.0\ncompaction_friction = " +
         std::to_string(compaction_friction) + "\nseed = 3\n";
}

}  // namespace grainlab::test
