#include "measure/anisotropy.hpp"

#include <cmath>

#include "engine/contact_view.hpp"

namespace grainlab {

namespace {

Eigen::Matrix3d deviator(const Eigen::Matrix3d& m) { return m - (m.trace() / 3.0) * Eigen::Matrix3d::Identity(); }

// sign(a:s') sqrt(3/2 a:a) (Guo & Zhao 2013 "second invariant" with the sign of the loading).
double signed_invariant(const Eigen::Matrix3d& a, const Eigen::Matrix3d& stress_deviator) {
  const double magnitude = std::sqrt(1.5 * (a.array() * a.array()).sum());
  const double projection = (a.array() * stress_deviator.array()).sum();
  return projection < 0 ? -magnitude : magnitude;
}

}  // namespace

Anisotropy compute_anisotropy(const std::vector<Vec3>& normals, const std::vector<Vec3>& forces,
                              const Eigen::Matrix3d& stress) {
  Anisotropy a;
  a.contacts = normals.size();
  if (normals.empty()) return a;
  const double inv_n = 1.0 / static_cast<double>(normals.size());
  for (const Vec3& v : normals) {
    const Eigen::Vector3d n(v.x, v.y, v.z);
    a.fabric += n * n.transpose() * inv_n;  // Phi_ij = (1/N_c) sum n_i n_j
  }
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> solver(a.fabric);
  a.fabric_deviatoric = solver.eigenvalues()(2) - solver.eigenvalues()(0);
  a.a_c_paper = 7.5 * a.fabric_deviatoric;
  a.a_c_tensor = 7.5 * deviator(a.fabric);  // a^c_ij = (15/2) phi'_ij
  // Force tensors weighted by the contact-normal density: F^n_ij = <f_n n_i n_j / (1 + a^c:nn)>,
  // F^t_ij = <f_t,i n_j / (1 + a^c:nn)> (docs/physics.md §7.1).
  Eigen::Matrix3d fn = Eigen::Matrix3d::Zero(), ft = Eigen::Matrix3d::Zero();
  for (std::size_t c = 0; c < normals.size(); ++c) {
    const Eigen::Vector3d n(normals[c].x, normals[c].y, normals[c].z);
    const Eigen::Vector3d f(forces[c].x, forces[c].y, forces[c].z);
    const double weight = 1.0 / (1.0 + n.dot(a.a_c_tensor * n));
    const double f_n = f.dot(n);
    const Eigen::Vector3d f_t = f - f_n * n;
    fn += (f_n * weight * inv_n) * (n * n.transpose());
    ft += (weight * inv_n) * (f_t * n.transpose());
  }
  const double f0 = fn.trace();  // f0 = tr F^n
  a.mean_normal_force_weighted = f0;
  if (f0 != 0.0) {
    a.a_n_tensor = 7.5 * deviator(fn) / f0;                            // a^n = (15/2) F^n' / f0
    a.a_t_tensor = 5.0 * deviator(0.5 * (ft + ft.transpose())) / f0;  // a^t = 5 F^t' / f0 (symmetric part)
  }
  const Eigen::Matrix3d s = deviator(stress);
  a.a_c = signed_invariant(a.a_c_tensor, s);
  a.a_n = signed_invariant(a.a_n_tensor, s);
  a.a_t = signed_invariant(a.a_t_tensor, s);
  return a;
}

Anisotropy measure_anisotropy(const Simulation& sim, const Eigen::Matrix3d& stress) {
  std::vector<Vec3> normals, forces;
  ContactView(sim).for_each_pair([&](const PairContact& c) {
    normals.push_back(c.normal());
    forces.push_back(c.force_on_j);
  });
  return compute_anisotropy(normals, forces, stress);
}

Coordination measure_coordination(const Simulation& sim) {
  Coordination c;
  const Particles& p = sim.particles;
  std::vector<std::uint32_t> count(p.size(), 0);
  ContactView(sim).for_each_pair([&](const PairContact& pc) {
    ++count[pc.i];
    ++count[pc.j];
    ++c.contacts;
  });
  for (auto n : count) {
    if (n == 0) ++c.rattlers_0;
    if (n == 1) ++c.rattlers_1;
  }
  if (!p.size()) return c;
  c.z = 2.0 * c.contacts / p.size();
  const double active = static_cast<double>(p.size() - c.rattlers_0 - c.rattlers_1);
  c.z_mechanical = active > 0 ? (2.0 * c.contacts - c.rattlers_1) / active : 0.0;
  return c;
}

}  // namespace grainlab
