// Kernel file (util/foreach_simd_level.hpp), one copy per SIMD level: the gathers that fill a
// pair batch (contact/pair_batch.hpp) from the particle arrays, and the vectorised resolution
// of its contacts by the one contact kernel. Included by contact/pair_forces-inl.hpp.

using namespace ::grainlab::pair_batch;  // the batch, its geometry and ParticleView

template <class Law, bool Dashpot, bool Uniform, bool Rolling>
void resolve_batch(PairBatch& __restrict b, int count, double dt, const ContactProperties& uniform) {
  for (int m = 0; m < count; ++m) {
    PairKinematics c;
    const Vec3 wi{b.wi_x[m], b.wi_y[m], b.wi_z[m]}, wj{b.wj_x[m], b.wj_y[m], b.wj_z[m]};
    const bool touching = contact_kinematics(
        {b.branch_x[m], b.branch_y[m], b.branch_z[m]}, b.ri[m], b.rj[m], {b.dv_x[m], b.dv_y[m], b.dv_z[m]}, wi, wj,
        Dashpot ? b.mi[m] : 1.0, Dashpot ? b.mj[m] : 1.0, dt, c);
    ContactProperties props = uniform;
    if constexpr (!Uniform) props = b.properties.get(m, uniform);
    Vec3 shear{b.shear_x[m], b.shear_y[m], b.shear_z[m]};
    const ContactResult r = resolve_contact<Law, Dashpot>(props, c.geometry, shear, dt);
    // Torques: tau_i = r_i x F_i = -lever_i n x F_j ; tau_j = r_j x F_j = -lever_j n x F_j.
    const Vec3 n_cross_f = cross(c.geometry.normal, r.force_on_j);
    Vec3 torque_i = n_cross_f * (-c.lever_i), torque_j = n_cross_f * (-c.lever_j);
    double slip_work = r.slip_work;
    if constexpr (Rolling) {
      // The moment law: a couple, +M on j and -M on i; rolling radius R* (PFC's R̄).
      RollingHistory history{{b.roll_x[m], b.roll_y[m], b.roll_z[m]}, b.twist[m]};
      RollingKinematics k;
      k.relative_spin = wj - wi;
      k.rolling_radius = c.geometry.effective_radius;
      pair_rolling_inertias(b.inertia_i[m], b.mi[m], b.ri[m], b.inertia_j[m], b.mj[m], b.rj[m], k);
      const RollingResult moment = resolve_rolling(props, c.geometry.normal, c.geometry.twist_angle, k, r.normal_force,
                                                   r.tangential_stiffness, history, dt);
      torque_i -= moment.torque_on_j;
      torque_j += moment.torque_on_j;
      slip_work += moment.plastic_work;
      store_lane(b.roll_x, b.roll_y, b.roll_z, m, touching ? history.rolling_moment : Vec3{});
      b.twist[m] = touching ? history.twisting_moment : 0.0;
    }
    // Open contact: no force, and its tangential history is dropped (YADE requestErase; LAMMPS touch = 0).
    store_lane(b.shear_x, b.shear_y, b.shear_z, m, touching ? shear : Vec3{});
    store_lane(b.force_x, b.force_y, b.force_z, m, touching ? r.force_on_j : Vec3{});
    store_lane(b.torque_i_x, b.torque_i_y, b.torque_i_z, m, touching ? torque_i : Vec3{});
    store_lane(b.torque_j_x, b.torque_j_y, b.torque_j_z, m, touching ? torque_j : Vec3{});
    b.slip_work[m] = touching ? slip_work : 0.0;
    b.normal_stiffness[m] = touching ? r.normal_stiffness : 0.0;
    b.touching[m] = touching ? 1.0 : 0.0;
  }
}

// The radii (and with a dashpot or the moment law the masses) of pairs [0, count) whose indices
// are gathered.
template <bool Masses>
inline void gather_scalars(const ParticleView& p, const std::uint32_t* __restrict first,
                           const std::uint32_t* __restrict second, PairBatch& __restrict b, int count) {
  for (int m = 0; m < count; ++m) {
    b.ri[m] = p.radius[first[m]], b.rj[m] = p.radius[second[m]];
    if constexpr (Masses) b.mi[m] = p.mass[first[m]], b.mj[m] = p.mass[second[m]];
  }
}

