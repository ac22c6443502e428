#pragma once
// The DEM model and its step loop (docs/physics.md §10):
//   neighbour search -> contact forces and applied loads -> wall forces -> integration with
//   local damping -> wall motion.
// Boundary control (servo walls, stress paths) acts between steps by setting wall velocities.
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "contact/contact_properties.hpp"
#include "contact/pair_forces.hpp"
#include "model/particles.hpp"
#include "geometry/neighbor_list.hpp"
#include "walls/walls.hpp"

namespace grainlab {

constexpr std::size_t kSortMinParticles = 4096;

struct Settings {
  double time_step = 0.0;            // s
  double local_damping = 0.0;        // Cundall/PFC local damping coefficient alpha, [0, 1)
  Vec3 gravity{0, 0, 0};             // m/s^2
  double skin = 0.0;                 // m, Verlet skin; 0 = rebuild whenever anything moves
  // m; > 0 (and < skin): the skin is chosen afresh at each rebuild within [min_skin, skin]
  // (geometry/verlet_skin.hpp), and `skin` is its largest value. 0 = always `skin`. Like
  // `threads`, not part of a state file: whoever loads a state sets it.
  double min_skin = 0.0;
  ContactLaw contact_law = ContactLaw::hertz_mindlin;
  WallConvention wall_convention = WallConvention::elastic_half_space;
  // OpenMP threads of this model's parallel loops, passed to each region (num_threads clause,
  // util/parallel.hpp); the process-wide OpenMP setting is left alone, so models with different
  // counts can share a process. 0 = the OpenMP default (omp_get_max_threads()). Results are
  // bit-identical for any count.
  int threads = 0;
  // Models with fewer particles run every loop on one thread, whatever `threads` says: there a
  // step is too short for two cores to gain, and the particles' data moves between their caches
  // every step (3,000 spheres in the cylinder: 2 threads took 1.22-1.33x the time of 1;
  // docs/performance.md). 0 = always `threads`.
  std::size_t parallel_min_particles = 6144;
  // Spatial sorting (Morton order) of the particle arrays every this many steps, and at
  // initialisation; 0 = never. Assemblies below kSortMinParticles are never sorted: they fit
  // in cache, and array indices stay the input order.
  std::uint64_t sort_every = 1000;
  // Optional cuboid periodic cell: contacts across its faces (minimum image), positions
  // wrapped into [lo, hi) every step. Walls and periodic axes should not be combined. With a
  // velocity gradient the cell deforms every step and carries the particles with it;
  // velocities are then relative to that homogeneous flow (docs/physics.md §13.1). A boundary
  // control sets the gradient between steps, as it sets wall velocities.
  std::optional<PeriodicBox> periodic;
};

// What a grain–wall contact carries between steps (its history) and its last results.
struct WallContactRecord {
  Vec3 shear_force;        // N, stored tangential force
  RollingHistory rolling;  // N m, stored rolling and twisting moments (on the particle)
  Vec3 force_on_particle;  // N
  double normal_force = 0, overlap = 0, normal_stiffness = 0;
};

class Simulation {
 public:
  std::vector<Material> materials;
  Particles particles;
  std::vector<Wall> walls;
  Settings settings;
  double time = 0.0;        // s
  std::uint64_t step = 0;

  NeighborList neighbors;
  // Per-pair results (forces, overlaps, stiffnesses) of the current configuration, evaluated on
  // first use after each force computation (see contact/pair_forces.hpp).
  const PairContactResults& pair_results() const;
  // Call after changing the tangential history or the particles from outside the step loop, so
  // that pair_results() is evaluated afresh.
  void invalidate_pair_results() { pair_results_valid_ = false, pair_stress_.filled = false; }
  // The touching pairs' stress and affine-stiffness sums in list order (contact/pair_stress_sums.hpp)
  // of the current configuration, summed over the contact view on first use after each force
  // computation, or taken from it (keep_pair_stress_sums).
  const PairStressSums& pair_stress_sums() const;
  // For a reader of pair_stress_sums() at every step (the periodic cell's servo): each force
  // computation then sums them while it resolves the pairs, at any thread count, instead of a
  // second evaluation of every contact; the pass's sums and the view's are the same bits. Not
  // part of the model (no state file holds it). A change to the particles or the history from
  // outside the step loop then needs invalidate_pair_results().
  bool keep_pair_stress_sums = false;

  // Call after the model is set up or its materials/settings change.
  //
  // Changes between steps that the step loop picks up by itself (at the next advance() or
  // compute_forces()): walls or materials added or removed (detected by their counts) and a
  // wall's material index changed. The contact property tables are then rebuilt; a new wall
  // starts with no contact history and zero records, and the neighbour lists are rebuilt, so
  // it acts exactly as if it had been there from the start (if it touches nothing when added; a
  // particle it touches then starts that contact without history). A changed property of an
  // existing material still needs refresh_contact_properties(); a wall replaced by another
  // between two steps (the count unchanged) is not detected: call initialize() after that.
  // Every particle's and every wall's material index must be < materials.size(): otherwise
  // initialize(), advance() and compute_forces() throw std::invalid_argument naming the
  // particle (id) or the wall; a negative Settings::threads is refused the same way.
  void initialize();
  // As initialize(), but leaves forces, contact results and history at zero for the caller to
  // fill in (restoring a saved state).
  void initialize_without_forces();
  // Rebuilds the contact property tables after a material changed (e.g. friction restored
  // after preparation); takes effect at the next force evaluation.
  void refresh_contact_properties();
  // One explicit time step.
  void advance();
  // Forces at the current configuration (the first half of a step); exposed for measurements.
  // Picks up added walls and materials first (see initialize()), and rebuilds the neighbour
  // lists when the particle count no longer matches them.
  void compute_forces();

