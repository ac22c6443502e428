#include "engine/time_step_estimate.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "engine/contact_view.hpp"
#include "integrate/time_step.hpp"

namespace grainlab {

double TimeStepEstimate::critical() const {
  double c = std::numeric_limits<double>::infinity();
  if (rayleigh > 0) c = std::min(c, rayleigh);
  if (linear > 0) c = std::min(c, linear);
  return c;
}

TimeStepEstimate estimate_time_step(const Simulation& sim) {
  TimeStepEstimate e;
  const Particles& p = sim.particles;
  const double inf = std::numeric_limits<double>::infinity();
  double rayleigh = inf, linear = inf;
  for (std::size_t i = 0; i < p.size(); ++i) {
    const Material& m = sim.materials[p.material[i]];
    if (sim.settings.contact_law == ContactLaw::hertz_mindlin)
      rayleigh = std::min(rayleigh, rayleigh_time_step(p.radius[i], m.density, m.shear_modulus, m.poisson_ratio));
    else if (m.normal_stiffness > 0)
      linear = std::min(linear, std::sqrt(p.mass[i] / m.normal_stiffness));
  }
  e.rayleigh = rayleigh < inf ? rayleigh : 0.0;
  e.linear = linear < inf ? linear : 0.0;
  // Stiffness estimate (PFC's stiffness constraint, docs/physics.md §3.2): sqrt(m_p / sum of the
  // normal tangent stiffnesses of its contacts), minimum over particles.
  std::vector<double> k_sum(p.size(), 0.0);
  ContactView(sim).for_each_pair([&](const PairContact& c) {
    k_sum[c.i] += c.normal_stiffness;
    k_sum[c.j] += c.normal_stiffness;
  });
  double stiffness = inf;
  for (std::size_t i = 0; i < p.size(); ++i)
    if (k_sum[i] > 0) stiffness = std::min(stiffness, std::sqrt(p.mass[i] / k_sum[i]));
  e.stiffness = stiffness < inf ? stiffness : 0.0;
  return e;
}

}  // namespace grainlab
