#include "lab/periodic/cell_stress.hpp"

#include "engine/contact_view.hpp"
#include "measure/contact_stress.hpp"

namespace grainlab {

CellStress measure_cell_stress(const Simulation& sim) {
  CellStress out;
  const double volume = sim.settings.periodic->volume();
  // One pass over the contact view (the cell has no walls): sum_c f (x) l as
  // measure/contact_stress.hpp sums it, in the same order, and
  // M_k = (1/V) sum_c k_n (n_k l_k)^2 (docs/physics.md §13.3).
  Eigen::Matrix3d force_branch_sum = Eigen::Matrix3d::Zero();
  Vec3 stiffness{0, 0, 0};
  ContactView(sim).for_each_pair([&](const PairContact& c) {
    force_branch_sum += outer(c.force_on_j, c.branch);
    ++out.contacts;
    const double inverse_length2 = 1.0 / norm2(c.branch);
    for (int k = 0; k < 3; ++k) {
      const double l2 = c.branch[k] * c.branch[k];
      stiffness[k] += c.normal_stiffness * l2 * l2 * inverse_length2;  // k_n (n_k l_k)^2, n_k = l_k / |l|
    }
  });
  out.stress = stress_from_sums(force_branch_sum, volume);
  out.affine_stiffness = stiffness * (1.0 / volume);
  return out;
}

}  // namespace grainlab
