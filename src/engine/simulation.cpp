#include "engine/simulation.hpp"

#include "engine/model_checks.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <fmt/format.h>
#include <stdexcept>

#include "contact/hertz_mindlin.hpp"
#include "contact/pair_forces.hpp"
#include "engine/contact_view.hpp"
#include "geometry/spatial_sort.hpp"
#include "geometry/verlet_skin.hpp"
#include "integrate/leapfrog.hpp"
#include "walls/wall_forces.hpp"

namespace grainlab {

namespace {
template <class T>
void permute_array(std::vector<T>& v, const std::vector<std::uint32_t>& order) {
  std::vector<T> out(order.size());
  for (std::size_t k = 0; k < order.size(); ++k) out[k] = v[order[k]];
  v = std::move(out);
}
}  // namespace

const PairContactResults& Simulation::pair_results() const {
  if (!pair_results_valid_) {
    require_current_tables("pair_results");
    evaluate_pair_contacts(particles, pair_table_, settings.contact_law, neighbors, pair_results_, loop_threads());
    pair_results_valid_ = true;
  }
  return pair_results_;
}

const PairStressSums& Simulation::pair_stress_sums() const {
  if (!pair_stress_.filled) {
    PairStressSums sums;
    ContactView(*this).for_each_pair_force(
        [&](const Vec3& branch, const Vec3& force_on_j, double normal_stiffness) { sums.add(branch, force_on_j, normal_stiffness); });
    sums.filled = true;
    pair_stress_ = sums;
  }
  return pair_stress_;
}

void Simulation::initialize_without_forces() {
  refresh_contact_properties();
  neighbors = NeighborList{};
  for (Wall& w : walls) w.candidates = WallNeighborList{};
  rebuild_neighbors();
  invalidate_pair_results();
  for (Wall& w : walls) {
    const std::size_t m = w.candidates.particle.size();
    w.contact_force.assign(m, Vec3{});
    w.contact_normal_force.assign(m, 0.0);
    w.contact_overlap.assign(m, 0.0);
    w.contact_stiffness.assign(m, 0.0);
  }
  initialized_ = true;
}

void Simulation::initialize() {
  refresh_contact_properties();
  // Walls added since an earlier initialisation (or copied from another wall) carry no history
  // into the build below.
  reset_new_walls();
  if (sort_due(0)) sort_particles();
  rebuild_neighbors();
  // Nothing has moved yet: no tangential increment at t = 0.
  const double dt = settings.time_step;
  settings.time_step = 0.0;
  compute_forces();
  settings.time_step = dt;
  initialized_ = true;
}

// A list that expired by motion sets the skin of the next one; a first build, or one forced by
// a model change, a sort or a load, keeps the skin it has (the largest at first).
double Simulation::skin_of_next_build() const {
  const bool adaptive = settings.min_skin > 0.0 && settings.min_skin < settings.skin;
  if (!adaptive || neighbors.build_count == 0) return settings.skin;
  const double current = std::clamp(neighbors.skin, settings.min_skin, settings.skin);
  if (!list_expired_ || steps_since_build_ == 0 || particles.size() == 0) return current;
  return next_verlet_skin(current, steps_since_build_, 2.0 * neighbors.min_radius, settings.min_skin, settings.skin);
}

void Simulation::rebuild_neighbors() {
  if (settings.periodic)
    for (Vec3& x : particles.position) x = settings.periodic->wrap(x);
  neighbors.build(particles.position, particles.radius, skin_of_next_build(), settings.periodic, loop_threads());
  for (Wall& w : walls) {
    w.candidates.assign(find_wall_candidates(w, particles, neighbors.skin));
    w.travel_since_build = 0.0;
  }
  walls_with_candidates_ = walls.size();
  steps_since_build_ = 0;
  list_expired_ = false;
}

bool Simulation::sort_due(std::uint64_t step_index) const {
  return settings.sort_every > 0 && particles.size() >= kSortMinParticles && step_index % settings.sort_every == 0;
}

void Simulation::sort_particles() {
  const std::size_t n = particles.size();
  if (n == 0) return;
  // Bins of one largest diameter over the periodic cell or the bounding box.
  const double r_max = *std::max_element(particles.radius.begin(), particles.radius.end());
  Vec3 lo = particles.position[0], hi = lo;
  if (settings.periodic) {
    lo = settings.periodic->lo, hi = settings.periodic->hi;
  } else {
    for (const Vec3& x : particles.position)
      for (int k = 0; k < 3; ++k) lo[k] = std::min(lo[k], x[k]), hi[k] = std::max(hi[k], x[k]);
  }
  reorder_particles(morton_order(particles.position, lo, hi, 2.0 * r_max));
  ++sort_count;
}

void Simulation::reorder_particles(const std::vector<std::uint32_t>& order) {
  const std::size_t n = particles.size();
  if (order.size() != n) throw std::invalid_argument("reorder_particles: the order must list every particle once");
  std::vector<std::uint32_t> new_index(n, static_cast<std::uint32_t>(n));
  for (std::size_t k = 0; k < n; ++k) {
    if (order[k] >= n || new_index[order[k]] != n)
      throw std::invalid_argument("reorder_particles: the order must list every particle once");
    new_index[order[k]] = static_cast<std::uint32_t>(k);
  }

  // Contact history in the new numbering. A pair whose members change order stores the
  // force on its new second member: -F (and its moments, RollingHistory::swapped).
  struct Held { std::uint32_t i, j; Vec3 shear; RollingHistory rolling; };
  std::vector<Held> held;
  for (std::size_t i = 0; i < n && neighbors.row_start.size() == n + 1; ++i)
    for (std::uint32_t k = neighbors.row_start[i]; k < neighbors.row_start[i + 1]; ++k) {
      if (neighbors.shear_force[k] == Vec3{} && !neighbors.rolling_history[k].held()) continue;
      std::uint32_t a = new_index[i], b = new_index[neighbors.partner[k]];
      Vec3 f = neighbors.shear_force[k];
      RollingHistory r = neighbors.rolling_history[k];
      if (a > b) std::swap(a, b), f = -f, r = r.swapped();
      held.push_back({a, b, f, r});
    }
  std::sort(held.begin(), held.end(), [](const Held& x, const Held& y) { return x.i != y.i ? x.i < y.i : x.j < y.j; });
  neighbors.row_start.assign(n + 1, 0);
  neighbors.partner.resize(held.size());
  neighbors.shear_force.resize(held.size());
  neighbors.rolling_history.resize(held.size());
  for (std::size_t h = 0; h < held.size(); ++h) {
    ++neighbors.row_start[held[h].i + 1];
    neighbors.partner[h] = held[h].j;
    neighbors.shear_force[h] = held[h].shear;
    neighbors.rolling_history[h] = held[h].rolling;
  }
  for (std::size_t i = 0; i < n; ++i) neighbors.row_start[i + 1] += neighbors.row_start[i];
  // Wall candidates and their contact records, renumbered and back in ascending particle order.
  for (Wall& w : walls) {
    const std::size_t m = w.candidates.particle.size();
    std::vector<std::uint32_t> by_new(m);
    std::iota(by_new.begin(), by_new.end(), 0u);
    std::sort(by_new.begin(), by_new.end(), [&](std::uint32_t x, std::uint32_t y) {
      return new_index[w.candidates.particle[x]] < new_index[w.candidates.particle[y]];
    });
    for (std::uint32_t& q : w.candidates.particle) q = new_index[q];
    permute_array(w.candidates.particle, by_new);
    permute_array(w.candidates.shear_force, by_new);
    permute_array(w.candidates.rolling_history, by_new);
    if (w.contact_force.size() == m) {
      permute_array(w.contact_force, by_new);
      permute_array(w.contact_normal_force, by_new);
      permute_array(w.contact_overlap, by_new);
      permute_array(w.contact_stiffness, by_new);
    }
  }
  particles.permute(order);
  // The pair list and the wall lists around the new order. The walls' lists are searched again
  // too: the build resets every particle's reference position for the skin/2 check, so lists
  // kept from an earlier build would miss a particle that has since drifted towards a wall
  // (tests/engine/sort_wall_candidates_test.cpp). Their history follows the renumbered particles.
  rebuild_neighbors();
  invalidate_pair_results();
}

void Simulation::invalidate_neighbors() {
  neighbors.position_at_build.clear();
  invalidate_pair_results();
}

void Simulation::compute_pair_forces() {
  // New forces: what was evaluated or summed for the old ones is stale. For a reader at every
  // step the pass sums the touching pairs while it resolves them (and sets pair_stress_.filled).
  invalidate_pair_results();
  friction_dissipation += accumulate_pair_forces(particles, pair_table_, settings.contact_law, settings.time_step,
                                                 neighbors, cross_pair_forces_, loop_threads(),
                                                 keep_pair_stress_sums ? &pair_stress_ : nullptr);
}

void Simulation::compute_wall_forces() {
  for (std::size_t w = 0; w < walls.size(); ++w)
    grainlab::compute_wall_forces(walls[w], &wall_table_[w * materials.size()], materials.size(),
                                  settings.contact_law, settings.time_step, particles, loop_threads());
}

void Simulation::evaluate_forces() {
  compute_pair_forces();  // contacts between particles, then the applied loads
  compute_wall_forces();
}

void Simulation::compute_forces() {
  const bool new_walls = adopt_model_changes();
  // Particles added or removed since the last build: the pair list no longer matches them.
  const bool particles_changed = neighbors.row_start.size() != particles.size() + 1;
  if (new_walls || particles_changed) rebuild_neighbors();
  evaluate_forces();
}

bool Simulation::integrate() {
  if (settings.periodic && settings.periodic->deforming()) return integrate_in_deforming_cell();
  // The displacement check of the Verlet list (some particle moved
  // more than skin/2 since the last build) in the same pass. A cell that deformed since the
  // build and now stands still: one rebuild in the new cell.
  const bool cell_changed = settings.periodic && !(settings.periodic->length() == neighbors.cell_length_at_build);
  return integrate_leapfrog(particles, settings.time_step, settings.local_damping, settings.gravity,
                            settings.periodic ? &*settings.periodic : nullptr, neighbors.position_at_build,
                            0.5 * neighbors.skin, loop_threads()) || cell_changed;
}

// The cell and the particles move with the homogeneous flow (docs/physics.md §13.1). Verlet
// check (§13.2): a pair outside the list at the build (|l| >= R_i + R_j + skin) cannot touch
// while 2 u_max <= skin - (1 - lambda_min) (2 R_max + skin), u the displacement relative to the
// flow since the build and lambda_min the smallest edge ratio (now / at the build).
bool Simulation::integrate_in_deforming_cell() {
  PeriodicBox& box = *settings.periodic;
  const double dt = settings.time_step;
  const PeriodicBox next = box.deformed(dt);
  double shrink = 0.0;
  for (int k = 0; k < 3; ++k)
    if (neighbors.cell_length_at_build[k] > 0.0)
      shrink = std::max(shrink, 1.0 - next.length()[k] / neighbors.cell_length_at_build[k]);
  const double allowed = 0.5 * (neighbors.skin - shrink * neighbors.max_cutoff);
  const bool rebuild = integrate_leapfrog_in_deforming_cell(particles, dt, settings.local_damping, settings.gravity, box,
                                                            neighbors.position_at_build, neighbors.cell_length_at_build,
                                                            allowed, loop_threads());
  box = next;
  neighbors.periodic_box = box;  // branch vectors and the flow velocity of the new cell
  return rebuild;
}

// One step, t -> t + dt. On entry the forces F(t) of the configuration x(t) are known (from
// initialize() or the previous step); velocities are v(t - dt/2).
void Simulation::advance() {
  if (!initialized_) throw std::logic_error("Simulation::advance before initialize");
  // Walls or materials added since the last step: checked and tabulated before anything moves
  // (a refused model is left as it was); a new wall gets its candidates at the search below.
  const bool new_walls = adopt_model_changes();
  bool rebuild = integrate() || new_walls;                  // v(t+dt/2), x(t+dt); moved beyond skin/2?
  for (Wall& w : walls) w.move(settings.time_step);         // prescribed / servo-set wall motion
  for (const Wall& w : walls) rebuild = rebuild || w.travel_since_build > 0.5 * neighbors.skin;
  ++steps_since_build_;
  list_expired_ = rebuild;
  if (sort_due(step + 1)) sort_particles();                // spatial sorting on schedule
  if (rebuild) rebuild_neighbors();                         // neighbour search
  evaluate_forces();                                        // F(t+dt): contacts, walls, applied loads
  time += settings.time_step;
  ++step;
}

double Simulation::kinetic_energy() const {
  // On-step velocity v(t) ~ v(t - dt/2) + dt/2 F(t)/m (undamped estimate).
  double e = 0.0;
  const double h = 0.5 * settings.time_step;
  for (std::size_t i = 0; i < particles.size(); ++i) {
    Vec3 v = particles.velocity[i], w = particles.angular_velocity[i];
    for (int k = 0; k < 3; ++k) {
      if (!(particles.blocked[i] & (kBlockX << k))) v[k] += h * (particles.force[i][k] / particles.mass[i] + settings.gravity[k]);
      if (!(particles.blocked[i] & (kBlockSpinX << k))) w[k] += h * particles.torque[i][k] / particles.inertia[i];
    }
    e += 0.5 * particles.mass[i] * norm2(v) + 0.5 * particles.inertia[i] * norm2(w);
  }
  return e;
}

double Simulation::elastic_energy() const {
  require_current_tables("elastic_energy");
  double e = 0.0;
  const bool hertz = settings.contact_law == ContactLaw::hertz_mindlin;
  auto energy = [&](const ContactProperties& c, double r, double overlap) {
    return hertz ? HertzMindlin::normal_energy(c, r, overlap) : LinearSpring::normal_energy(c, r, overlap);
  };
  const ContactView contacts(*this);
  const Particles& p = particles;
  contacts.for_each_pair([&](const PairContact& c) {
    const double r = p.radius[c.i] * p.radius[c.j] / (p.radius[c.i] + p.radius[c.j]);
    e += energy(pair_table_(p.material[c.i], p.material[c.j]), r, c.overlap);
  });
  contacts.for_each_wall_contact([&](const WallContact& c) {
    const ContactProperties& cp = wall_table_entry(p.material[c.particle], c.wall);
    e += energy(cp, cp.radius_factor * p.radius[c.particle], c.overlap);
  });
  return e;
}

std::string Simulation::check_health(double max_overlap_ratio) const {
  // Values no model may hold (an infinite mass, a negative time step: engine/model_checks.hpp).
  if (const std::string impossible = model_problem(*this); !impossible.empty())
    return fmt::format("step {}: the model holds an impossible value: {}", step, impossible);
  const Particles& p = particles;
  auto finite = [](const Vec3& v) { return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z); };
  for (std::size_t i = 0; i < p.size(); ++i)
    if (!finite(p.position[i]) || !finite(p.velocity[i]) || !finite(p.angular_velocity[i]) || !finite(p.force[i]))
      return fmt::format("step {}: particle {} has a non-finite position, velocity or force; the time step ({:.3g} s) "
                         "is probably too large or a servo gain too high", step, p.id[i], settings.time_step);
  std::string problem;
  const ContactView contacts(*this);
  contacts.for_each_pair([&](const PairContact& c) {
    const double limit = max_overlap_ratio * std::min(p.radius[c.i], p.radius[c.j]);
    if (problem.empty() && c.overlap > limit)
      problem = fmt::format("step {}: particles {} and {} overlap by {:.3g} m, over {} of the smaller radius: the "
                            "specimen is being loaded too fast or the time step ({:.3g} s) is too large",
                            step, p.id[c.i], p.id[c.j], c.overlap, max_overlap_ratio, settings.time_step);
  });
  if (!problem.empty()) return problem;
  contacts.for_each_wall_contact([&](const WallContact& c) {
    if (problem.empty() && c.overlap > max_overlap_ratio * p.radius[c.particle])
      problem = fmt::format("step {}: particle {} overlaps wall '{}' by {:.3g} m, over {} of its radius: the wall moves "
                            "too fast (servo velocity cap, strain rate) or the time step is too large",
                            step, p.id[c.particle], walls[c.wall].name, c.overlap, max_overlap_ratio);
  });
  return problem;
}

