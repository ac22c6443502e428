#pragma once
// Macroscopic measurements of a triaxial specimen (docs/physics.md §5): stress from contacts
// (paper eq. 1, Bagi 1996) and from the walls, invariants, strains, void ratios, balance.
#include <Eigen/Dense>

#include "engine/simulation.hpp"
#include "lab/triaxial/triaxial_cell.hpp"
#include "measure/contact_stress.hpp"

namespace grainlab {

struct TriaxialMeasures {
  double height = 0, radius = 0, volume = 0;           // m, m, m^3
  // sigma_ij = (1/V) sum_c f_i l_j over particle–particle contacts, f on the particle at the
  // head of l (compression positive; docs/physics.md §5.1), symmetrised; V = chamber volume.
  Eigen::Matrix3d stress_contacts = Eigen::Matrix3d::Zero();
  // The same plus the particle–wall contacts with l = contact point - particle centre:
  // equal to the boundary stress in static equilibrium (docs/physics.md §5.1 identity).
  Eigen::Matrix3d stress_all_contacts = Eigen::Matrix3d::Zero();
  StressInvariants contacts, all_contacts, walls;      // walls: forces / areas
  double axial_stress_top = 0, axial_stress_bottom = 0;
  double void_ratio_chamber = 0;                       // pi R^2 H / V_solid - 1
  double void_ratio_interior = 0;                      // excluding a band of one d_max at every wall
  // The stress of the particles with centres in that interior region over its volume
  // (measure/contact_stress.hpp, region_stress_sums): clear of the wall layer.
  Eigen::Matrix3d stress_interior = Eigen::Matrix3d::Zero();
  StressInvariants interior;
  double solid_volume = 0;
  double unbalanced_force_ratio = 0;                   // mean |sum F| / mean contact normal force (PFC)
  double kinetic_energy = 0;                           // J
  std::size_t particle_contacts = 0, wall_contacts = 0;
  double coordination = 0;                             // Z = 2 N_c / N_p (particle–particle)
};

TriaxialMeasures measure_triaxial(const Simulation& sim, const TriaxialCell& cell, double interior_band);

}  // namespace grainlab
