#include "lab/periodic/cell_wing.hpp"

#include <algorithm>
#include <cmath>
#include <fmt/format.h>
#include <stdexcept>

#include "lab/periodic/cell_drive.hpp"
#include "measure/anisotropy.hpp"

namespace grainlab {

namespace {

constexpr double kPa = 1e3;

// The cell's own columns (lab/series_columns.hpp holds the shared ones).
using F = ColumnFormat;
const SeriesColumn kLateralStrainX{"lateral_strain_x", "-", F::scientific9, "1 - L_x/L_x0, compression +"};
const SeriesColumn kLateralStrainY{"lateral_strain_y", "-", F::scientific9, "1 - L_y/L_y0, compression +"};
const SeriesColumn kLengthX{"length_x_m", "m", F::scientific9, "cell edge L_x"};
const SeriesColumn kLengthY{"length_y_m", "m", F::scientific9, "cell edge L_y"};
const SeriesColumn kLengthZ{"length_z_m", "m", F::scientific9, "cell edge L_z (axial)"};
const SeriesColumn kGradientX{"velocity_gradient_x_per_s", "1/s", F::scientific6,
                              "the cell's velocity gradient L_xx (extension +; physics §13.1)"};
const SeriesColumn kGradientY{"velocity_gradient_y_per_s", "1/s", F::scientific6, "L_yy"};
const SeriesColumn kGradientZ{"velocity_gradient_z_per_s", "1/s", F::scientific6, "L_zz"};

double eta_of(const StressInvariants& i) { return i.mean != 0 ? i.deviator / i.mean : 0.0; }

}  // namespace

StatePoint PeriodicCellWing::state_point(const CellMeasures& m) const {
  StatePoint o;
  o.found = true;
  o.time = sim.time, o.step = sim.step, o.p = m.contacts.mean, o.q = m.contacts.deviator;
  o.eta = eta_of(m.contacts);
  o.void_ratio = m.void_ratio, o.coordination = m.coordination;
  o.axial_strain = 1.0 - m.length.z / lab.reference_length.z;
  return o;
}

void PeriodicCellWing::begin_stage(const StageSpec& stage, StageState& state) {
  const CellMeasures m = measure();
  state.start_height = m.length.z;
  state.start_volume = m.volume;
  state.references = stage_references(stage, m.contacts.axial, m.contacts.radial);
  state.start = state_point(m);
}

void PeriodicCellWing::drive(const StageSpec& stage, StageState& state, const StageControl& control) {
  // The servo reads the contact stress at every step: the pair pass sums it (the values the
  // contact view would give, engine/simulation.hpp).
  sim.keep_pair_stress_sums = true;
  const CellStress measured = measure_cell_stress(sim);
  BoundaryReading now;
  now.axial_stress = measured.stress(2, 2), now.lateral_stress = 0.5 * (measured.stress(0, 0) + measured.stress(1, 1));
  const Vec3 length = sim.settings.periodic->length();
  now.stage_axial_strain = 1.0 - length.z / state.start_height;
  now.stage_volumetric_strain = 1.0 - length.x * length.y * length.z / state.start_volume;
  now.stage_time = sim.time - state.start_time, now.time = sim.time, now.step = sim.step;
  const AxisymmetricDrive d = stage_drive(stage, state.references, state.cycle, now);
  apply_cell_drive(sim, d.axial, d.lateral, measured, control.servo, state.start_volume);
}

StageSample PeriodicCellWing::sample(const StageSpec&, const StageState& state, const StageControl& control) {
  const CellStress measured = measure_cell_stress(sim);
  const Eigen::Matrix3d& s = measured.stress;
  const double axial = s(2, 2), lateral = 0.5 * (s(0, 0) + s(1, 1));
  StageSample out;
  out.mean_stress = (axial + 2 * lateral) / 3;
  out.deviator_stress = axial - lateral;
  out.stage_axial_strain = 1.0 - sim.settings.periodic->length().z / state.start_height;
  out.stage_time = sim.time - state.start_time;
  out.stage_steps = sim.step - state.start_step;
  // Equilibrium: each axis within the tolerance of the isotropic target.
  const double target = state.references.mean_target, tol = control.stress_tolerance;
  out.stress_on_target = std::abs(s(0, 0) / target - 1) < tol && std::abs(s(1, 1) / target - 1) < tol &&
                         std::abs(s(2, 2) / target - 1) < tol;
  return out;
}

const SeriesColumns& cell_series_columns() {
  namespace c = series;
  static const SeriesColumns columns = {
      &c::time, &c::step, &c::stage, &c::stage_index, &c::axial_strain, &kLateralStrainX, &kLateralStrainY,
      &c::volumetric_strain, &c::stage_axial_strain, &c::void_ratio, &kLengthX, &kLengthY, &kLengthZ, &c::sxx, &c::syy,
      &c::szz, &c::sxy, &c::sxz, &c::syz, &c::p_contacts, &c::q_contacts, &c::eta_contacts, &kGradientX, &kGradientY,
      &kGradientZ, &c::unbalanced_force_ratio, &c::kinetic_energy, &c::time_step, &c::inertial_number,
      &c::coordination, &c::particle_contacts, &c::coordination_mechanical, &c::fabric_deviatoric, &c::a_c,
      &c::a_c_invariant, &c::a_n, &c::a_t, &c::d2w_macro, &c::dq_dp, &c::w2_particle_scale, &c::w2_normalized,
      &c::w2_negative_fraction, &c::w2_contact_term, &c::w2_particle_term, &c::w2_window_steps};
  return columns;
}

std::string PeriodicCellWing::series_header() const { return series_header_of(cell_series_columns()); }

SeriesRecord PeriodicCellWing::series_row(const StageSpec* stage, std::size_t stage_index, StageState* state,
                                          const WorkWindow& window) {
  SeriesRecord record;
  const CellMeasures m = measure();
  double stage_axial_strain = 0.0, inertial_number = 0.0;
  if (stage) {
    stage_axial_strain = 1.0 - m.length.z / state->start_height;
    const double strain_rate =
        std::abs(stage_axial_strain - state->last_strain) / std::max(sim.time - state->last_time, 1e-300);
    const double rate = std::max(strain_rate, std::max(stage->axial_strain_rate, stage->radial_expansion_rate));
    // Inertial number I = eps_dot d sqrt(rho/p') (MiDi 2004, the paper), scaled density.
    const double density = spec_.grain.density * lab.density_scaling;
    inertial_number = m.contacts.mean > 0 ? rate * lab.mean_diameter * std::sqrt(density / m.contacts.mean) : 0.0;
    state->last_strain = stage_axial_strain, state->last_time = sim.time;
  }
  const Coordination coordination = measure_coordination(sim);
  const Anisotropy anisotropy = measure_anisotropy(sim, m.stress_contacts);
  // d2W = dsigma : deps over the interval since the last row, principal strains of the cell
  // (compression +, eps_k = -dL_k / L_k0; docs/physics.md §5.2, §13.4), and dq/dp'.
  double macro_work = NAN, dq_dp = NAN;
  if (last_row_.volume > 0) {
    const Eigen::Matrix3d ds = m.stress_contacts - last_row_.stress_contacts;
    macro_work = 0.0;
    for (int k = 0; k < 3; ++k) macro_work += ds(k, k) * -(m.length[k] - last_row_.length[k]) / lab.reference_length[k];
    const double dp = m.contacts.mean - last_row_.contacts.mean;
    dq_dp = dp != 0 ? (m.contacts.deviator - last_row_.contacts.deviator) / dp : NAN;
  }
  last_row_ = m;
  record.point = state_point(m);
  record.inertial_number = inertial_number;
  record.boundary_mean_stress = m.contacts.mean, record.boundary_deviator_stress = m.contacts.deviator;
  record.stage_axial_strain = stage_axial_strain;
  const Vec3& l0 = lab.reference_length;
  const double ea = 1.0 - m.length.z / l0.z;  // compression +
  const double ex = 1.0 - m.length.x / l0.x, ey = 1.0 - m.length.y / l0.y;
  const double ev = 1.0 - m.volume / (l0.x * l0.y * l0.z);
  const auto& s = m.stress_contacts;
  const Vec3& gradient = sim.settings.periodic->velocity_gradient;
  namespace c = series;
  SeriesRowWriter w(cell_series_columns());
  w.put(c::time, sim.time).put(c::step, sim.step).put(c::stage, stage ? stage->name : std::string("start"));
  w.put(c::stage_index, std::uint64_t{stage_index}).put(c::axial_strain, ea).put(kLateralStrainX, ex);
  w.put(kLateralStrainY, ey).put(c::volumetric_strain, ev).put(c::stage_axial_strain, stage_axial_strain);
  w.put(c::void_ratio, m.void_ratio).put(kLengthX, m.length.x).put(kLengthY, m.length.y).put(kLengthZ, m.length.z);
  w.put(c::sxx, s(0, 0) / kPa).put(c::syy, s(1, 1) / kPa).put(c::szz, s(2, 2) / kPa).put(c::sxy, s(0, 1) / kPa);
  w.put(c::sxz, s(0, 2) / kPa).put(c::syz, s(1, 2) / kPa).put(c::p_contacts, m.contacts.mean / kPa);
  w.put(c::q_contacts, m.contacts.deviator / kPa).put(c::eta_contacts, eta_of(m.contacts));
  w.put(kGradientX, gradient.x).put(kGradientY, gradient.y).put(kGradientZ, gradient.z);
  w.put(c::unbalanced_force_ratio, m.unbalanced_force_ratio).put(c::kinetic_energy, m.kinetic_energy);
  w.put(c::time_step, sim.settings.time_step).put(c::inertial_number, inertial_number);
  w.put(c::coordination, m.coordination).put(c::particle_contacts, std::uint64_t{m.particle_contacts});
  w.put(c::coordination_mechanical, coordination.z_mechanical).put(c::fabric_deviatoric, anisotropy.fabric_deviatoric);
  w.put(c::a_c, anisotropy.a_c_paper).put(c::a_c_invariant, anisotropy.a_c).put(c::a_n, anisotropy.a_n);
  w.put(c::a_t, anisotropy.a_t).put(c::d2w_macro, macro_work).put(c::dq_dp, dq_dp);
  w.put(c::w2_particle_scale, window.work.particle_scale).put(c::w2_normalized, window.work.normalized);
  w.put(c::w2_negative_fraction, window.work.negative_fraction).put(c::w2_contact_term, window.work.contact_term);
  w.put(c::w2_particle_term, window.work.particle_term);
  w.put(c::w2_window_steps, window.valid ? window.steps : std::uint64_t{0});
  record.csv = w.finish();
  return record;
}

nlohmann::json PeriodicCellWing::stage_end_summary() {
  const CellMeasures m = measure();
  return nlohmann::json{{"p_contacts_kPa", m.contacts.mean / kPa},
                        {"q_contacts_kPa", m.contacts.deviator / kPa},
                        {"eta_contacts", eta_of(m.contacts)},
                        {"void_ratio", m.void_ratio},
                        {"axial_strain", 1 - m.length.z / lab.reference_length.z},
                        {"volumetric_strain", 1 - m.volume / (lab.reference_length.x * lab.reference_length.y *
                                                              lab.reference_length.z)},
                        {"coordination", m.coordination},
                        {"unbalanced_force_ratio", m.unbalanced_force_ratio}};
}

std::string PeriodicCellWing::describe_state() {
  const CellMeasures m = measure();
  return fmt::format("p' = {:.1f} kPa, q = {:.1f} kPa, e = {:.4f} (periodic cell)", m.contacts.mean / kPa,
                     m.contacts.deviator / kPa, m.void_ratio);
}

nlohmann::json PeriodicCellWing::manifest_fields() {
  return {{"kind", "triaxial protocol"},
          {"boundary", "periodic"},
          {"density_scaling", lab.density_scaling},
          {"seed", spec_.specimen ? nlohmann::json(spec_.specimen->seed) : nlohmann::json()}};
}

// Version 1001: the periodic cell's block (the cylinder's versions count from 1), so that a
// state of one boundary is never read as the other's.
constexpr std::uint32_t kCellLabStateVersion = 1001;

void PeriodicCellWing::write_lab_state(BinaryWriter& w) const {
  w.pod<std::uint32_t>(kCellLabStateVersion);
  w.pod(lab.reference_length); w.pod(lab.mean_diameter); w.pod(lab.max_diameter);
  w.pod(lab.density_scaling); w.pod(lab.grain_friction); w.pod(lab.random_state);
}

void PeriodicCellWing::read_lab_state(BinaryReader& r) {
  if (r.pod<std::uint32_t>() != kCellLabStateVersion)
    throw std::runtime_error("state: not a periodic-cell state (unsupported lab block version; a cylinder state "
                             "needs boundary = \"rigid_walls\")");
  CellLabState s;
  s.reference_length = r.pod<Vec3>(); s.mean_diameter = r.pod<double>(); s.max_diameter = r.pod<double>();
  s.density_scaling = r.pod<double>(); s.grain_friction = r.pod<double>(); s.random_state = r.pod<std::uint64_t>();
  if (!sim.settings.periodic) throw std::runtime_error("state: a periodic-cell state without a periodic cell");
  lab = s;
}

void PeriodicCellWing::write_series_state(BinaryWriter& w) const {
  w.pod(last_row_.length); w.pod(last_row_.volume);
  for (int i = 0; i < 9; ++i) w.pod(last_row_.stress_contacts.data()[i]);
  w.pod(last_row_.contacts.mean); w.pod(last_row_.contacts.deviator);
}

void PeriodicCellWing::read_series_state(BinaryReader& r) {
  last_row_ = CellMeasures{};
  last_row_.length = r.pod<Vec3>(); last_row_.volume = r.pod<double>();
  for (int i = 0; i < 9; ++i) last_row_.stress_contacts.data()[i] = r.pod<double>();
  last_row_.contacts.mean = r.pod<double>(); last_row_.contacts.deviator = r.pod<double>();
}

}  // namespace grainlab
