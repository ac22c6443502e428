#pragma once
// Nicot et al. (2012) particle-scale second-order work over an increment window (paper eq. 2,
// docs/physics.md §6.2):  W2^P = sum_c df^c . dl^c + sum_p df^p . dx^p,
// l^c = x_head - x_tail, f^c = contact force on the tail particle (so that a contact loaded
// quasi-statically gives df.dl > 0), f^p = resultant force on p (contacts + walls + applied,
// no damping). Contacts are paired across the window by particle ids; a contact present at
// only one end counts with zero force at the other. Identity (exact up to round-off):
//   W2^P = sum_{wall contacts} df^{w->p} . dx_p.
#include <cstdint>
#include <vector>

#include "engine/simulation.hpp"

namespace grainlab {

struct WorkSnapshot {
  std::vector<std::uint64_t> contact_key;  // tail id << 32 | head id, ascending
  std::vector<Vec3> contact_force;         // on the tail, N
  std::vector<Vec3> contact_branch;        // x_head - x_tail, m
  std::vector<std::uint64_t> wall_key;     // wall index << 32 | particle id, ascending
  std::vector<Vec3> wall_force;            // on the particle, N
  std::vector<Vec3> position;              // by particle id, m
  std::vector<Vec3> resultant;             // by particle id, N
  double time = 0.0;
  std::uint64_t step = 0;
};

WorkSnapshot take_work_snapshot(const Simulation& sim);

struct SecondOrderWork {
  double contact_term = 0, particle_term = 0, wall_term = 0;  // J
  double particle_scale = 0;                                  // W2^P = contact + particle terms, J
  double normalized = 0;                                      // W2^P / scale, in [-1, 1]
  double scale = 0;                                           // sum |df||dl| + sum |df^p||dx^p|, J
  double negative_fraction = 0;                               // fraction of paired contacts with df.dl < 0
  std::size_t paired_contacts = 0;
};

// `cell`: the model's periodic cell (positions wrap; differences by minimum image), or none.
// In a periodic cell the contacts across the faces carry the cell's boundary work in their dl
// (their branch is the minimum image), so W2^P keeps its meaning without walls
// (docs/physics.md §13.4).
SecondOrderWork second_order_work(const WorkSnapshot& before, const WorkSnapshot& after,
                                  const PeriodicBox* cell = nullptr);

}  // namespace grainlab
