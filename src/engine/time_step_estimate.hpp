#pragma once
// The time step bounds of a model as it stands: the Rayleigh step of its smallest sphere, the
// stiffness bound of its current contacts (PFC) and the linear-spring bound.
#include "engine/simulation.hpp"

namespace grainlab {

struct TimeStepEstimate {
  double rayleigh = 0.0;   // s, min over particles of the Rayleigh-wave step (Hertz law); 0 if n/a
  double stiffness = 0.0;  // s, min over particles of sqrt(m / sum k) with current contacts (PFC); 0 if no contacts
  double linear = 0.0;     // s, sqrt(m_min / k_n) for the linear law; 0 if n/a
  double critical() const; // the bound a time step is checked against
};

// Needs forces computed (Simulation::initialize) for the stiffness estimate.
TimeStepEstimate estimate_time_step(const Simulation& sim);

}  // namespace grainlab
