#include "measure/fabric.hpp"

namespace grainlab {

Fabric measure_fabric(const Simulation& sim) {
  Fabric f;
  const Particles& p = sim.particles;
  const NeighborList& nl = sim.neighbors;
  for (std::size_t i = 0; i < p.size(); ++i)
    for (std::uint32_t k = nl.row_start[i]; k < nl.row_start[i + 1]; ++k) {
      if (!sim.pair_results.touching[k]) continue;
      const Vec3 l = p.position[nl.partner[k]] - p.position[i];
      const Eigen::Vector3d n = Eigen::Vector3d(l.x, l.y, l.z).normalized();
      f.tensor += n * n.transpose();
      ++f.contacts;
    }
  if (f.contacts == 0) return f;
  f.tensor /= static_cast<double>(f.contacts);
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> solver(f.tensor);
  f.eigenvalues = solver.eigenvalues();
  f.deviatoric = f.eigenvalues(2) - f.eigenvalues(0);
  return f;
}

}  // namespace grainlab
