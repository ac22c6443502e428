#pragma once
// The specimen a protocol's [specimen] asks for, before any preparation: the particle sizes
// drawn from its grading curve (the same draw for every boundary), the specimen they make at the
// target void ratio, and the refusal of one too large for the machine. Shared by the wings'
// preparations and by `grainlab check`.
#include <vector>

#include "lab/protocol.hpp"
#include "lab/psd.hpp"

namespace grainlab {

// The sizes a specimen spec draws and the specimen they make at the target void ratio: what
// the preparation uses and what `grainlab check` reports, from the same draw.
struct SpecimenPlan {
  std::vector<double> diameters;  // m, descending
  double solid_volume = 0;        // m^3
  double d_max = 0, d_min = 0, d_mean = 0;  // m
  double diameter = 0, height = 0;          // m, at p'0 and the target e0 (0.6 without one)
  double diameter_ratio = 0;                // D / d_max
  double time_step = 0;                     // s
};
// Refuses (ConfigError) a specimen too large to prepare, before anything is drawn or allocated:
// the particle count (given, or estimated from the specimen volume and the grading's mean
// particle volume) above kMaxSpecimenParticles, or the memory the preparation needs (about
// kPreparationBytesPerParticle each) above the machine's (MemTotal in /proc/meminfo).
SpecimenPlan plan_specimen(const ProtocolSpec& spec, Random& random);

inline constexpr double kMaxSpecimenParticles = 5e7;
inline constexpr double kPreparationBytesPerParticle = 2048;  // peak while compacting (model copies, lists)
struct SpecimenSizeEstimate {
  double particles = 0;     // expected count
  double bytes = 0;         // peak memory of the preparation
  double memory_total = 0;  // bytes of this machine (0: unknown)
};
SpecimenSizeEstimate estimate_specimen_size(const ProtocolSpec& spec);
void check_specimen_size(const ProtocolSpec& spec);

}  // namespace grainlab