// The moment law's inputs of pairs [0, count): the moments' history `rolling[0, count)` and the
// moments of inertia; and back, the updated history.
inline void gather_rolling(const ParticleView& p, const std::uint32_t* __restrict first,
                           const std::uint32_t* __restrict second, const RollingHistory* __restrict rolling,
                           PairBatch& __restrict b, int count) {
  for (int m = 0; m < count; ++m) {
    b.roll_x[m] = rolling[m].rolling_moment.x, b.roll_y[m] = rolling[m].rolling_moment.y;
    b.roll_z[m] = rolling[m].rolling_moment.z, b.twist[m] = rolling[m].twisting_moment;
    b.inertia_i[m] = p.inertia[first[m]], b.inertia_j[m] = p.inertia[second[m]];
  }
}

inline RollingHistory rolling_lane(const PairBatch& b, int m) {
  return {{b.roll_x[m], b.roll_y[m], b.roll_z[m]}, b.twist[m]};
}

// The contact properties of pairs [0, count) of a batch whose indices are gathered (more than
// one material).
inline void gather_properties(const ParticleView& p, const ContactPropertyTable& table,
                              const std::uint32_t* __restrict first, const std::uint32_t* __restrict second,
                              PairBatch& __restrict b, int count) {
  for (int m = 0; m < count; ++m) b.properties.set(m, table(p.material[first[m]], p.material[second[m]]));
}

// The 3-vectors of pairs [0, count) of a batch whose indices and scalars are gathered: the
// branch vectors (minimum image), the velocity differences (plus the cell's flow), both spins,
// and the tangential histories `shear[0, count)`. Eight pairs at a time by record transposes
// at the AVX-512 level, four at the AVX2 level (geometry/vec3x8-inl.hpp, vec3x4-inl.hpp; the
// same operations lane by lane, so the same values), the rest one by one.
template <bool Periodic>
inline void gather_vectors(const ParticleView& p, const PeriodicBox& box, bool deforming,
                           const std::uint32_t* __restrict first, const std::uint32_t* __restrict second,
                           const Vec3* __restrict shear, PairBatch& __restrict b, int count) {
  int m = 0;
#if GRAINLAB_SIMD_LEVEL >= 1
  for (; m + simd::kLanes <= count; m += simd::kLanes) {
    simd::Components l = simd::difference(simd::load_transpose(p.position, second + m), simd::load_transpose(p.position, first + m));
    if constexpr (Periodic) l = simd::minimum_image(box, l);
    simd::store(l, b.branch_x + m, b.branch_y + m, b.branch_z + m);
    simd::Components dv = simd::difference(simd::load_transpose(p.velocity, second + m), simd::load_transpose(p.velocity, first + m));
    if constexpr (Periodic)
      if (deforming)  // + L l, PeriodicBox::flow_velocity
        dv = {simd::add(dv.x, simd::mul(simd::broadcast(box.velocity_gradient.x), l.x)),
              simd::add(dv.y, simd::mul(simd::broadcast(box.velocity_gradient.y), l.y)),
              simd::add(dv.z, simd::mul(simd::broadcast(box.velocity_gradient.z), l.z))};
    simd::store(dv, b.dv_x + m, b.dv_y + m, b.dv_z + m);
    simd::store(simd::load_transpose(p.spin, first + m), b.wi_x + m, b.wi_y + m, b.wi_z + m);
    simd::store(simd::load_transpose(p.spin, second + m), b.wj_x + m, b.wj_y + m, b.wj_z + m);
    simd::store(simd::load_consecutive(shear + m), b.shear_x + m, b.shear_y + m, b.shear_z + m);
  }
#endif
  for (; m < count; ++m) {
    const std::uint32_t i = first[m], j = second[m];
    const Vec3 l = branch_vector<Periodic>(p, i, j, box);
    b.branch_x[m] = l.x, b.branch_y[m] = l.y, b.branch_z[m] = l.z;
    Vec3 dv = p.velocity[j] - p.velocity[i];
    // Velocities are relative to the cell's homogeneous flow: add the flow's L l
    // (docs/physics.md §13.1). A fixed cell skips it (results as without the term).
    if constexpr (Periodic)
      if (deforming) dv += box.flow_velocity(l);
    b.dv_x[m] = dv.x, b.dv_y[m] = dv.y, b.dv_z[m] = dv.z;
    const Vec3 wi = p.spin[i], wj = p.spin[j];
    b.wi_x[m] = wi.x, b.wi_y[m] = wi.y, b.wi_z[m] = wi.z;
    b.wj_x[m] = wj.x, b.wj_y[m] = wj.y, b.wj_z[m] = wj.z;
    const Vec3 s = shear[m];
    b.shear_x[m] = s.x, b.shear_y[m] = s.y, b.shear_z[m] = s.z;
  }
}

