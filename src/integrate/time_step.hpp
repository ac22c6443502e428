#pragma once
// Critical time step of the Hertz contact law (docs/physics.md §3.1).

namespace grainlab {

// Rayleigh step: dt_R = pi R sqrt(rho/G) / (0.1631 nu + 0.8766)
// (LIGGGHTS fix_check_timestep_gran, YADE Shop::RayleighWaveTimeStep; Thornton 2000).
double rayleigh_time_step(double radius, double density, double shear_modulus, double poisson_ratio);

}  // namespace grainlab
