#include "lab/periodic/cell_stress.hpp"

#include "measure/contact_stress.hpp"

namespace grainlab {

CellStress measure_cell_stress(const Simulation& sim) {
  CellStress out;
  const double volume = sim.settings.periodic->volume();
  // sum_c f (x) l as measure/contact_stress.hpp sums it, each entry in the same order (so the
  // same bits), and M_k = (1/V) sum_c k_n (n_k l_k)^2 (docs/physics.md §13.3): the cell has no
  // walls, every contact is a pair. From the pair pass itself when it summed them.
  const PairStressSums& sums = sim.pair_stress_sums();
  Eigen::Matrix3d force_branch_sum;
  for (int a = 0; a < 3; ++a)
    for (int b = 0; b < 3; ++b) force_branch_sum(a, b) = sums.force_branch[a][b];
  out.contacts = sums.contacts;
  out.stress = stress_from_sums(force_branch_sum, volume);
  const double* m = sums.normal_stiffness;
  out.affine_stiffness = Vec3{m[0], m[1], m[2]} * (1.0 / volume);
  return out;
}

}  // namespace grainlab
