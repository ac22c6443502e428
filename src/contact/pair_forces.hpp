#pragma once
// Contact forces between particles over the Verlet list (docs/physics.md §1, §10 step 2).
#include <cstdint>
#include <vector>

#include "contact/contact_properties.hpp"
#include "contact/pair_stress_sums.hpp"
#include "model/particles.hpp"
#include "geometry/neighbor_list.hpp"

namespace grainlab {

// Per-pair results of the current configuration, aligned with NeighborList::partner. Only the
// measurements, outputs and checks read them, so the step does not store them: they are
// evaluated on demand (evaluate_pair_contacts) from the positions, velocities and the stored
// tangential history, with the same arithmetic as the step, and so with the same values. (A
// reader at every step asks the step for its sums instead: `stress_sums` below.) Readers test
// `touching` first (engine/contact_view.hpp).
struct PairContactResults {
  std::vector<Vec3> force_on_j;  // N (force on i is the negative)
  std::vector<Vec3> torque_i;    // N m
  std::vector<Vec3> torque_j;    // N m
  std::vector<double> overlap;   // m, > 0 only for touching pairs
  std::vector<double> normal_force;       // N
  std::vector<double> normal_stiffness;   // N/m
  std::vector<std::uint8_t> touching;
  void resize(std::size_t n);
};

// Contributions of the cross pairs (NeighborList::cross_slot) of the last evaluation, one per
// slot, and what the pair pass keeps between steps to choose its path.
struct CrossPairForces {
  std::vector<Vec3> force_on_j;  // N
  std::vector<Vec3> torque_j;    // N m
  std::vector<double> block_slip_work;  // J, per accumulation block: the Coulomb cap's dissipation
  // The pair pass picks out the touching pairs before the contact law (contact/touching_pairs.hpp)
  // while fewer than kSelectBelowShare of the listed pairs touched at the last count; above,
  // it resolves every listed pair and counts again after kRecountEvery steps. The path
  // changes the time a step takes, never its results.
  static constexpr double kSelectBelowShare = 0.6;
  static constexpr std::uint32_t kRecountEvery = 100;
  std::vector<std::uint32_t> block_touching;  // touching pairs per block, at a counting step
  double touching_share = 0.0;                // of the listed pairs, at the last count (0: none yet)
  std::uint32_t steps_since_count = 0;
  // A parallel pass asked for the stress sums stores the touching pairs' terms of the blocks
  // that it does not run in order from the first (contact/pair_stress_sums.hpp): block b's at
  // [row_start[b's first particle], + block_stress_terms[b]), in list order.
  std::vector<PairStressTerm> stress_terms;
  std::vector<std::uint32_t> block_stress_terms;
  void resize(std::size_t n);
};

// Evaluates every listed pair (overlap, Hertz–Mindlin or linear force, tangential history
// update) and sets particles.force / torque to the sums of the contact forces and torques,
// plus the applied force (particles.applied_force; each particle's sum starts from it).
// `shear_dt` is the time over which the current velocities acted (the step size; 0 at
// initialisation, when nothing has moved yet).
//
// Summation order (fixed, so results never depend on the thread count, the skin or when the
// list was rebuilt): the particles are cut into the list's fixed blocks. Starting from the
// applied force, within a block a
// particle's force is summed in list order (rows by ascending first member, each row by
// ascending second member), except that pairs whose second member lies in a later block
// ("cross pairs") are stored per slot and added to it last, in ascending first member. Blocks
// are independent and run in parallel; LAMMPS' and YADE's per-thread force arrays reduce in
// thread order instead, which is why their results change with the thread count.
// `threads`: OpenMP threads of the block loop (Settings::threads; 0 = OpenMP default).
// Returns the energy the Coulomb cap dissipated over the pairs (J; docs/physics.md §13.6), summed
// in the same fixed order: the same for any thread count.
// `stress_sums`, when not null, receives the touching pairs' sums in list order, the contact
// view's bits, for any thread count (and `filled` is set).
double accumulate_pair_forces(Particles& particles, const ContactPropertyTable& table, ContactLaw law, double shear_dt,
                              NeighborList& list, CrossPairForces& cross, int threads,
                              PairStressSums* stress_sums = nullptr);

// Per-pair results for the configuration and the tangential history as they are now, without
// changing the history. `threads` as above.
void evaluate_pair_contacts(const Particles& particles, const ContactPropertyTable& table, ContactLaw law,
                            const NeighborList& list, PairContactResults& out, int threads);

}  // namespace grainlab
