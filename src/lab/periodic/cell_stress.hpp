#pragma once
// What the periodic cell's servo reads each step (docs/physics.md §13.3): the contact stress
// sigma = (1/V) sum_c f (x) l over the cell volume (minimum-image branches; compression
// positive, measure/contact_stress.hpp) and, per axis, the cell's affine normal stiffness
//   M_k = (1/V) sum_c k_n (n_k l_k)^2,  Pa,
// the change of sigma_kk per unit strain along k if every contact followed the homogeneous
// strain (normal springs only).
#include <Eigen/Dense>

#include "engine/simulation.hpp"

namespace grainlab {

struct CellStress {
  Eigen::Matrix3d stress = Eigen::Matrix3d::Zero();  // Pa, symmetric, compression positive
  Vec3 affine_stiffness{0, 0, 0};                    // Pa, M_k
  std::size_t contacts = 0;
};

// Of the model's periodic cell (Settings::periodic must be set).
CellStress measure_cell_stress(const Simulation& sim);

}  // namespace grainlab