std::size_t Simulation::contact_count() const {
  std::size_t n = 0;
  for (auto t : pair_results().touching) n += t;
  return n;
}

bool Simulation::restore_pair_history(std::uint32_t i, std::uint32_t j, const Vec3& shear_force,
                                      const RollingHistory& rolling) {
  if (i >= particles.size() || neighbors.row_start.size() != particles.size() + 1) return false;
  for (std::uint32_t k = neighbors.row_start[i]; k < neighbors.row_start[i + 1]; ++k)
    if (neighbors.partner[k] == j) {
      neighbors.shear_force[k] = shear_force;
      neighbors.rolling_history[k] = rolling;
      invalidate_pair_results();
      return true;
    }
  return false;
}

bool Simulation::restore_wall_contact(std::size_t wall, std::uint32_t particle, const WallContactRecord& record) {
  if (wall >= walls.size()) return false;
  Wall& w = walls[wall];
  const auto& candidates = w.candidates.particle;
  const auto at = std::lower_bound(candidates.begin(), candidates.end(), particle);  // ascending particle order
  if (at == candidates.end() || *at != particle) return false;
  const auto c = static_cast<std::size_t>(at - candidates.begin());
  w.candidates.shear_force[c] = record.shear_force;
  w.candidates.rolling_history[c] = record.rolling;
  w.contact_force[c] = record.force_on_particle;
  w.contact_normal_force[c] = record.normal_force;
  w.contact_overlap[c] = record.overlap;
  w.contact_stiffness[c] = record.normal_stiffness;
  return true;
}

}  // namespace grainlab
