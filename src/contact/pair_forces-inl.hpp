// Kernel file (util/foreach_simd_level.hpp), one copy per SIMD level: the pair pass of
// contact/pair_forces.cpp (gather, resolve and accumulate a block's pairs, in list order).
#include "geometry/lanes-inl.hpp"
#include "contact/pair_batch-inl.hpp"
#include "contact/touching_pairs-inl.hpp"
#include "contact/pair_stress_terms-inl.hpp"


// How far ahead in the list the dense pass asks for its partners' data (software prefetch).
constexpr std::uint32_t kPrefetchDistance = 16;  // pairs

// Adds a resolved batch's pairs [0, count) to the block's sums in list order: -F and the torque
// on i to the first member i = first[m], F and the torque on j to the second member j =
// second[m], or to the cross-pair slot slot_of(m, true) when j lies in a later block (j >= hi).
// An open pair adds zeros. slot_of(m, crossing) is called for every pair, in list order.
template <class SlotOf>
[[gnu::always_inline]] inline void add_batch(const PairBatch& __restrict b, int count,
                                             const std::uint32_t* __restrict first,
                                             const std::uint32_t* __restrict second, std::size_t hi,
                                             Vec3* __restrict force, Vec3* __restrict torque,
                                             Vec3* __restrict deferred_force, Vec3* __restrict deferred_torque,
                                             SlotOf&& slot_of, double& slip_work) {
  int m = 0;
#if GRAINLAB_SIMD_LEVEL == 2
  for (; m + 8 <= count; m += 8) {
    __m256d f[8], tj[8];
    simd::transpose_to_records({_mm512_load_pd(b.force_x + m), _mm512_load_pd(b.force_y + m), _mm512_load_pd(b.force_z + m)}, f);
    simd::transpose_to_records(
        {_mm512_load_pd(b.torque_j_x + m), _mm512_load_pd(b.torque_j_y + m), _mm512_load_pd(b.torque_j_z + m)}, tj);
    for (int q = 0; q < 8; ++q) {
      const std::uint32_t i = first[m + q], j = second[m + q];
      const bool crossing = j >= hi;
      const std::uint32_t slot = slot_of(m + q, crossing);
      // The first member's record is updated by consecutive pairs of its row: scalar, whose
      // stores forward to the next pair's loads (a masked vector store does not).
      force[i] -= Vec3{b.force_x[m + q], b.force_y[m + q], b.force_z[m + q]};
      torque[i] += Vec3{b.torque_i_x[m + q], b.torque_i_y[m + q], b.torque_i_z[m + q]};
      simd::add_to_record(crossing ? deferred_force[slot] : force[j], f[q]);
      simd::add_to_record(crossing ? deferred_torque[slot] : torque[j], tj[q]);
      slip_work += b.slip_work[m + q];
    }
  }
#endif
  for (; m < count; ++m) {
    const std::uint32_t i = first[m], j = second[m];
    const bool crossing = j >= hi;
    const std::uint32_t slot = slot_of(m, crossing);
    const Vec3 f{b.force_x[m], b.force_y[m], b.force_z[m]};
    force[i] -= f;
    torque[i] += Vec3{b.torque_i_x[m], b.torque_i_y[m], b.torque_i_z[m]};
    (crossing ? deferred_force[slot] : force[j]) += f;
    (crossing ? deferred_torque[slot] : torque[j]) += Vec3{b.torque_j_x[m], b.torque_j_y[m], b.torque_j_z[m]};
    slip_work += b.slip_work[m];
  }
}

