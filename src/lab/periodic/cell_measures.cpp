#include "lab/periodic/cell_measures.hpp"

#include <cmath>

namespace grainlab {

CellMeasures measure_cell(const Simulation& sim) {
  CellMeasures m;
  const Particles& p = sim.particles;
  m.length = sim.settings.periodic->length();
  m.volume = sim.settings.periodic->volume();
  // Contact stress (paper eq. 1) over the cell volume: no walls, every contact is a pair.
  const ContactStressSums sums = contact_stress_sums(sim);
  m.particle_contacts = sums.pair_contacts;
  m.stress_contacts = stress_from_sums(sums.pairs, m.volume);
  m.contacts = invariants(m.stress_contacts);
  double solid = 0.0;
  for (const double r : p.radius) solid += 4.0 / 3.0 * M_PI * r * r * r;
  m.solid_volume = solid;
  m.void_ratio = solid > 0 ? m.volume / solid - 1.0 : 0.0;  // e = V_voids / V_solid (docs/physics.md §5.3)
  m.unbalanced_force_ratio = unbalanced_force_ratio(sim);
  m.kinetic_energy = sim.kinetic_energy();
  m.coordination = p.size() > 0 ? 2.0 * m.particle_contacts / p.size() : 0.0;
  return m;
}

}  // namespace grainlab