  // Reorders the particle arrays along a Morton curve (geometry/spatial_sort.hpp), carrying the
  // tangential history and the wall contacts over, and rebuilds the pair list. Particle ids stay
  // with their particles; array indices change. advance() calls it on schedule; between steps.
  void sort_particles();
  // The same for any order: new index k holds old particle order[k].
  void reorder_particles(const std::vector<std::uint32_t>& order);
  std::uint64_t sort_count = 0;
  // J, the energy dissipated by Coulomb sliding at the particle contacts, summed over the force
  // evaluations since the model was built or loaded (docs/physics.md §13.6). A diagnostic: not
  // in state files, and nothing the next step depends on.
  double friction_dissipation = 0.0;

  // Forces a neighbour rebuild at the next step (e.g. after radii or positions were changed
  // from outside the step loop).
  void invalidate_neighbors();

  // Numerical health: empty if fine, otherwise what went wrong, where, and the likely remedy
  // (non-finite state, or an overlap beyond `max_overlap_ratio` of the smaller radius).
  std::string check_health(double max_overlap_ratio = 0.1) const;

  // Restoring a saved state (io/state_file.cpp), after initialize_without_forces(): puts the
  // tangential history of pair (i, j) back, or a wall contact's history and last results.
  // False when the pair or the particle is not in the neighbour or candidate lists.
  bool restore_pair_history(std::uint32_t i, std::uint32_t j, const Vec3& shear_force, const RollingHistory& rolling = {});
  bool restore_wall_contact(std::size_t wall, std::uint32_t particle, const WallContactRecord& record);

  // Diagnostics. elastic_energy(), pair_results() (when not yet evaluated) and wall_properties()
  // read the contact property tables: after walls or materials were added they throw
  // std::logic_error until the next compute_forces() or advance() has rebuilt them.
  // wall_properties() throws std::out_of_range for a wall or material index out of range.
  double kinetic_energy() const;        // J, translational + rotational, on-step velocity estimate
  double elastic_energy() const;        // J, normal springs of grain and wall contacts
  std::size_t contact_count() const;    // touching particle pairs
  // The team size every loop of a step runs with (Settings::threads, 1 below
  // Settings::parallel_min_particles).
  int loop_threads() const {
    return particles.size() < settings.parallel_min_particles ? 1 : settings.threads;
  }
  const ContactPropertyTable& pair_properties() const { return pair_table_; }
  const ContactProperties& wall_properties(std::size_t particle_material, std::size_t wall_index) const;

 private:
  void rebuild_neighbors();
  double skin_of_next_build() const;  // Settings::skin, or the adaptive choice
  bool sort_due(std::uint64_t step_index) const;
  void compute_pair_forces();
  void compute_wall_forces();
  void evaluate_forces();  // pair, applied and wall forces, with the tables as they are
  bool integrate();  // true when the neighbour list must be rebuilt
  bool integrate_in_deforming_cell();  // the same in a cell with a velocity gradient
  bool initialized_ = false;
  // The age of the neighbour list, and whether motion used up its skin (the adaptive skin learns
  // from those lists only).
  std::uint64_t steps_since_build_ = 0;
  bool list_expired_ = false;

  // Model changes (see initialize()). check_model() throws std::invalid_argument for a material
  // index out of range or a negative thread count; adopt_model_changes() checks, rebuilds stale
  // tables and resets new walls, and returns true when a new wall needs a neighbour build.
  void check_model() const;
  bool adopt_model_changes();
  bool reset_new_walls();  // walls beyond walls_with_candidates_: no candidates, history, records
  bool tables_current() const;
  void require_current_tables(const char* caller) const;  // std::logic_error if stale
  const ContactProperties& wall_table_entry(std::size_t particle_material, std::size_t wall_index) const {
    return wall_table_[wall_index * tables_material_count_ + particle_material];
  }
  // What the contact property tables were last built for (refresh_contact_properties()).
  std::size_t tables_material_count_ = 0;
  std::vector<std::uint16_t> tables_wall_material_;  // per wall
  // Walls whose candidate lists come from a neighbour build; those beyond were added since.
  std::size_t walls_with_candidates_ = 0;

  CrossPairForces cross_pair_forces_;
  mutable PairContactResults pair_results_;
  mutable bool pair_results_valid_ = false;
  mutable PairStressSums pair_stress_;  // valid while `filled`

  ContactPropertyTable pair_table_;
  std::vector<ContactProperties> wall_table_;  // [wall][particle material]
};

}  // namespace grainlab
