#pragma once
// Template part of measure/contact_stress.hpp: the stress of the particles inside a region.
#include "engine/contact_view.hpp"

namespace grainlab {

template <class Inside>
Eigen::Matrix3d region_stress_sums(const Simulation& sim, Inside&& inside) {
  const Particles& p = sim.particles;
  std::vector<std::uint8_t> in(p.size());
  for (std::size_t i = 0; i < p.size(); ++i) in[i] = inside(p.position[i]) ? 1 : 0;
  Eigen::Matrix3d sum = Eigen::Matrix3d::Zero();
  auto add = [&](const Vec3& force_on_particle, const Vec3& lever) {
    for (int a = 0; a < 3; ++a)
      for (int b = 0; b < 3; ++b) sum(a, b) -= force_on_particle[a] * lever[b];
  };
  const ContactView view(sim);
  view.for_each_pair([&](const PairContact& c) {
    if (!in[c.i] && !in[c.j]) return;
    const Vec3 n = c.normal();
    // Contact point in the middle of the overlap: x_i + n (R_i - delta/2) = x_j - n (R_j - delta/2).
    if (in[c.i]) add(-c.force_on_j, n * (p.radius[c.i] - 0.5 * c.overlap));
    if (in[c.j]) add(c.force_on_j, n * -(p.radius[c.j] - 0.5 * c.overlap));
  });
  view.for_each_wall_contact([&](const WallContact& c) {
    if (in[c.particle]) add(c.force_on_particle, c.lever);
  });
  return sum;
}

}  // namespace grainlab
