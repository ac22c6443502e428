#pragma once
// Contact forces between particles over the Verlet list (physics.md §1, §10 step 2).
#include "contact/contact_properties.hpp"
#include "engine/state.hpp"
#include "geometry/neighbor_list.hpp"

namespace grainlab {

struct PairContactResults;

// Evaluates every listed pair: overlap, Hertz–Mindlin (or linear) force, tangential history
// update; writes per-pair results. `shear_dt` is the time over which the current velocities
// acted (the step size; 0 at initialisation, when nothing has moved yet).
void compute_pair_forces(const Particles& particles, const ContactPropertyTable& table, ContactLaw law,
                         double shear_dt, NeighborList& list, PairContactResults& out);

// Sets particles.force / torque to the sum of pair contributions in canonical order
// (ascending partner index), independent of the thread count.
void gather_pair_forces(const NeighborList& list, const PairContactResults& results, Particles& particles);

}  // namespace grainlab
