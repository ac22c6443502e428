#include "model/particles.hpp"

#include <cmath>

namespace grainlab {

void Particles::add(const Vec3& x, double r, const Vec3& v, const Vec3& w, std::uint16_t mat, double density,
                    const Vec3& f_applied, std::uint8_t blocked_dofs) {
  const double m = density * (4.0 / 3.0) * M_PI * r * r * r;
  position.push_back(x);
  velocity.push_back(v);
  angular_velocity.push_back(w);
  force.push_back({});
  torque.push_back({});
  applied_force.push_back(f_applied);
  radius.push_back(r);
  mass.push_back(m);
  inertia.push_back(0.4 * m * r * r);  // solid sphere, I = 2/5 m R^2
  material.push_back(mat);
  blocked.push_back(blocked_dofs);
  id.push_back(static_cast<std::uint32_t>(id.size()));
}

namespace {
template <class T>
void permute_array(std::vector<T>& v, const std::vector<std::uint32_t>& order) {
  std::vector<T> out(order.size());
  for (std::size_t k = 0; k < order.size(); ++k) out[k] = v[order[k]];
  // Copied back into the same storage (no reallocation for the same size): views of the arrays
  // (the Python module's NumPy arrays) stay valid across spatial sorts.
  v.assign(out.begin(), out.end());
}
}  // namespace

void Particles::permute(const std::vector<std::uint32_t>& order) {
  permute_array(position, order); permute_array(velocity, order); permute_array(angular_velocity, order);
  permute_array(force, order); permute_array(torque, order); permute_array(applied_force, order);
  permute_array(radius, order); permute_array(mass, order); permute_array(inertia, order);
  permute_array(material, order); permute_array(blocked, order); permute_array(id, order);
}

void Particles::resize(std::size_t n) {
  position.resize(n); velocity.resize(n); angular_velocity.resize(n); force.resize(n); torque.resize(n);
  applied_force.resize(n); radius.resize(n); mass.resize(n); inertia.resize(n); material.resize(n); blocked.resize(n); id.resize(n);
}

}  // namespace grainlab
