// Fabric and anisotropy on assemblies whose answers are known (docs/physics.md §7).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "lab/psd.hpp"
#include "measure/anisotropy.hpp"
#include "support/models.hpp"

using namespace grainlab;
using namespace grainlab::test;

TEST(Anisotropy, SimpleCubicLatticeIsIsotropic) {
  // 6 x 6 x 6 spheres on a simple cubic lattice, spacing slightly below 2R: every contact normal
  // is a lattice axis and each axis carries the same number of contacts, so Phi = I/3 exactly.
  Simulation sim;
  sim.materials = {grain_material(0.3)};
  const double r = 1e-4, spacing = 2 * r * (1 - 1e-4);
  for (int i = 0; i < 6; ++i)
    for (int j = 0; j < 6; ++j)
      for (int k = 0; k < 6; ++k) sim.particles.add({i * spacing, j * spacing, k * spacing}, r, {}, {}, 0, 2650);
  sim.settings.time_step = 1e-9;
  sim.settings.skin = 0.1 * r;
  sim.initialize();
  const Anisotropy a = measure_anisotropy(sim, Eigen::Matrix3d::Identity());
  EXPECT_EQ(a.contacts, 3u * 5 * 6 * 6);
  EXPECT_NEAR((a.fabric - Eigen::Matrix3d::Identity() / 3).cwiseAbs().maxCoeff(), 0.0, 1e-15);
  EXPECT_NEAR(a.a_c, 0.0, 1e-14);
  EXPECT_NEAR(a.a_c_paper, 0.0, 1e-14);
  EXPECT_NEAR(a.fabric_deviatoric, 0.0, 1e-15);
  const Coordination z = measure_coordination(sim);
  // Z = 2 N_c / N_p = 2 * 540 / 216 = 5; corner particles have 3 contacts, no rattlers.
  EXPECT_DOUBLE_EQ(z.z, 5.0);
  EXPECT_DOUBLE_EQ(z.z_mechanical, 5.0);
}

// A synthetic axisymmetric distribution (axis z): normal density E(n) ~ 1 + a^c_ij n_i n_j,
// mean normal force f0 (1 + a^n_ij n_i n_j), tangential f0 (a^t.n - (n.a^t.n) n), with
// a^x = a_x diag(-1/3, -1/3, 2/3) so that sqrt(3/2 a:a) = a_x.
TEST(Anisotropy, SyntheticDistributionRecoversPrescribedCoefficients) {
  const double a_c = 0.3, a_n = 0.5, a_t = 0.2, f0 = 1.0;
  const Eigen::Matrix3d shape = Eigen::Vector3d(-1.0 / 3, -1.0 / 3, 2.0 / 3).asDiagonal();
  Random random{12345};
  std::vector<Vec3> normals, forces;
  while (normals.size() < 400000) {
    // Uniform direction, kept with probability (1 + a_c n.shape.n) / (1 + 2/3 a_c).
    const double z = 2 * random.uniform() - 1, phi = 2 * M_PI * random.uniform(), s = std::sqrt(1 - z * z);
    const Eigen::Vector3d n(s * std::cos(phi), s * std::sin(phi), z);
    if (random.uniform() * (1 + 2.0 / 3 * a_c) > 1 + a_c * n.dot(shape * n)) continue;
    const Eigen::Vector3d ft = f0 * a_t * (shape * n - n.dot(shape * n) * n);
    const Eigen::Vector3d f = f0 * (1 + a_n * n.dot(shape * n)) * n + ft;
    normals.push_back({n.x(), n.y(), n.z()});
    forces.push_back({f.x(), f.y(), f.z()});
  }
  const Eigen::Matrix3d stress = Eigen::Vector3d(1, 1, 2).asDiagonal();  // axial compression: positive sign
  const Anisotropy a = compute_anisotropy(normals, forces, stress);
  std::printf("  recovered a_c %.4f (0.3), paper form %.4f, a_n %.4f (0.5), a_t %.4f (0.2), f0 %.4f (1)\n", a.a_c,
              a.a_c_paper, a.a_n, a.a_t, a.mean_normal_force_weighted);
  EXPECT_NEAR(a.a_c / a_c, 1.0, 0.02);
  EXPECT_NEAR(a.a_c_paper / a_c, 1.0, 0.02);  // axisymmetric: (15/2)(Phi1 - Phi3) = the invariant
  EXPECT_NEAR(a.a_n / a_n, 1.0, 0.02);
  EXPECT_NEAR(a.a_t / a_t, 1.0, 0.02);
  EXPECT_NEAR(a.mean_normal_force_weighted / f0, 1.0, 0.02);
  // Extension loading flips the sign of every invariant.
  const Anisotropy b = compute_anisotropy(normals, forces, Eigen::Matrix3d(Eigen::Vector3d(2, 2, 1).asDiagonal()));
  EXPECT_LT(b.a_c, 0);
  EXPECT_LT(b.a_n, 0);
}
