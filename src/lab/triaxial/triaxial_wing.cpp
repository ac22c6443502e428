#include "lab/triaxial/triaxial_wing.hpp"

#include <algorithm>
#include <cmath>
#include <fmt/format.h>

#include "lab/triaxial/cell_drive.hpp"
#include "lab/series_columns.hpp"
#include "measure/anisotropy.hpp"

namespace grainlab {

namespace {

constexpr double kPa = 1e3;

// The cylinder's own columns (lab/series_columns.hpp holds the shared ones).
using F = ColumnFormat;
const SeriesColumn kRadialStrain{"radial_strain", "-", F::scientific9, "(R0 - R)/R0 of the lateral wall, compression +"};
const SeriesColumn kVoidRatioInterior{"void_ratio_interior", "-", F::fixed6,
                                      "void ratio of the interior, one d_max clear of every wall (physics §5.3)"};
const SeriesColumn kHeight{"height_m", "m", F::scientific9, "specimen height (between the platens)"};
const SeriesColumn kRadius{"radius_m", "m", F::scientific9, "specimen radius (the lateral wall's)"};
const SeriesColumn kPAllContacts{"p_all_contacts_kPa", "kPa", F::fixed6,
                                 "p' of the contact stress with the particle-wall contacts (physics §5.1)"};
const SeriesColumn kQAllContacts{"q_all_contacts_kPa", "kPa", F::fixed6, "q of the same"};
const SeriesColumn kSigmaTop{"sigma_axial_top_kPa", "kPa", F::fixed6, "top platen's force / area"};
const SeriesColumn kSigmaBottom{"sigma_axial_bottom_kPa", "kPa", F::fixed6, "bottom platen's force / area"};
const SeriesColumn kSigmaRadial{"sigma_radial_kPa", "kPa", F::fixed6, "lateral wall's force / area"};
const SeriesColumn kPWalls{"p_walls_kPa", "kPa", F::fixed6, "p' of the wall stresses (the control stress)"};
const SeriesColumn kQWalls{"q_walls_kPa", "kPa", F::fixed6, "q of the wall stresses"};
const SeriesColumn kEtaWalls{"eta_walls", "-", F::fixed6, "q/p' of the wall stresses"};
const SeriesColumn kWallContacts{"wall_contacts", "-", F::integer, "touching particle-wall contacts"};
const SeriesColumn kW2WallTerm{"w2_wall_term_J", "J", F::scientific6,
                               "sum df^(w->p) . dx_p, equal to W2^P by the identity of physics §6.2"};
const SeriesColumn kPInterior{"p_interior_kPa", "kPa", F::fixed6,
                              "p' of the particles with centres in the interior, over its volume (Bagi 1996)"};
const SeriesColumn kQInterior{"q_interior_kPa", "kPa", F::fixed6, "q of the same"};
const SeriesColumn kEtaInterior{"eta_interior", "-", F::fixed6, "q/p' of the same"};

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

const SeriesColumns& triaxial_series_columns() {
  namespace c = series;
  static const SeriesColumns columns = {
      &c::time, &c::step, &c::stage, &c::stage_index, &c::axial_strain, &kRadialStrain, &c::volumetric_strain,
      &c::stage_axial_strain, &c::void_ratio, &kVoidRatioInterior, &kHeight, &kRadius, &c::sxx, &c::syy, &c::szz,
      &c::sxy, &c::sxz, &c::syz, &c::p_contacts, &c::q_contacts, &c::eta_contacts, &kPAllContacts, &kQAllContacts,
      &kSigmaTop, &kSigmaBottom, &kSigmaRadial, &kPWalls, &kQWalls, &kEtaWalls, &c::unbalanced_force_ratio,
      &c::kinetic_energy, &c::time_step, &c::inertial_number, &c::coordination, &c::particle_contacts, &kWallContacts,
      &c::coordination_mechanical, &c::fabric_deviatoric, &c::a_c, &c::a_c_invariant, &c::a_n, &c::a_t,
      &c::w2_particle_scale, &c::w2_normalized, &c::w2_negative_fraction, &c::w2_contact_term, &c::w2_particle_term,
      &kW2WallTerm, &c::d2w_macro, &c::dq_dp, &c::w2_window_steps, &kPInterior, &kQInterior, &kEtaInterior};
  return columns;
}

std::string TriaxialWing::series_header() const { return series_header_of(triaxial_series_columns()); }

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
  namespace c = series;
  SeriesRowWriter w(triaxial_series_columns());
  w.put(c::time, sim.time).put(c::step, sim.step).put(c::stage, stage ? stage->name : std::string("start"));
  w.put(c::stage_index, std::uint64_t{stage_index}).put(c::axial_strain, ea).put(kRadialStrain, er);
  w.put(c::volumetric_strain, ev).put(c::stage_axial_strain, stage_axial_strain).put(c::void_ratio, m.void_ratio_chamber);
  w.put(kVoidRatioInterior, m.void_ratio_interior).put(kHeight, m.height).put(kRadius, m.radius);
  w.put(c::sxx, s(0, 0) / kPa).put(c::syy, s(1, 1) / kPa).put(c::szz, s(2, 2) / kPa).put(c::sxy, s(0, 1) / kPa);
  w.put(c::sxz, s(0, 2) / kPa).put(c::syz, s(1, 2) / kPa).put(c::p_contacts, m.contacts.mean / kPa);
  w.put(c::q_contacts, m.contacts.deviator / kPa).put(c::eta_contacts, eta(m.contacts));
  w.put(kPAllContacts, m.all_contacts.mean / kPa).put(kQAllContacts, m.all_contacts.deviator / kPa);
  w.put(kSigmaTop, m.axial_stress_top / kPa).put(kSigmaBottom, m.axial_stress_bottom / kPa);
  w.put(kSigmaRadial, m.walls.radial / kPa).put(kPWalls, m.walls.mean / kPa).put(kQWalls, m.walls.deviator / kPa);
  w.put(kEtaWalls, eta(m.walls)).put(c::unbalanced_force_ratio, m.unbalanced_force_ratio);
  w.put(c::kinetic_energy, m.kinetic_energy).put(c::time_step, sim.settings.time_step);
  w.put(c::inertial_number, inertial_number).put(c::coordination, m.coordination);
  w.put(c::particle_contacts, std::uint64_t{m.particle_contacts}).put(kWallContacts, std::uint64_t{m.wall_contacts});
  w.put(c::coordination_mechanical, micro.coordination.z_mechanical);
  w.put(c::fabric_deviatoric, micro.anisotropy.fabric_deviatoric).put(c::a_c, micro.anisotropy.a_c_paper);
  w.put(c::a_c_invariant, micro.anisotropy.a_c).put(c::a_n, micro.anisotropy.a_n).put(c::a_t, micro.anisotropy.a_t);
  w.put(c::w2_particle_scale, micro.work.particle_scale).put(c::w2_normalized, micro.work.normalized);
  w.put(c::w2_negative_fraction, micro.work.negative_fraction).put(c::w2_contact_term, micro.work.contact_term);
  w.put(c::w2_particle_term, micro.work.particle_term).put(kW2WallTerm, micro.work.wall_term);
  w.put(c::d2w_macro, micro.macro_work).put(c::dq_dp, micro.dq_dp).put(c::w2_window_steps, micro.window_steps);
  w.put(kPInterior, m.interior.mean / kPa).put(kQInterior, m.interior.deviator / kPa).put(kEtaInterior, eta(m.interior));
  record.csv = w.finish();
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
