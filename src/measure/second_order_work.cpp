#include "measure/second_order_work.hpp"

#include <algorithm>
#include <numeric>

#include "engine/contact_view.hpp"

namespace grainlab {

WorkSnapshot take_work_snapshot(const Simulation& sim) {
  WorkSnapshot s;
  const Particles& p = sim.particles;
  s.time = sim.time;
  s.step = sim.step;
  s.position.resize(p.size());
  s.resultant.resize(p.size());
  for (std::size_t i = 0; i < p.size(); ++i) {
    s.position[p.id[i]] = p.position[i];
    s.resultant[p.id[i]] = p.force[i];
  }
  struct Entry { std::uint64_t key; Vec3 force, branch; };
  std::vector<Entry> entries;
  const ContactView view(sim);
  view.for_each_pair([&](const PairContact& c) {
    const std::uint32_t i = c.i, j = c.j;
    const Vec3& l = c.branch;  // x_j - x_i
    const Vec3& on_j = c.force_on_j;
    if (p.id[i] < p.id[j])  // tail i: force on i = -F_j, l = x_j - x_i
      entries.push_back({(std::uint64_t(p.id[i]) << 32) | p.id[j], -on_j, l});
    else                    // tail j: force on j = F_j, l = x_i - x_j
      entries.push_back({(std::uint64_t(p.id[j]) << 32) | p.id[i], on_j, -l});
  });
  std::sort(entries.begin(), entries.end(), [](const Entry& a, const Entry& b) { return a.key < b.key; });
  for (const Entry& e : entries) {
    s.contact_key.push_back(e.key);
    s.contact_force.push_back(e.force);
    s.contact_branch.push_back(e.branch);
  }
  // Keys wall << 32 | id sort by wall first: one sort gives the per-wall id order.
  std::vector<std::pair<std::uint64_t, Vec3>> wc;
  view.for_each_wall_contact([&](const WallContact& c) {
    wc.push_back({(std::uint64_t(c.wall) << 32) | p.id[c.particle], c.force_on_particle});
  });
  std::sort(wc.begin(), wc.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
  for (const auto& [key, f] : wc) {
    s.wall_key.push_back(key);
    s.wall_force.push_back(f);
  }
  return s;
}

namespace {

// Visits the union of two sorted key lists: f(index_in_a or -1, index_in_b or -1).
template <class F>
void merge_keys(const std::vector<std::uint64_t>& a, const std::vector<std::uint64_t>& b, F&& f) {
  std::size_t i = 0, j = 0;
  while (i < a.size() || j < b.size()) {
    if (j == b.size() || (i < a.size() && a[i] < b[j])) f(static_cast<long>(i++), -1L);
    else if (i == a.size() || b[j] < a[i]) f(-1L, static_cast<long>(j++));
    else f(static_cast<long>(i++), static_cast<long>(j++));
  }
}

}  // namespace

SecondOrderWork second_order_work(const WorkSnapshot& s0, const WorkSnapshot& s1, const PeriodicBox* cell) {
  // Differences of positions: minimum image in a periodic cell (a displacement over a window and
  // the branch of a contact are far below half the cell; docs/physics.md §13.4).
  auto difference = [cell](const Vec3& a, const Vec3& b) { return cell ? cell->minimum_image(a - b) : a - b; };
  SecondOrderWork w;
  double scale = 0.0;
  std::size_t negative = 0;
  merge_keys(s0.contact_key, s1.contact_key, [&](long a, long b) {
    const std::uint32_t tail = static_cast<std::uint32_t>((a >= 0 ? s0.contact_key[a] : s1.contact_key[b]) >> 32);
    const std::uint32_t head = static_cast<std::uint32_t>((a >= 0 ? s0.contact_key[a] : s1.contact_key[b]) & 0xffffffffu);
    const Vec3 f0 = a >= 0 ? s0.contact_force[a] : Vec3{};
    const Vec3 f1 = b >= 0 ? s1.contact_force[b] : Vec3{};
    // Branch vectors at both ends from positions (also for a contact present at one end only).
    const Vec3 l0 = a >= 0 ? s0.contact_branch[a] : difference(s0.position[head], s0.position[tail]);
    const Vec3 l1 = b >= 0 ? s1.contact_branch[b] : difference(s1.position[head], s1.position[tail]);
    const Vec3 df = f1 - f0, dl = l1 - l0;
    const double work = dot(df, dl);
    w.contact_term += work;
    scale += norm(df) * norm(dl);
    if (work < 0) ++negative;
    ++w.paired_contacts;
  });
  for (std::size_t i = 0; i < s1.position.size() && i < s0.position.size(); ++i) {
    const Vec3 df = s1.resultant[i] - s0.resultant[i], dx = difference(s1.position[i], s0.position[i]);
    w.particle_term += dot(df, dx);
    scale += norm(df) * norm(dx);
  }
  merge_keys(s0.wall_key, s1.wall_key, [&](long a, long b) {
    const std::uint32_t id = static_cast<std::uint32_t>((a >= 0 ? s0.wall_key[a] : s1.wall_key[b]) & 0xffffffffu);
    const Vec3 df = (b >= 0 ? s1.wall_force[b] : Vec3{}) - (a >= 0 ? s0.wall_force[a] : Vec3{});
    w.wall_term += dot(df, difference(s1.position[id], s0.position[id]));
  });
  w.particle_scale = w.contact_term + w.particle_term;
  w.normalized = scale > 0 ? w.particle_scale / scale : 0.0;
  w.scale = scale;
  w.negative_fraction = w.paired_contacts ? static_cast<double>(negative) / w.paired_contacts : 0.0;
  return w;
}

}  // namespace grainlab
