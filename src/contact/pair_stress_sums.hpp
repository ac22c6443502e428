#pragma once
// The sums over the touching particle pairs that a reader at every step needs (the periodic
// cell's servo, docs/physics.md §13.3): sum_c f (x) l, the Love–Weber average stress times the
// volume (f the force on j, l = x_j - x_i by minimum image: the contact view's conventions), and
// per axis sum_c k_n (n_k l_k)^2, the affine normal stiffness times the volume. Summed in list
// order over the touching pairs, each pair's terms as PairStressTerm::of computes them. The pair
// pass adds them while it resolves the pairs of the blocks it runs in order from the first, and
// stores the terms of the other blocks' touching pairs (a parallel pass) to add them after, in
// list order again; the same sum over the contact view gives the same bits (engine/simulation.hpp
// pair_stress_sums()).
#include <cstdint>

#include "geometry/vec3.hpp"

namespace grainlab {

// One touching pair's twelve terms: value[3a + b] = f_a l_b, value[9 + k] = k_n (n_k l_k)^2.
struct alignas(32) PairStressTerm {
  double value[12];

  [[gnu::always_inline]] static inline PairStressTerm of(const Vec3& branch, const Vec3& force_on_j,
                                                         double normal_stiffness_n) {
    PairStressTerm t;
    for (int a = 0; a < 3; ++a)
      for (int b = 0; b < 3; ++b) t.value[3 * a + b] = force_on_j[a] * branch[b];
    const double inverse_length2 = 1.0 / norm2(branch);
    for (int k = 0; k < 3; ++k) {
      const double l2 = branch[k] * branch[k];
      t.value[9 + k] = normal_stiffness_n * l2 * l2 * inverse_length2;  // k_n (n_k l_k)^2 = k_n l_k^4 / |l|^2
    }
    return t;
  }
};

struct PairStressSums {
  double force_branch[3][3] = {};  // N m, [a][b] = sum f_a l_b
  double normal_stiffness[3] = {};  // N m, [k] = sum k_n (n_k l_k)^2, n = l / |l|
  std::uint64_t contacts = 0;      // touching pairs
  bool filled = false;             // summed for the current configuration

  // Each sum's next term: the same additions in the same order whether the terms were stored
  // first or not (a sum starting at +0 never holds -0, so no sign of zero can differ either).
  [[gnu::always_inline]] inline void add(const PairStressTerm& t) {
    for (int a = 0; a < 3; ++a)
      for (int b = 0; b < 3; ++b) force_branch[a][b] += t.value[3 * a + b];
    for (int k = 0; k < 3; ++k) normal_stiffness[k] += t.value[9 + k];
    ++contacts;
  }
  [[gnu::always_inline]] inline void add(const Vec3& branch, const Vec3& force_on_j, double normal_stiffness_n) {
    add(PairStressTerm::of(branch, force_on_j, normal_stiffness_n));
  }
};

}  // namespace grainlab
