#pragma once
// The touching pairs of a stretch of the Verlet list, picked out before the contact law runs,
// for lists whose pairs are mostly open: in a compaction the grains are apart (in the one
// measured, 3.8 % of the listed pairs touched after 5,000 steps and 54 % after 20,000;
// docs/performance.md, rounds seven and eight). The
// pair pass (contact/pair_forces.cpp) then gathers, resolves and accumulates only the
// touching ones. The test is the contact law's own, d^2 < (R_i + R_j)^2 on the same branch
// vector with the same roundings (contact_kinematics), so a pair is picked exactly when the
// law would give it a force. An open pair contributes exact zeros, which skipping leaves out
// of no sum, and its tangential history is dropped here as the law drops it: the results are
// the same bits either way. The picking itself is a kernel (contact/touching_pairs-inl.hpp).
#include <cstdint>


namespace grainlab {

// The picked pairs, in list order: list index, members, and the cross-pair slot of a pair
// whose second member lies beyond the block (the slot it has in list order, open pairs counted).
template <int Capacity>
struct TouchingPairs {
  std::uint32_t pair[Capacity], first[Capacity], second[Capacity], slot[Capacity];
  int count = 0;
};

}  // namespace grainlab
