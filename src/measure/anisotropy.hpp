#pragma once
// Contact-normal and contact-force anisotropies in 3D (docs/physics.md §7.1; Rothenburg & Bathurst
// 1989, Ouadfel & Rothenburg 2001, Guo & Zhao 2013), computed from particle–particle contacts.
#include <Eigen/Dense>
#include <vector>

#include "engine/simulation.hpp"
#include "geometry/vec3.hpp"

namespace grainlab {

struct Anisotropy {
  Eigen::Matrix3d fabric = Eigen::Matrix3d::Zero();   // Phi_ij = <n_i n_j> (Satake 1982, paper eq. 3)
  double fabric_deviatoric = 0;                        // Phi_1 - Phi_3
  double a_c_paper = 0;                                // (15/2)(Phi_1 - Phi_3), the paper's a_c
  double a_c = 0, a_n = 0, a_t = 0;                    // signed invariants sign(a:s) sqrt(3/2 a:a)
  Eigen::Matrix3d a_c_tensor = Eigen::Matrix3d::Zero(), a_n_tensor = Eigen::Matrix3d::Zero(),
                  a_t_tensor = Eigen::Matrix3d::Zero();
  double mean_normal_force_weighted = 0;               // f0 = tr F^n, N
  std::size_t contacts = 0;
  // Stress–force–fabric estimate of q/p: (2/5)(a_c + a_n + 3/2 a_t) (docs/physics.md §7.1).
  double stress_ratio_estimate() const { return 0.4 * (a_c + a_n + 1.5 * a_t); }
};

// Contacts given as unit normals n (from particle i to j) and forces f on j by i (f.n > 0 in
// compression). `stress` fixes the sign of the invariants (a:s' > 0 -> positive).
Anisotropy compute_anisotropy(const std::vector<Vec3>& normals, const std::vector<Vec3>& forces,
                              const Eigen::Matrix3d& stress);

// From the touching particle–particle contacts of a model.
Anisotropy measure_anisotropy(const Simulation& sim, const Eigen::Matrix3d& stress);

// Coordination numbers (docs/physics.md §5.4): Z = 2 N_c / N_p and the mechanical coordination
// number without rattlers Z_m = (2 N_c - N_1) / (N_p - N_0 - N_1) (Thornton 2000).
struct Coordination {
  double z = 0, z_mechanical = 0;
  std::size_t contacts = 0, rattlers_0 = 0, rattlers_1 = 0;
};
Coordination measure_coordination(const Simulation& sim);

}  // namespace grainlab
