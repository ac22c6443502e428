#include "lab/triaxial/triaxial_wing.hpp"

#include <algorithm>
#include <cmath>
#include <fmt/format.h>

#include "lab/triaxial/cell_drive.hpp"
#include "measure/anisotropy.hpp"

namespace grainlab {

namespace {

constexpr double kPa = 1e3;

constexpr const char* kSeriesHeader =
             "time_s,step,stage,stage_index,axial_strain,radial_strain,volumetric_strain,stage_axial_strain,"
             "void_ratio,void_ratio_interior,height_m,radius_m,"
             "sxx_contacts_kPa,syy_contacts_kPa,szz_contacts_kPa,sxy_contacts_kPa,sxz_contacts_kPa,syz_contacts_kPa,"
             "p_contacts_kPa,q_contacts_kPa,eta_contacts,p_all_contacts_kPa,q_all_contacts_kPa,"
             "sigma_axial_top_kPa,sigma_axial_bottom_kPa,sigma_radial_kPa,p_walls_kPa,q_walls_kPa,eta_walls,"
             "unbalanced_force_ratio,kinetic_energy_J,time_step_s,inertial_number,coordination,"
             "particle_contacts,wall_contacts,coordination_mechanical,fabric_deviatoric,a_c,a_c_invariant,a_n,a_t,"
             "w2_particle_scale_J,w2_normalized,w2_negative_fraction,w2_contact_term_J,w2_particle_term_J,"
             "w2_wall_term_J,d2W_macro_Pa,dq_dp,w2_window_steps,p_interior_kPa,q_interior_kPa,eta_interior";

// Micromechanics of one series row; the second-order work is that of the window ending here.
struct MicroRow {
  Coordination coordination;
  Anisotropy anisotropy;
  SecondOrderWork work;
  double macro_work = NAN;  // d2W = dsigma : deps, Pa (contact stress, wall strains)
  double dq_dp = NAN;       // dq/dp' over the window (contact stresses)
  std::uint64_t window_steps = 0;
};

}  // namespace

StatePoint TriaxialWing::state_point(const TriaxialMeasures& m) const {
  StatePoint o;
  o.found = true;
  o.time = sim.time, o.step = sim.step, o.p = m.contacts.mean, o.q = m.contacts.deviator;
  o.eta = m.contacts.mean != 0 ? m.contacts.deviator / m.contacts.mean : 0.0;
  o.void_ratio = m.void_ratio_chamber, o.coordination = m.coordination;
  o.axial_strain = 1.0 - m.height / lab.reference_height;
  return o;
}

void TriaxialWing::begin_stage(const StageSpec& stage, StageState& state) {
  const TriaxialCell& cell = lab.cell;
  state.start_height = cell.height(sim);
  state.start_volume = cell.volume(sim);
  state.references = stage_references(stage, cell.axial_stress(sim), cell.radial_stress(sim));
  state.start = state_point(measure());
}

void TriaxialWing::drive(const StageSpec& stage, StageState& state, const StageControl& control) {
  const TriaxialCell& cell = lab.cell;
  BoundaryReading now;
  now.axial_stress = cell.axial_stress(sim), now.lateral_stress = cell.radial_stress(sim);
  now.stage_axial_strain = 1.0 - cell.height(sim) / state.start_height;
  now.stage_volumetric_strain = 1.0 - cell.volume(sim) / state.start_volume;
  now.stage_time = sim.time - state.start_time, now.time = sim.time, now.step = sim.step;
  const AxisymmetricDrive d = stage_drive(stage, state.references, state.cycle, now);
  apply_drive(sim, cell, d.axial, d.lateral, control.servo, state.start_volume);
}

StageSample TriaxialWing::sample(const StageSpec&, const StageState& state, const StageControl& control) {
  const TriaxialCell& cell = lab.cell;
  const double sa = cell.axial_stress(sim), sr = cell.radial_stress(sim);
  StageSample s;
  s.mean_stress = (sa + 2 * sr) / 3;
  s.deviator_stress = sa - sr;
  s.stage_axial_strain = 1.0 - cell.height(sim) / state.start_height;
  s.stage_time = sim.time - state.start_time;
  s.stage_steps = sim.step - state.start_step;
  // Equilibrium: each platen and the cylinder within the tolerance of the isotropic target.
  const double target = state.references.mean_target, tol = control.stress_tolerance;
  s.stress_on_target = std::abs(cell.axial_stress_top(sim) / target - 1) < tol &&
                       std::abs(cell.axial_stress_bottom(sim) / target - 1) < tol && std::abs(sr / target - 1) < tol;
  return s;
}

std::string TriaxialWing::series_header() const { return kSeriesHeader; }

SeriesRecord TriaxialWing::series_row(const StageSpec* stage, std::size_t stage_index, StageState* state,
                                      const WorkWindow& window) {
  SeriesRecord record;
  const TriaxialMeasures m = measure();
  double stage_axial_strain = 0.0, inertial_number = 0.0;
  if (stage) {
    stage_axial_strain = 1.0 - lab.cell.height(sim) / state->start_height;
    const double strain_rate =
        std::abs(stage_axial_strain - state->last_strain) / std::max(sim.time - state->last_time, 1e-300);
    const double rate = std::max(strain_rate, std::max(stage->axial_strain_rate, stage->radial_expansion_rate));
    // Inertial number I = eps_dot d sqrt(rho/p') (MiDi 2004, the paper), scaled density.
    const double density = spec_.grain.density * lab.density_scaling;
    inertial_number = m.walls.mean > 0 ? rate * lab.mean_diameter * std::sqrt(density / m.walls.mean) : 0.0;
    state->last_strain = stage_axial_strain, state->last_time = sim.time;
  }
  MicroRow micro;
  micro.coordination = measure_coordination(sim);
  micro.anisotropy = measure_anisotropy(sim, m.stress_contacts);
  if (window.valid) {
    micro.work = window.work;
    micro.window_steps = window.steps;
    // d2W = dsigma : deps with principal strains from the walls (compression +):
    // eps_a = -dH/H, eps_r = -dR/R (docs/physics.md §5.2).
    const double de_a = -(m.height - last_row_.height) / lab.reference_height;
    const double de_r = -(m.radius - last_row_.radius) / lab.reference_radius;
    const Eigen::Matrix3d ds = m.stress_contacts - last_row_.stress_contacts;
    micro.macro_work = ds(0, 0) * de_r + ds(1, 1) * de_r + ds(2, 2) * de_a;
    const double dp = m.contacts.mean - last_row_.contacts.mean;
    micro.dq_dp = dp != 0 ? (m.contacts.deviator - last_row_.contacts.deviator) / dp : NAN;
  }
  last_row_ = m;
  record.point = state_point(m);
  record.inertial_number = inertial_number;
  record.boundary_mean_stress = m.walls.mean, record.boundary_deviator_stress = m.walls.deviator;
  record.stage_axial_strain = stage_axial_strain;
  const double ea = 1.0 - m.height / lab.reference_height;   // (H0 - H)/H0, compression +
  const double er = 1.0 - m.radius / lab.reference_radius;   // (R0 - R)/R0
  const double ev = 1.0 - (m.height * m.radius * m.radius) /
                              (lab.reference_height * lab.reference_radius * lab.reference_radius);
  const auto& s = m.stress_contacts;
  auto eta = [](const StressInvariants& i) { return i.mean != 0 ? i.deviator / i.mean : 0.0; };
  record.csv = fmt::format(
      "{:.9e},{},{},{},{:.9e},{:.9e},{:.9e},{:.9e},{:.6f},{:.6f},{:.9e},{:.9e},"
      "{:.6f},{:.6f},{:.6f},{:.6f},{:.6f},{:.6f},{:.6f},{:.6f},{:.6f},{:.6f},{:.6f},"
      "{:.6f},{:.6f},{:.6f},{:.6f},{:.6f},{:.6f},{:.6e},{:.6e},{:.6e},{:.6e},{:.5f},{},{}",
      sim.time, sim.step, stage ? stage->name : std::string("start"), stage_index, ea, er, ev, stage_axial_strain, m.void_ratio_chamber,
      m.void_ratio_interior, m.height, m.radius, s(0, 0) / kPa, s(1, 1) / kPa, s(2, 2) / kPa, s(0, 1) / kPa,
      s(0, 2) / kPa, s(1, 2) / kPa, m.contacts.mean / kPa, m.contacts.deviator / kPa, eta(m.contacts),
      m.all_contacts.mean / kPa, m.all_contacts.deviator / kPa, m.axial_stress_top / kPa,
      m.axial_stress_bottom / kPa, m.walls.radial / kPa, m.walls.mean / kPa, m.walls.deviator / kPa, eta(m.walls),
      m.unbalanced_force_ratio, m.kinetic_energy, sim.settings.time_step, inertial_number, m.coordination,
      m.particle_contacts, m.wall_contacts) +
           fmt::format(",{:.5f},{:.6f},{:.6f},{:.6f},{:.6f},{:.6f},{:.6e},{:.6e},{:.6f},{:.6e},{:.6e},{:.6e},{:.6e},{:.6e},{}",
                       micro.coordination.z_mechanical, micro.anisotropy.fabric_deviatoric,
                       micro.anisotropy.a_c_paper, micro.anisotropy.a_c, micro.anisotropy.a_n, micro.anisotropy.a_t,
                       micro.work.particle_scale, micro.work.normalized, micro.work.negative_fraction,
                       micro.work.contact_term, micro.work.particle_term, micro.work.wall_term, micro.macro_work,
                       micro.dq_dp, micro.window_steps) +
           fmt::format(",{:.6f},{:.6f},{:.6f}", m.interior.mean / kPa, m.interior.deviator / kPa, eta(m.interior));
  return record;
}

nlohmann::json TriaxialWing::stage_end_summary() {
  const TriaxialMeasures m = measure();
  return nlohmann::json{{"p_walls_kPa", m.walls.mean / kPa},
      {"q_walls_kPa", m.walls.deviator / kPa},
      {"p_contacts_kPa", m.contacts.mean / kPa},
      {"q_contacts_kPa", m.contacts.deviator / kPa},
      {"eta_contacts", m.contacts.mean > 0 ? m.contacts.deviator / m.contacts.mean : 0.0},
      {"void_ratio", m.void_ratio_chamber},
      {"void_ratio_interior", m.void_ratio_interior},
      {"axial_strain", 1 - m.height / lab.reference_height},
      {"coordination", m.coordination},
      {"unbalanced_force_ratio", m.unbalanced_force_ratio},
      {"p_interior_kPa", m.interior.mean / kPa},
      {"q_interior_kPa", m.interior.deviator / kPa}};
}

std::string TriaxialWing::describe_state() {
  const TriaxialMeasures m = measure();
  return fmt::format("p' = {:.1f} kPa, q = {:.1f} kPa, e = {:.4f}", m.walls.mean / kPa, m.walls.deviator / kPa,
                     m.void_ratio_chamber);
}

nlohmann::json TriaxialWing::manifest_fields() {
  return {{"kind", "triaxial protocol"},
          {"density_scaling", lab.density_scaling},
          {"seed", spec_.specimen ? nlohmann::json(spec_.specimen->seed) : nlohmann::json()}};
}

constexpr std::uint32_t kLabStateVersion = 1;

void TriaxialWing::write_lab_state(BinaryWriter& w) const {
  w.pod<std::uint32_t>(kLabStateVersion);
  w.pod<std::uint64_t>(lab.cell.bottom); w.pod<std::uint64_t>(lab.cell.top); w.pod<std::uint64_t>(lab.cell.lateral);
  w.pod(lab.reference_height); w.pod(lab.reference_radius); w.pod(lab.mean_diameter); w.pod(lab.max_diameter);
  w.pod(lab.density_scaling); w.pod(lab.grain_friction); w.pod(lab.random_state);
}

void TriaxialWing::read_lab_state(BinaryReader& r) {
  if (r.pod<std::uint32_t>() != kLabStateVersion)
    throw std::runtime_error("state: not a cylinder state (unsupported triaxial block version; a periodic-cell state "
                             "needs boundary = \"periodic\")");
  LabState s;
  s.cell.bottom = r.pod<std::uint64_t>(); s.cell.top = r.pod<std::uint64_t>(); s.cell.lateral = r.pod<std::uint64_t>();
  s.reference_height = r.pod<double>(); s.reference_radius = r.pod<double>();
  s.mean_diameter = r.pod<double>(); s.max_diameter = r.pod<double>();
  s.density_scaling = r.pod<double>(); s.grain_friction = r.pod<double>(); s.random_state = r.pod<std::uint64_t>();
  if (std::max({s.cell.bottom, s.cell.top, s.cell.lateral}) >= sim.walls.size())
    throw std::runtime_error("state: the triaxial cell's walls are not in the model");
  lab = s;
}

void TriaxialWing::write_series_state(BinaryWriter& w) const {
  w.pod(last_row_.height); w.pod(last_row_.radius);
  for (int i = 0; i < 9; ++i) w.pod(last_row_.stress_contacts.data()[i]);
  w.pod(last_row_.contacts.mean); w.pod(last_row_.contacts.deviator);
}

void TriaxialWing::read_series_state(BinaryReader& r) {
  last_row_ = TriaxialMeasures{};
  last_row_.height = r.pod<double>(); last_row_.radius = r.pod<double>();
  for (int i = 0; i < 9; ++i) last_row_.stress_contacts.data()[i] = r.pod<double>();
  last_row_.contacts.mean = r.pod<double>(); last_row_.contacts.deviator = r.pod<double>();
}

}  // namespace grainlab
