#pragma once
// ParaView output: particles (VTU points with radius, velocity, displacement since a reference
// state, contact count), the contact network as lines carrying the normal force (force
// chains), the walls as surfaces, and .pvd time series collecting the snapshots.
#include <string>
#include <vector>

#include "engine/simulation.hpp"

namespace grainlab {

class VtkSeries {
 public:
  // Files go to directory/vtk/; `reference` positions (by particle id) define the displacement.
  VtkSeries(std::string directory, std::vector<Vec3> reference_by_id);
  void write(const Simulation& sim);  // one snapshot: particles, contacts, walls; rewrites the .pvd files
  // For checkpoints: what the series has written so far.
  const std::vector<Vec3>& reference() const { return reference_; }
  const std::vector<std::pair<double, int>>& snapshots() const { return snapshots_; }
  void set_snapshots(std::vector<std::pair<double, int>> s) { snapshots_ = std::move(s); }

 private:
  std::string dir_;
  std::vector<Vec3> reference_;
  std::vector<std::pair<double, int>> snapshots_;  // time, index
};

}  // namespace grainlab
