#pragma once
#include <vector>

#include "model/particles.hpp"
#include "geometry/periodic_box.hpp"

namespace grainlab {

// Leapfrog (PFC/YADE NewtonIntegrator, docs/physics.md §1.6) with Cundall local damping (§2):
//   a_k = F_k/m ; a_k *= 1 - alpha sign(a_k (v_k + dt a_k / 2))   (YADE cundallDamp2nd, sign(0) = 0)
//   v(t+dt/2) = v(t-dt/2) + dt a ; x(t+dt) = x(t) + dt v(t+dt/2)    (same for spins, I = 2/5 m R^2)
// Blocked degrees of freedom keep their velocity. Gravity is not damped (YADE default).
// `threads`: OpenMP threads of the particle loop (Settings::threads; 0 = OpenMP default); the
// result is the same for any count.
void integrate_leapfrog(Particles& particles, double dt, double local_damping, const Vec3& gravity, int threads);
// Same, then wraps the new positions into the periodic cell `box` (when not null).
void integrate_leapfrog(Particles& particles, double dt, double local_damping, const Vec3& gravity,
                        const PeriodicBox* box, int threads);
// Same, and returns whether some particle now lies more than `max_displacement` from its
// `reference` position (minimum image in `box`; true if the sizes differ): the Verlet list's
// rebuild check (some particle moved more than skin/2 since the build) done in the same pass over the positions.
bool integrate_leapfrog(Particles& particles, double dt, double local_damping, const Vec3& gravity,
                        const PeriodicBox* box, const std::vector<Vec3>& reference, double max_displacement,
                        int threads);
// The same in a cell deforming with its velocity gradient (docs/physics.md §13.1): velocities
// are those relative to the homogeneous flow, and the flow carries every position,
//   x(t+dt) = lo + (x(t) - lo)(1 + dt L_kk) + dt v(t+dt/2),
// wrapped into box.deformed(dt) (the caller then adopts that cell). The rebuild check measures
// the displacement relative to the flow: from the reference carried by the flow since it was
// taken (the cell's edges after this step over `reference_length`, the edges then, per axis).
// max_displacement <= 0: true.
bool integrate_leapfrog_in_deforming_cell(Particles& particles, double dt, double local_damping, const Vec3& gravity,
                                          const PeriodicBox& box, const std::vector<Vec3>& reference,
                                          const Vec3& reference_length, double max_displacement, int threads);

}  // namespace grainlab
