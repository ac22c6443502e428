#include "integrate/time_step.hpp"

#include <cmath>

namespace grainlab {

double rayleigh_time_step(double radius, double density, double shear_modulus, double poisson_ratio) {
  return M_PI * radius * std::sqrt(density / shear_modulus) / (0.1631 * poisson_ratio + 0.8766);
}

}  // namespace grainlab
