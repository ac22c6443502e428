#pragma once
// The Verlet skin chosen afresh at each neighbour rebuild (docs/physics.md §10.1).
//
// A larger skin s lists more pairs that do not touch, which the pair pass visits every step
// (its cost grows about as a s); a smaller one makes the list expire sooner, after
// n = s / w steps where w is the rate at which the fastest particle (or wall) uses up the skin,
// and each rebuild costs B. Per step a s + B w / s, least at s* = sqrt((B / a) w): there the
// list's extra pairs cost as much as its rebuilds. w is measured by the list just expired
// (s_prev / n_prev, ballistic motion), B / a is a property of the code, in d_min x steps.
//
// LAMMPS and LIGGGHTS keep a fixed `neighbor` skin; GROMACS's mdrun lengthens its list lifetime
// (nstlist) at start-up for speed and sizes its buffer to match. The contact forces do not depend
// on the skin (the pair list is in canonical order, geometry/neighbor_list.hpp): only the time a
// step takes does.
#include <algorithm>
#include <cmath>
#include <cstdint>

namespace grainlab {

// B / a, in smallest diameters x steps: a rebuild of the 33,480-sphere specimen took 19 ms, and
// the pair pass 6.1 ms more per step for each d_min of skin (1 thread, 0.02 against 0.1 d_min
// in a CSD stage; docs/performance.md "Round five"). The search of round seven rebuilds
// faster, and the pair pass of round eight passes over a loose list's open pairs cheaply; a
// compaction measured with 1.5, 3 and 6 ran equally fast at 1.5 and 3 and 6-10 % further in its
// loose start at 6 (docs/physics.md §10.1). Kept at 3.
inline constexpr double kSkinBalance = 3.0;

// The skin of the next build, m: s* from the last list's lifetime `steps_since_build` at skin
// `previous_skin`, within [min_skin, max_skin]. d_min: the smallest diameter, m. The square
// root damps it: a list that lived 4x shorter doubles the skin.
inline double next_verlet_skin(double previous_skin, std::uint64_t steps_since_build, double d_min, double min_skin,
                               double max_skin) {
  if (steps_since_build == 0 || previous_skin <= 0.0) return max_skin;
  const double used_per_step = previous_skin / static_cast<double>(steps_since_build);
  return std::clamp(std::sqrt(kSkinBalance * d_min * used_per_step), min_skin, max_skin);
}

}  // namespace grainlab
