#pragma once
#include "engine/simulation.hpp"

namespace grainlab {

struct TimeStepEstimate {
  double rayleigh = 0.0;   // s, min over particles of the Rayleigh-wave step (Hertz law); 0 if n/a
  double stiffness = 0.0;  // s, min over particles of sqrt(m / sum k) with current contacts (PFC); 0 if no contacts
  double linear = 0.0;     // s, sqrt(m_min / k_n) for the linear law; 0 if n/a
  double critical() const; // the bound a time step is checked against
};

// Rayleigh step: dt_R = pi R sqrt(rho/G) / (0.1631 nu + 0.8766)
// (LIGGGHTS fix_check_timestep_gran, YADE Shop::RayleighWaveTimeStep; Thornton 2000).
double rayleigh_time_step(double radius, double density, double shear_modulus, double poisson_ratio);

// Needs forces computed (Simulation::initialize) for the stiffness estimate.
TimeStepEstimate estimate_time_step(const Simulation& sim);

}  // namespace grainlab
