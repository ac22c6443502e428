#include "contact/pair_forces.hpp"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstring>
#include <vector>

#include "contact/pair_batch.hpp"
#include "contact/touching_pairs.hpp"
#include "geometry/periodic_box.hpp"
#include "util/parallel.hpp"

namespace grainlab {

void PairContactResults::resize(std::size_t n) {
  force_on_j.resize(n); torque_i.resize(n); torque_j.resize(n); overlap.resize(n);
  normal_force.resize(n); normal_stiffness.resize(n); touching.resize(n);
}

void CrossPairForces::resize(std::size_t n) {
  force_on_j.resize(n); torque_j.resize(n);
}

namespace {

using namespace pair_batch;

template <class Law, bool Dashpot, bool Periodic>
void evaluate(const Particles& particles, const ContactPropertyTable& table, const NeighborList& list,
              PairContactResults& out, int threads) {
  const ParticleView p(particles);
  const PeriodicBox box = list.periodic_box.value_or(PeriodicBox{});
  const bool deforming = box.deforming();
  for_each_index(particles.size(), threads, [&](std::size_t i) {
    for (std::uint32_t k = list.row_start[i]; k < list.row_start[i + 1]; ++k) {
      const std::uint32_t j = list.partner[k];
      PairKinematics c;
      const Vec3 l = branch_vector<Periodic>(p, i, j, box);
      Vec3 dv = p.velocity[j] - p.velocity[i];
      if constexpr (Periodic)
        if (deforming) dv += box.flow_velocity(l);  // as in accumulate()
      if (!contact_kinematics(l, p.radius[i], p.radius[j], dv, p.spin[i], p.spin[j], p.mass[i], p.mass[j], 0.0, c)) {
        out.touching[k] = 0;
        out.force_on_j[k] = out.torque_i[k] = out.torque_j[k] = Vec3{};
        out.overlap[k] = out.normal_force[k] = out.normal_stiffness[k] = 0.0;
        continue;
      }
      const ContactProperties& props = table(p.material[i], p.material[j]);
      const ContactGeometry& g = c.geometry;
      const ElasticResponse el = Law::elastic(props, g.effective_radius, g.overlap);
      const double normal_force = contact_normal_force<Dashpot>(props, el, g);
      // The stored history is the tangential force of the last step, after the Coulomb cap.
      out.force_on_j[k] = normal_force * g.normal + list.shear_force[k];
      const Vec3 n_cross_f = cross(g.normal, out.force_on_j[k]);
      out.torque_i[k] = n_cross_f * (-c.lever_i);
      out.torque_j[k] = n_cross_f * (-c.lever_j);
      if (props.resists_rolling()) {  // the stored moments plus the dashpots at the current spins
        const Vec3 moment = stored_rolling_torque(props, g.normal, g.effective_radius, list.rolling_history[k],
                                                  p.spin[j] - p.spin[i],
                                                  el.tangential_stiffness, normal_force,
                                                  [&](RollingKinematics& rk) {
                                                    pair_rolling_inertias(p.inertia[i], p.mass[i], p.radius[i],
                                                                          p.inertia[j], p.mass[j], p.radius[j], rk);
                                                  });
        out.torque_i[k] -= moment;
        out.torque_j[k] += moment;
      }
      out.overlap[k] = g.overlap;
      out.normal_force[k] = normal_force;
      out.normal_stiffness[k] = el.normal_stiffness;
      out.touching[k] = 1;
    }
  });
}

bool has_dashpot(const ContactPropertyTable& table) {
  for (const auto& c : table.pair)
    if (c.damping_beta != 0.0) return true;
  return false;
}

// Calls f.template operator()<Law, Dashpot, Periodic>() for the run-time choices.
template <class F>
void dispatch(ContactLaw law, bool dashpot, bool periodic, F&& f) {
  auto by_law = [&]<bool D, bool P>() {
    if (law == ContactLaw::hertz_mindlin) f.template operator()<HertzMindlin, D, P>();
    else f.template operator()<LinearSpring, D, P>();
  };
  if (dashpot) periodic ? by_law.template operator()<true, true>() : by_law.template operator()<true, false>();
  else periodic ? by_law.template operator()<false, true>() : by_law.template operator()<false, false>();
}

// The contact properties of every listed pair when they are all the same, else null: a table
// whose entries are all equal, or all particles of one material (the lab's grains: the walls'
// material meets them only in wall contacts, which are not pairs).
const ContactProperties* uniform_properties(const Particles& particles, const ContactPropertyTable& table) {
  static const ContactProperties none{};
  if (table.pair.empty()) return &none;
  bool equal = true;
  for (const ContactProperties& c : table.pair)
    equal = equal && std::memcmp(&c, &table.pair.front(), sizeof(ContactProperties)) == 0;
  if (equal || particles.size() == 0) return &table.pair.front();
  const std::uint16_t first_material = particles.material[0];
  std::uint16_t differs = 0;  // an OR over all particles (no early exit: the loop vectorises)
  for (const std::uint16_t m : particles.material) differs |= static_cast<std::uint16_t>(m ^ first_material);
  return differs == 0 ? &table(first_material, first_material) : nullptr;
}


}  // namespace
}  // namespace grainlab

// The pair pass, one copy per SIMD level (contact/pair_forces-inl.hpp).
#define GRAINLAB_SIMD_KERNELS "contact/pair_forces-inl.hpp"
#include "util/foreach_simd_level.hpp"

namespace grainlab {

double accumulate_pair_forces(Particles& particles, const ContactPropertyTable& table, ContactLaw law, double shear_dt,
                              NeighborList& list, CrossPairForces& cross_forces, int threads,
                              PairStressSums* stress_sums) {
  cross_forces.resize(list.cross_pair_count());
  const ContactProperties* uniform = uniform_properties(particles, table);
  // The touching pairs picked out first while few listed pairs touch; otherwise every pair
  // through the contact law, with a recount now and then (the same bits either way).
  const bool select = cross_forces.touching_share < CrossPairForces::kSelectBelowShare ||
                      cross_forces.steps_since_count >= CrossPairForces::kRecountEvery;
  const bool dashpot = has_dashpot(table), periodic = list.periodic_box.has_value();
  const bool rolling = table.resists_rolling();
  auto pass = [&]() -> double {
    GRAINLAB_SIMD_DISPATCH(accumulate_pair_forces(particles, table, uniform, law, dashpot, periodic, rolling, shear_dt,
                                                  list, cross_forces, select, threads, stress_sums));
  };
  const double slip_work = pass();
  if (select) {
    std::uint64_t touching = 0;
    for (const std::uint32_t c : cross_forces.block_touching) touching += c;
    cross_forces.touching_share =
        list.pair_count() > 0 ? static_cast<double>(touching) / static_cast<double>(list.pair_count()) : 0.0;
    cross_forces.steps_since_count = 0;
  } else {
    ++cross_forces.steps_since_count;
  }
  return slip_work;
}

void evaluate_pair_contacts(const Particles& particles, const ContactPropertyTable& table, ContactLaw law,
                            const NeighborList& list, PairContactResults& out, int threads) {
  out.resize(list.pair_count());
  dispatch(law, has_dashpot(table), list.periodic_box.has_value(), [&]<class Law, bool D, bool P>() {
    evaluate<Law, D, P>(particles, table, list, out, threads);
  });
}

}  // namespace grainlab
