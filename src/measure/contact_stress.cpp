#include "measure/contact_stress.hpp"

#include "engine/contact_view.hpp"

namespace grainlab {


ContactStressSums contact_stress_sums(const Simulation& sim) {
  ContactStressSums s;
  const ContactView view(sim);
  view.for_each_pair([&](const PairContact& c) {
    s.pairs += outer(c.force_on_j, c.branch);
    ++s.pair_contacts;
  });
  view.for_each_wall_contact([&](const WallContact& c) {
    s.walls += outer(-c.force_on_particle, c.lever);
    ++s.wall_contacts;
  });
  return s;
}

StressInvariants invariants(const Eigen::Matrix3d& s) {
  StressInvariants i;
  i.axial = s(2, 2);
  i.radial = 0.5 * (s(0, 0) + s(1, 1));
  i.mean = s.trace() / 3.0;        // p' = (sigma_a + 2 sigma_r)/3
  i.deviator = i.axial - i.radial;  // q = sigma_a - sigma_r (axisymmetric compression)
  return i;
}

double unbalanced_force_ratio(const Simulation& sim) {
  const Particles& p = sim.particles;
  double normal_force_total = 0.0, force_residual = 0.0;
  std::size_t contacts = 0;
  const ContactView view(sim);
  view.for_each_pair([&](const PairContact& c) { normal_force_total += c.normal_force, ++contacts; });
  view.for_each_wall_contact([&](const WallContact& c) { normal_force_total += c.normal_force, ++contacts; });
  for (std::size_t i = 0; i < p.size(); ++i) force_residual += norm(p.force[i] - p.applied_force[i]);
  return contacts > 0 && normal_force_total > 0 ? (force_residual / p.size()) / (normal_force_total / contacts) : 0.0;
}

}  // namespace grainlab
