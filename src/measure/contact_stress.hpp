#pragma once
// Average stress from contact forces (Love–Weber; Bagi 1996; the paper's eq. 1,
// docs/physics.md §5.1): sigma_ij = (1/V) sum_c f_i l_j, compression positive, with f the force
// on the particle at the head of the branch vector l. Over the contact view, so the branch of a pair across a
// periodic face is its minimum image.
#include <Eigen/Dense>

#include "engine/simulation.hpp"

namespace grainlab {

// a (x) b, the dyadic product of two vectors.
inline Eigen::Matrix3d outer(const Vec3& a, const Vec3& b) {
  Eigen::Matrix3d m;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) m(i, j) = a[i] * b[j];
  return m;
}

struct ContactStressSums {
  // sum_c f (x) l over particle–particle contacts (l = x_j - x_i, f = force on j), N m.
  Eigen::Matrix3d pairs = Eigen::Matrix3d::Zero();
  // The same over particle–wall contacts, l = contact point - particle centre and f = force on
  // the wall: adding it gives the boundary stress in static equilibrium (docs/physics.md §5.1).
  Eigen::Matrix3d walls = Eigen::Matrix3d::Zero();
  std::size_t pair_contacts = 0, wall_contacts = 0;
};

ContactStressSums contact_stress_sums(const Simulation& sim);

// The stress of a sub-region from the particles whose centres lie in it (Bagi 1996; Weber's
// per-particle average): sum over those particles p and their contacts c of -f_p (x) r_pc,
// with f_p the force on p and r_pc = contact point - centre (pairs: the middle of the overlap;
// walls: as the force used), compression positive. Divide by the region's volume
// (stress_from_sums). Clear of the wall layer it measures the specimen's interior.
template <class Inside>
Eigen::Matrix3d region_stress_sums(const Simulation& sim, Inside&& inside);

// The symmetric part of sums / volume, Pa.
inline Eigen::Matrix3d stress_from_sums(const Eigen::Matrix3d& sums, double volume) {
  return 0.5 * (sums + sums.transpose()) / volume;
}

// p' = tr(sigma)/3 and the triaxial q = sigma_zz - (sigma_xx + sigma_yy)/2 (axis z), Pa.
struct StressInvariants {
  double axial = 0, radial = 0;  // Pa, sigma_zz and (sigma_xx + sigma_yy)/2
  double mean = 0;               // p' = tr(sigma)/3
  double deviator = 0;           // q = sigma_a - sigma_r (signed, triaxial)
};
StressInvariants invariants(const Eigen::Matrix3d& stress);

// Mean |resultant force| (applied loads excluded) over mean contact normal force, particle and
// wall contacts (PFC's mean unbalanced force ratio). Cheap: no stresses or volumes.
double unbalanced_force_ratio(const Simulation& sim);

}  // namespace grainlab

#include "measure/region_stress.hpp"
