#pragma once
// Satake (1982) fabric tensor of particle–particle contact normals (paper eq. 3).
#include <Eigen/Dense>

#include "engine/simulation.hpp"

namespace grainlab {

struct Fabric {
  Eigen::Matrix3d tensor = Eigen::Matrix3d::Zero();  // Phi_ij = (1/N_c) sum n_i n_j, tr = 1
  Eigen::Vector3d eigenvalues = Eigen::Vector3d::Zero();  // ascending
  double deviatoric = 0.0;  // Phi_1 - Phi_3 (paper's Phi_d)
  std::size_t contacts = 0;
};

Fabric measure_fabric(const Simulation& sim);

}  // namespace grainlab
