// The specimen a protocol asks for, before any work: its particle sizes (the draw the
// preparation uses), its size and memory checked against the machine.
#include "lab/specimen_plan.hpp"

#include <algorithm>
#include <cmath>
#include <fmt/format.h>
#include <fstream>
#include <sstream>

#include "integrate/time_step.hpp"
#include "io/toml_reader.hpp"

namespace grainlab {


// Bytes of memory of this machine (MemTotal), 0 if unknown.
double memory_total() {
  std::ifstream in("/proc/meminfo");
  std::string line;
  while (std::getline(in, line))
    if (line.rfind("MemTotal:", 0) == 0) {
      std::istringstream fields(line.substr(9));
      double kb = 0;
      if (fields >> kb) return kb * 1024.0;
    }
  return 0.0;
}

SpecimenSizeEstimate estimate_specimen_size(const ProtocolSpec& spec) {
  const SpecimenSpec& s = *spec.specimen;
  SpecimenSizeEstimate e;
  if (s.particle_count > 0) {
    e.particles = static_cast<double>(s.particle_count);
  } else {
    // Particles per unit solid volume: the mass density of the grading is uniform in each
    // segment [a, b] of the table (c = passing fraction step / (b - a)), the number density is
    // that over the particle volume pi d^3 / 6: N / V_s = sum c (6 / pi) (1/a^2 - 1/b^2) / 2.
    const GradingCurve& g = s.grading;
    double per_volume = 0.0;
    for (std::size_t i = 1; i < g.diameter.size(); ++i) {
      const double a = g.diameter[i - 1], b = g.diameter[i];
      const double c = (g.passing_fraction[i] - g.passing_fraction[i - 1]) / (b - a);
      per_volume += c * (6 / M_PI) * 0.5 * (1 / (a * a) - 1 / (b * b));
    }
    const double volume = M_PI / 4 * s.diameter * s.diameter * s.height_to_diameter * s.diameter;
    e.particles = volume / (1 + s.target_void_ratio.value_or(0.6)) * per_volume;
  }
  e.bytes = e.particles * kPreparationBytesPerParticle;
  e.memory_total = memory_total();
  return e;
}

void check_specimen_size(const ProtocolSpec& spec) {
  const SpecimenSpec& s = *spec.specimen;
  const SpecimenSizeEstimate e = estimate_specimen_size(spec);
  const bool too_many = !(e.particles <= kMaxSpecimenParticles);
  const bool too_big = e.memory_total > 0 && !(e.bytes <= e.memory_total);
  if (!too_many && !too_big) return;
  const std::string key = s.particle_count > 0 ? "particles" : "diameter_mm";
  const std::string what =
      s.particle_count > 0
          ? fmt::format("{} particles", s.particle_count)
          : fmt::format("a specimen of D = {:g} mm, H/D = {:g} at e = {:g} holds about {:.3g} particles of this grading",
                        s.diameter * 1e3, s.height_to_diameter, s.target_void_ratio.value_or(0.6), e.particles);
  throw ConfigError(fmt::format(
      "{}: key 'specimen.{}': {}{}; its preparation would need about {:.3g} GB of memory, this machine has {}; use a "
      "smaller specimen",
      spec.file, key, what,
      too_many ? fmt::format(", more than the limit of {:.0e} particles", kMaxSpecimenParticles) : "", e.bytes / 1e9,
      e.memory_total > 0 ? fmt::format("{:.3g} GB", e.memory_total / 1e9) : "an unknown amount"));
}

SpecimenPlan plan_specimen(const ProtocolSpec& spec, Random& random) {
  const SpecimenSpec& s = *spec.specimen;
  check_specimen_size(spec);
  const double void_ratio_for_size = s.target_void_ratio.value_or(0.6);
  SpecimenPlan plan;
  std::vector<double>& diameters = plan.diameters;
  if (s.particle_count > 0) {
    diameters = s.grading.sample(s.particle_count, random);
  } else {
    const double volume = M_PI / 4 * s.diameter * s.diameter * s.height_to_diameter * s.diameter;
    const double solid = volume / (1 + void_ratio_for_size);
    double sum = 0.0;
    while (sum < solid) {
      const double d = s.grading.sample(1, random)[0];
      diameters.push_back(d);
      sum += M_PI / 6 * d * d * d;
    }
  }
  std::sort(diameters.begin(), diameters.end(), std::greater<>());
  double solid_volume = 0.0, diameter_sum = 0.0;
  for (double d : diameters) solid_volume += M_PI / 6 * d * d * d, diameter_sum += d;
  plan.solid_volume = solid_volume;
  plan.d_max = diameters.front();
  plan.d_min = diameters.back();
  plan.d_mean = diameter_sum / diameters.size();
  // Specimen at p'0: pi/4 D^2 (H/D) D = V_s (1 + e).
  plan.diameter = std::cbrt(4 * solid_volume * (1 + void_ratio_for_size) / (M_PI * s.height_to_diameter));
  plan.height = s.height_to_diameter * plan.diameter;
  plan.diameter_ratio = plan.diameter / plan.d_max;
  // A fraction of the Rayleigh step of the smallest sphere drawn (docs/physics.md §3.1), scaled density.
  plan.time_step = spec.time_step_factor * rayleigh_time_step(0.5 * plan.d_min, spec.grain.density * spec.density_scaling,
                                                              spec.grain.shear_modulus, spec.grain.poisson_ratio);
  if (!(plan.time_step >= 1e-300) || !std::isfinite(plan.time_step))
    throw ConfigError(fmt::format("{}: key 'simulation.time_step_factor': the time step would be {:g} s ({} x the Rayleigh "
                                  "step of the smallest sphere); it must be a positive number",
                                  spec.file, plan.time_step, spec.time_step_factor));
  return plan;
}

}  // namespace grainlab
