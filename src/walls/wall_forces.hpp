#pragma once
#include <vector>

#include "contact/contact_properties.hpp"
#include "engine/state.hpp"
#include "walls/walls.hpp"

namespace grainlab {

// Candidates of a wall: particles whose surface is within `skin` of the wall surface.
std::vector<std::uint32_t> find_wall_candidates(const Wall& wall, const Particles& particles, double skin);

// Contact forces between one wall and its candidate particles (physics.md §10 step 3), added
// to particles.force/torque; the wall's force, stiffness and contact records are refreshed.
// `properties[m]` are the contact properties of a particle of material m against this wall.
// `threads`: OpenMP threads of the candidate loop (Settings::threads; 0 = OpenMP default).
void compute_wall_forces(Wall& wall, const ContactProperties* properties, std::size_t material_count, ContactLaw law,
                         double shear_dt, Particles& particles, int threads);

}  // namespace grainlab
