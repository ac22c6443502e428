#pragma once
// A material: elastic constants, friction, density (SI units), shared by grains and walls.
#include <string>

namespace grainlab {

struct Material {
  std::string name;
  double density = 2650.0;        // kg/m^3
  double shear_modulus = 12e9;    // G, Pa (Hertz–Mindlin)
  double poisson_ratio = 0.15;    // nu, (-1, 0.5)
  double friction = 0.3;          // Coulomb coefficient mu
  double restitution = 1.0;       // normal coefficient of restitution for the optional dashpot; 1 = no dashpot
  double normal_stiffness = 0.0;  // k_n, N/m (linear law only)
  double tangential_stiffness = 0.0;  // k_t, N/m (linear law only)
  double youngs_modulus() const { return 2.0 * shear_modulus * (1.0 + poisson_ratio); }
};

}  // namespace grainlab