template <class Law, bool Dashpot, bool Periodic, bool Uniform, bool Rolling>
double accumulate(Particles& particles, const ContactPropertyTable& table, const ContactProperties& uniform, double dt,
                  NeighborList& list, CrossPairForces& deferred, bool select_touching_pairs, int threads,
                  PairStressSums* stress_sums) {
  const std::size_t n = particles.size();
  const ParticleView p(particles);
  Vec3* __restrict force = particles.force.data();
  Vec3* __restrict torque = particles.torque.data();
  const std::uint32_t* __restrict row_start = list.row_start.data();
  const std::uint32_t* __restrict partner = list.partner.data();
  const std::uint32_t* __restrict pair_first = list.first.data();
  Vec3* __restrict shear = list.shear_force.data();
  RollingHistory* __restrict rolling = list.rolling_history.data();
  Vec3* __restrict deferred_force = deferred.force_on_j.data();
  Vec3* __restrict deferred_torque = deferred.torque_j.data();
  const PeriodicBox box = list.periodic_box.value_or(PeriodicBox{});
  const bool deforming = box.deforming();
  const std::size_t block = list.block_size;
  const int team = team_size(threads);
  const bool in_parallel = list.block_count() > 1 && n >= kParallelThreshold && team > 1;
  // The stress sums, when asked for. The blocks that one thread runs in order from the first
  // (all of them on one thread) add their pairs to the running sum, which is then the list-order
  // sum so far (a local copy, kept in registers, per block); the others store their terms, which
  // the second thread adds in list order once every block is done.
  if (stress_sums) *stress_sums = PairStressSums{};
  if (stress_sums && in_parallel) {
    deferred.stress_terms.resize(list.pair_count());
    deferred.block_stress_terms.assign(list.block_count(), 0);
  }
  PairStressTerm* __restrict stress_terms = deferred.stress_terms.data();
  std::uint32_t* __restrict block_stress_terms = deferred.block_stress_terms.data();
  const bool store_terms = stress_sums && in_parallel;  // where a block is not summed in order

  const std::uint32_t* __restrict block_first_cross = list.block_first_cross.data();
  const ContactPropertyTable* properties = &table;
  const Vec3* __restrict applied = particles.applied_force.data();
  // The slip work of each block, summed in list order; the blocks' sums added in block order.
  deferred.block_slip_work.assign(list.block_count(), 0.0);
  deferred.block_touching.assign(list.block_count(), 0);
  double* __restrict block_slip_work = deferred.block_slip_work.data();
  // A block's particles [lo, hi), its first cross-pair slot and the end of its pairs. Its sums
  // start at the applied load (zero in the lab: then exactly the contacts' sum), its cross-pair
  // slots at zero. The lambdas capture everything by value: the pointers then stay in registers
  // (a capture by reference is reloaded from the closure after every store).
  struct BlockStart {
    std::size_t lo, hi;
    std::uint32_t slot, k_end;
  };
  auto start_block = [=](std::size_t blk) {
    const std::size_t lo = blk * block, hi = std::min(n, lo + block);
    std::copy(applied + lo, applied + hi, force + lo);
    std::fill(torque + lo, torque + hi, Vec3{});
    std::fill(deferred_force + block_first_cross[blk], deferred_force + block_first_cross[blk + 1], Vec3{});
    std::fill(deferred_torque + block_first_cross[blk], deferred_torque + block_first_cross[blk + 1], Vec3{});
    return BlockStart{lo, hi, block_first_cross[blk], row_start[hi]};
  };
  // `sums`: the running stress sums when the block is the next in order from the first, else null.
  auto block_pass = [=](std::size_t blk, PairBatch& b, PairStressSums* sums) {
    const auto [lo, hi, first_slot, k_end] = start_block(blk);
    std::uint32_t slot = first_slot;
    double slip_work = 0.0;
    PairStressSums stress = sums ? *sums : PairStressSums{};
    const bool store = store_terms && !sums;
    std::uint32_t stored = 0;
    for (std::uint32_t k0 = row_start[lo]; k0 < k_end; k0 += kBatch) {
      const int count = static_cast<int>(std::min<std::uint32_t>(kBatch, k_end - k0));
      // 1. Gather: each pair's indices and scalars, then its 3-vectors.
      const std::uint32_t* __restrict first = pair_first + k0;  // the batch's pairs (first[m], second[m])
      const std::uint32_t* __restrict second = partner + k0;
      {
        // The partners' data is an indexed access the hardware prefetcher cannot foresee: ask
        // for it a few pairs ahead. (The pointers are copied first: in the loop GCC would
        // reload them from the closure at every pair.)
        const Vec3* const position = p.position;
        const Vec3* const velocity = p.velocity;
        const Vec3* const spin = p.spin;
        const double* const radius = p.radius;
        const std::uint32_t last_ahead = k_end > kPrefetchDistance ? k_end - kPrefetchDistance : 0;  // pairs k < it
        for (std::uint32_t k = k0; k < std::min<std::uint32_t>(k0 + count, last_ahead); ++k) {
          const std::uint32_t ahead = partner[k + kPrefetchDistance];
          __builtin_prefetch(&position[ahead]);
          __builtin_prefetch(&velocity[ahead]);
          __builtin_prefetch(&spin[ahead]);
          __builtin_prefetch(&radius[ahead]);
        }
      }
      gather_scalars<Dashpot || Rolling>(p, first, second, b, count);
      if constexpr (!Uniform) gather_properties(p, *properties, first, second, b, count);
      gather_vectors<Periodic>(p, box, deforming, first, second, shear + k0, b, count);
      if constexpr (Rolling) gather_rolling(p, first, second, rolling + k0, b, count);
      // 2. Resolve (vectorised).
      resolve_batch<Law, Dashpot, Uniform, Rolling>(b, count, dt, uniform);
      // 3. Store the histories; accumulate in list order. A pair whose second member lies in a
      // later block goes to its own slot (the next one: they are numbered in list order).
      int m = 0;
#if GRAINLAB_SIMD_LEVEL >= 1
      for (; m + simd::kLanes <= count; m += simd::kLanes)
        simd::store_consecutive(simd::load(b.shear_x + m, b.shear_y + m, b.shear_z + m), shear + k0 + m);
#endif
      for (; m < count; ++m) shear[k0 + m] = {b.shear_x[m], b.shear_y[m], b.shear_z[m]};
      if constexpr (Rolling)
        for (m = 0; m < count; ++m) rolling[k0 + m] = rolling_lane(b, m);
      if (sums) add_stress_terms(b, count, stress);
      if (store) stored += store_stress_terms(b, count, stress_terms + row_start[lo] + stored);
      add_batch(b, count, first, second, hi, force, torque, deferred_force, deferred_torque,
                [&slot](int, bool crossing) { return crossing ? slot++ : slot; }, slip_work);
    }
    block_slip_work[blk] = slip_work;
    if (sums) *sums = stress;
    if (store) block_stress_terms[blk] = stored;
  };
  // The same sums over the touching pairs only (contact/touching_pairs.hpp), for a loose list.
  std::uint32_t* __restrict block_touching = deferred.block_touching.data();
  auto touching_block_pass = [=](std::size_t blk, PairBatch& b, PairStressSums* sums) {
    const auto [lo, hi, first_slot, k_end] = start_block(blk);
    std::uint32_t slot = first_slot;
    double slip_work = 0.0;
    std::uint32_t touching_count = 0;
    PairStressSums stress = sums ? *sums : PairStressSums{};
    const bool store = store_terms && !sums;
    std::uint32_t stored = 0;
    TouchingPairs<kBatch> t;
    Vec3 history[kBatch];
    RollingHistory rolling_in[Rolling ? kBatch : 1];
    for (std::uint32_t k = row_start[lo]; k < k_end; k += 8) {
      const int chunk = static_cast<int>(std::min<std::uint32_t>(8, k_end - k));
      slot = select_touching<Periodic>(p, box, pair_first, partner, k, chunk, static_cast<std::uint32_t>(hi), slot,
                                       shear, t);
      if (t.count <= kBatch - 8 && k + 8 < k_end) continue;  // room for another chunk
      const int count = t.count;
      touching_count += static_cast<std::uint32_t>(count);
      t.count = 0;
      for (int m = 0; m < count; ++m) history[m] = shear[t.pair[m]];
      gather_scalars<Dashpot || Rolling>(p, t.first, t.second, b, count);
      if constexpr (!Uniform) gather_properties(p, *properties, t.first, t.second, b, count);
      gather_vectors<Periodic>(p, box, deforming, t.first, t.second, history, b, count);
      if constexpr (Rolling) {
        for (int m = 0; m < count; ++m) rolling_in[m] = rolling[t.pair[m]];
        gather_rolling(p, t.first, t.second, rolling_in, b, count);
      }
      resolve_batch<Law, Dashpot, Uniform, Rolling>(b, count, dt, uniform);
      // As block_pass; a cross pair goes to the slot it was given.
      for (int m = 0; m < count; ++m) shear[t.pair[m]] = {b.shear_x[m], b.shear_y[m], b.shear_z[m]};
      if constexpr (Rolling)
        for (int m = 0; m < count; ++m) rolling[t.pair[m]] = rolling_lane(b, m);
      if (sums) add_stress_terms(b, count, stress);
      if (store) stored += store_stress_terms(b, count, stress_terms + row_start[lo] + stored);
      add_batch(b, count, t.first, t.second, hi, force, torque, deferred_force, deferred_torque,
                [&t](int m, bool) { return t.slot[m]; }, slip_work);
    }
    block_slip_work[blk] = slip_work;
    if (sums) *sums = stress;
    if (store) block_stress_terms[blk] = stored;
    block_touching[blk] = touching_count;
  };
  const std::size_t blocks = list.block_count();
  // In parallel, two threads share the blocks of their two contiguous ranges (those of the
  // particle loops, util/parallel.hpp) and meet in the middle: the first takes blocks upwards
  // from the start, the second downwards from the end, each claim counted on the pair's
  // counter. Each thread keeps to nearly the same blocks every step (their particles stay in
  // its cache), and the boundary moves to where the two meet. A fixed split left one waiting:
  // a block's pairs reach only to later blocks, so the lower thread reads its partner's
  // particles and is the slower (docs/performance.md, round nine). Which thread sums a block
  // never changes the results. The first thread's blocks run in order from the first: it keeps
  // the running stress sums over them, and `in_order` counts them.
  struct alignas(64) ClaimCounter {
    std::atomic<std::size_t> claimed{0};
  };
  std::size_t in_order = 0;  // the first thread's blocks (shared: the second thread reads it)
  auto run_blocks = [&](auto&& pass) {
    if (in_parallel) {
      std::vector<ClaimCounter> counters(static_cast<std::size_t>(team + 1) / 2);
#pragma omp parallel num_threads(team)
      {
        PairBatch batch;
        const int thread = omp_get_thread_num(), threads_here = omp_get_num_threads();
        const int first_of_two = thread & ~1;
        auto first_block_of = [&](int t) {  // thread t's range of the static split
          return blocks * static_cast<std::size_t>(t) / static_cast<std::size_t>(threads_here);
        };
        const std::size_t lo = first_block_of(first_of_two);
        const std::size_t hi = first_block_of(std::min(first_of_two + 2, threads_here));
        std::atomic<std::size_t>& claimed = counters[static_cast<std::size_t>(thread / 2)].claimed;
        const bool downwards = (thread & 1) != 0;
        PairStressSums* const running = thread == 0 ? stress_sums : nullptr;
        std::size_t mine = 0;
        for (; claimed.fetch_add(1, std::memory_order_relaxed) < hi - lo; ++mine)
          pass(downwards ? hi - 1 - mine : lo + mine, batch, running);
        if (thread == 0) in_order = mine;
        // The stored terms, once every block is done, by the second thread: at 2 threads these are
        // all its own blocks (its cache holds their terms); at 3 or more it adds the others' too.
        // (A team of one ran every block in order and stored nothing.)
        if (stress_sums && threads_here > 1) {
#pragma omp barrier
          if (thread == 1)
            for (std::size_t blk = in_order; blk < blocks; ++blk)
              add_stored_terms(stress_terms + row_start[blk * block], block_stress_terms[blk], *stress_sums);
        }
      }
    } else {
      PairBatch batch;
      for (std::size_t blk = 0; blk < blocks; ++blk) pass(blk, batch, stress_sums);
    }
  };
  if (select_touching_pairs) run_blocks(touching_block_pass);
  else run_blocks(block_pass);

  // Cross pairs last, in ascending first member, to the particles that have them.
  const std::uint32_t* __restrict cross_start = list.cross_start.data();
  const std::uint32_t* __restrict cross_slot = list.cross_slot.data();
  const std::uint32_t* __restrict cross_receiver = list.cross_receiver.data();
  for_each_index(list.cross_receiver.size(), threads, [=](std::size_t r) {
    const std::uint32_t q = cross_receiver[r];
    Vec3 f = force[q], t = torque[q];
    for (std::uint32_t c = cross_start[q]; c < cross_start[q + 1]; ++c) {
      f += deferred_force[cross_slot[c]];
      t += deferred_torque[cross_slot[c]];
    }
    force[q] = f;
    torque[q] = t;
  });
  double slip_work = 0.0;
  for (std::size_t blk = 0; blk < blocks; ++blk) slip_work += block_slip_work[blk];
  if (stress_sums) stress_sums->filled = true;  // every block's pairs are in them
  return slip_work;
}


// The pair pass for the run-time choices of contact law, dashpot, cell, materials and moment
// law; returns the caps' dissipation.
inline double accumulate_pair_forces(Particles& particles, const ContactPropertyTable& table,
                                     const ContactProperties* uniform, ContactLaw law, bool dashpot, bool periodic,
                                     bool rolling, double shear_dt, NeighborList& list, CrossPairForces& cross_forces,
                                     bool select, int threads, PairStressSums* stress_sums) {
  double slip_work = 0.0;
  dispatch(law, dashpot, periodic, [&]<class Law, bool D, bool P>() {
    auto run = [&]<bool R>() {
      if (uniform)
        slip_work = accumulate<Law, D, P, true, R>(particles, table, *uniform, shear_dt, list, cross_forces, select,
                                                   threads, stress_sums);
      else
        slip_work = accumulate<Law, D, P, false, R>(particles, table, table.pair.front(), shear_dt, list,
                                                    cross_forces, select, threads, stress_sums);
    };
    if (rolling) run.template operator()<true>();
    else run.template operator()<false>();
  });
  return slip_work;
}
