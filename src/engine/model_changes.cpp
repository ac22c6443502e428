// The rules the step loop keeps about the model it is given (engine/simulation.hpp,
// Simulation::initialize()): material indices in range, and contact property tables and wall
// candidate lists that match the walls and materials present, whenever they were added.
#include "engine/simulation.hpp"

#include <algorithm>
#include <stdexcept>

#include <fmt/format.h>

namespace grainlab {

namespace {
std::string known_materials(std::size_t count) {
  if (count == 0) return "the model has no materials";
  return fmt::format("the model has {} material{} (indices 0 to {})", count, count == 1 ? "" : "s", count - 1);
}
}  // namespace

void Simulation::check_model() const {
  if (settings.threads < 0)
    throw std::invalid_argument(fmt::format("Settings::threads is {}; it must be >= 0 (0 = OpenMP default)",
                                            settings.threads));
  const std::size_t count = materials.size();
  for (const Wall& w : walls)
    if (w.material >= count)
      throw std::invalid_argument(fmt::format("wall '{}' has material index {}, but {}; add its material to "
                                              "Simulation::materials first",
                                              w.name, w.material, known_materials(count)));
  // Runs before every force evaluation: one pass for the largest index (a max over 2-byte
  // integers, which the compiler vectorises; about 1 us for 33,000 particles, against
  // milliseconds for the step), and the search for the culprit only when it is out of range.
  std::uint16_t highest = 0;
  for (const std::uint16_t m : particles.material) highest = std::max(highest, m);
  if (particles.size() == 0 || highest < count) return;
  for (std::size_t i = 0; i < particles.size(); ++i)
    if (particles.material[i] >= count)
      throw std::invalid_argument(fmt::format("particle {} (array index {}) has material index {}, but {}; add its "
                                              "material to Simulation::materials first",
                                              particles.id[i], i, particles.material[i], known_materials(count)));
}

void Simulation::refresh_contact_properties() {
  check_model();  // the wall table below indexes materials by the walls' material
  pair_table_.build(materials);
  wall_table_.resize(walls.size() * materials.size());
  tables_wall_material_.resize(walls.size());
  for (std::size_t w = 0; w < walls.size(); ++w) {
    tables_wall_material_[w] = walls[w].material;
    for (std::size_t m = 0; m < materials.size(); ++m)
      wall_table_[w * materials.size() + m] =
          make_wall_properties(materials[m], materials[walls[w].material], settings.wall_convention);
  }
  tables_material_count_ = materials.size();
}

bool Simulation::tables_current() const {
  if (materials.size() != tables_material_count_ || walls.size() != tables_wall_material_.size()) return false;
  for (std::size_t w = 0; w < walls.size(); ++w)
    if (walls[w].material != tables_wall_material_[w]) return false;
  return true;
}

void Simulation::require_current_tables(const char* caller) const {
  if (!tables_current())
    throw std::logic_error(fmt::format("Simulation::{}: walls or materials changed since the contact property tables "
                                       "were built; call compute_forces() or advance() first", caller));
}

const ContactProperties& Simulation::wall_properties(std::size_t particle_material, std::size_t wall_index) const {
  require_current_tables("wall_properties");
  if (wall_index >= walls.size() || particle_material >= materials.size())
    throw std::out_of_range(fmt::format("Simulation::wall_properties: wall {} of {}, material {} of {}", wall_index,
                                        walls.size(), particle_material, materials.size()));
  return wall_table_entry(particle_material, wall_index);
}

bool Simulation::reset_new_walls() {
  // Removed walls: those left keep their lists (they move with their Wall), so the count of
  // listed walls only shrinks.
  walls_with_candidates_ = std::min(walls_with_candidates_, walls.size());
  for (std::size_t k = walls_with_candidates_; k < walls.size(); ++k) {
    // A new wall may be a copy of another (walls.push_back(walls[0])): drop what it copied.
    Wall& w = walls[k];
    w.candidates = WallNeighborList{};
    w.contact_force.clear();
    w.contact_normal_force.clear();
    w.contact_overlap.clear();
    w.contact_stiffness.clear();
    w.force = Vec3{};
    w.normal_force_sum = 0.0;
    w.stiffness_sum = 0.0;
    w.contact_count = 0;
    w.travel_since_build = 0.0;
  }
  return walls_with_candidates_ < walls.size();
}

bool Simulation::adopt_model_changes() {
  check_model();
  if (!tables_current()) {
    refresh_contact_properties();
    invalidate_pair_results();  // evaluated with the old table
  }
  return reset_new_walls();
}

}  // namespace grainlab
