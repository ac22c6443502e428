#pragma once
// Macroscopic measurements of a specimen in the periodic cell (docs/physics.md §13.4): the
// contact stress over the cell volume (minimum-image branches), its invariants with z as the
// axial direction, the cell's strains and the void ratio of the cell, which is the whole
// specimen: no wall layer, so there is no separate interior void ratio.
#include <Eigen/Dense>

#include "engine/simulation.hpp"
#include "measure/contact_stress.hpp"

namespace grainlab {

struct CellMeasures {
  Vec3 length{0, 0, 0};  // m, the cell's edges
  double volume = 0;     // m^3
  // sigma_ij = (1/V) sum_c f_i l_j over the particle contacts, compression positive, symmetrised.
  Eigen::Matrix3d stress_contacts = Eigen::Matrix3d::Zero();
  StressInvariants contacts;                // axial = sigma_zz, radial = (sigma_xx + sigma_yy)/2
  double void_ratio = 0;                    // V / V_solid - 1
  double solid_volume = 0;                  // m^3
  double unbalanced_force_ratio = 0;        // mean |sum F| / mean contact normal force (PFC)
  double kinetic_energy = 0;                // J, of the velocities relative to the cell's flow
  std::size_t particle_contacts = 0;
  double coordination = 0;                  // Z = 2 N_c / N_p
};

// Of the model's periodic cell (Settings::periodic must be set).
CellMeasures measure_cell(const Simulation& sim);

}  // namespace grainlab
