#include "lab/triaxial_test.hpp"

#include <omp.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <fmt/format.h>
#include <fstream>
#include <sstream>

#include "integrate/time_step.hpp"
#include "io/binary_io.hpp"
#include "io/run_output.hpp"
#include "io/state_file.hpp"
#include "io/toml_reader.hpp"
#include "measure/anisotropy.hpp"
#include "util/interrupt.hpp"

namespace grainlab {

namespace {

constexpr double kPa = 1e3;
double seconds_since(Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); }

}  // namespace

// ---------------------------------------------------------------------------------------------
// Lab state serialisation

std::vector<char> LabState::serialize() const {
  BinaryWriter w;
  w.pod<std::uint32_t>(1);  // lab block version
  w.pod<std::uint64_t>(cell.bottom); w.pod<std::uint64_t>(cell.top); w.pod<std::uint64_t>(cell.lateral);
  w.pod(reference_height); w.pod(reference_radius); w.pod(mean_diameter); w.pod(max_diameter);
  w.pod(density_scaling); w.pod(grain_friction); w.pod(random_state);
  return w.bytes();
}

LabState LabState::deserialize(const std::vector<char>& bytes) {
  BinaryReader r(bytes.data(), bytes.size());
  if (r.pod<std::uint32_t>() != 1) throw std::runtime_error("state: unsupported triaxial block version");
  LabState s;
  s.cell.bottom = r.pod<std::uint64_t>(); s.cell.top = r.pod<std::uint64_t>(); s.cell.lateral = r.pod<std::uint64_t>();
  s.reference_height = r.pod<double>(); s.reference_radius = r.pod<double>();
  s.mean_diameter = r.pod<double>(); s.max_diameter = r.pod<double>();
  s.density_scaling = r.pod<double>(); s.grain_friction = r.pod<double>(); s.random_state = r.pod<std::uint64_t>();
  return s;
}

// ---------------------------------------------------------------------------------------------
// series.csv

// Micromechanics of one series row; the second-order work is that of the window ending here.
struct MicroRow {
  Coordination coordination;
  Anisotropy anisotropy;
  SecondOrderWork work;
  double macro_work = NAN;  // d2W = dsigma : deps, Pa (contact stress, wall strains)
  double dq_dp = NAN;       // dq/dp' over the window (contact stresses)
  std::uint64_t window_steps = 0;
};

class SeriesWriter {
 public:
  static constexpr const char* kHeader =
             "time_s,step,stage,stage_index,axial_strain,radial_strain,volumetric_strain,stage_axial_strain,"
             "void_ratio,void_ratio_interior,height_m,radius_m,"
             "sxx_contacts_kPa,syy_contacts_kPa,szz_contacts_kPa,sxy_contacts_kPa,sxz_contacts_kPa,syz_contacts_kPa,"
             "p_contacts_kPa,q_contacts_kPa,eta_contacts,p_all_contacts_kPa,q_all_contacts_kPa,"
             "sigma_axial_top_kPa,sigma_axial_bottom_kPa,sigma_radial_kPa,p_walls_kPa,q_walls_kPa,eta_walls,"
             "unbalanced_force_ratio,kinetic_energy_J,time_step_s,inertial_number,coordination,"
             "particle_contacts,wall_contacts,coordination_mechanical,fabric_deviatoric,a_c,a_c_invariant,a_n,a_t,"
             "w2_particle_scale_J,w2_normalized,w2_negative_fraction,w2_contact_term_J,w2_particle_term_J,"
             "w2_wall_term_J,d2W_macro_Pa,dq_dp,w2_window_steps";
  explicit SeriesWriter(const std::string& path) : csv_(std::make_unique<CsvWriter>(path, kHeader)) {}
  SeriesWriter(const std::string& path, std::uint64_t keep_bytes) : csv_(CsvWriter::resume(path, keep_bytes)) {}
  std::uint64_t bytes_written() { return csv_->bytes_written(); }
  void row(const Simulation& sim, const LabState& lab, const TriaxialMeasures& m, const std::string& stage,
           std::size_t stage_index, double stage_axial_strain, double inertial_number, const MicroRow& micro) {
    const double ea = 1.0 - m.height / lab.reference_height;   // (H0 - H)/H0, compression +
    const double er = 1.0 - m.radius / lab.reference_radius;   // (R0 - R)/R0
    const double ev = 1.0 - (m.height * m.radius * m.radius) /
                                (lab.reference_height * lab.reference_radius * lab.reference_radius);
    const auto& s = m.stress_contacts;
    auto eta = [](const StressInvariants& i) { return i.mean != 0 ? i.deviator / i.mean : 0.0; };
    csv_->row(fmt::format(
        "{:.9e},{},{},{},{:.9e},{:.9e},{:.9e},{:.9e},{:.6f},{:.6f},{:.9e},{:.9e},"
        "{:.6f},{:.6f},{:.6f},{:.6f},{:.6f},{:.6f},{:.6f},{:.6f},{:.6f},{:.6f},{:.6f},"
        "{:.6f},{:.6f},{:.6f},{:.6f},{:.6f},{:.6f},{:.6e},{:.6e},{:.6e},{:.6e},{:.5f},{},{}",
        sim.time, sim.step, stage, stage_index, ea, er, ev, stage_axial_strain, m.void_ratio_chamber,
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
                         micro.dq_dp, micro.window_steps));
  }
  void flush() { csv_->flush(); }

 private:
  std::unique_ptr<CsvWriter> csv_;
};

// Micromechanics for a row; `previous`/`snapshot` describe the previous row (window start).
MicroRow micro_row(const Simulation& sim, const LabState& lab, const TriaxialMeasures& m, const TriaxialMeasures& previous,
                   WorkSnapshot& snapshot, bool& have_snapshot) {
  MicroRow r;
  r.coordination = measure_coordination(sim);
  r.anisotropy = measure_anisotropy(sim, m.stress_contacts);
  WorkSnapshot now = take_work_snapshot(sim);
  if (have_snapshot) {
    r.work = second_order_work(snapshot, now);
    r.window_steps = now.step - snapshot.step;
    // d2W = dsigma : deps with principal strains from the walls (compression +):
    // eps_a = -dH/H, eps_r = -dR/R (physics.md §5.2).
    const double de_a = -(m.height - previous.height) / lab.reference_height;
    const double de_r = -(m.radius - previous.radius) / lab.reference_radius;
    const Eigen::Matrix3d ds = m.stress_contacts - previous.stress_contacts;
    r.macro_work = ds(0, 0) * de_r + ds(1, 1) * de_r + ds(2, 2) * de_a;
    const double dp = m.contacts.mean - previous.contacts.mean;
    r.dq_dp = dp != 0 ? (m.contacts.deviator - previous.contacts.deviator) / dp : NAN;
  }
  snapshot = std::move(now);
  have_snapshot = true;
  return r;
}

// ---------------------------------------------------------------------------------------------

TriaxialTest::TriaxialTest(ProtocolSpec spec, std::string output_directory)
    : spec_(std::move(spec)), dir_(std::move(output_directory)) {}

TriaxialTest::~TriaxialTest() = default;
TriaxialTest::TriaxialTest(TriaxialTest&&) noexcept = default;

TriaxialMeasures TriaxialTest::measure() const { return measure_triaxial(sim, lab.cell, lab.max_diameter); }

void TriaxialTest::save(const std::string& path) const { save_state(path, sim, lab.serialize()); }

void TriaxialTest::load_start_state(const std::string& path) {
  std::vector<char> extra;
  load_state(path, sim, extra);
  lab = LabState::deserialize(extra);
  if (spec_.threads > 0) omp_set_num_threads(spec_.threads);
}

// Radius of the full-size particles is kept in `final_radius`; mass is that of the full size.
void TriaxialTest::prepare() {
  const SpecimenSpec& s = *spec_.specimen;
  const auto start = Clock::now();
  Random random{s.seed};
  const double void_ratio_for_size = s.target_void_ratio.value_or(0.6);

  // 1. Particle sizes from the grading curve.
  std::vector<double> diameters;
  if (s.particle_count > 0) {
    diameters = s.grading.sample(s.particle_count, random);
  } else {
    const double volume = M_PI / 4 * s.diameter * s.diameter * s.height_to_diameter * s.diameter;
    const double solid = volume / (1 + void_ratio_for_size);
    double sum = 0.0;
    while (sum < solid) {
      const double d = s.grading.sample(1, random)[0];
      diameters.push_back(d);
      sum += M_PI / 6 * d * d * d;
    }
  }
  std::sort(diameters.begin(), diameters.end(), std::greater<>());
  double solid_volume = 0.0, diameter_sum = 0.0;
  for (double d : diameters) solid_volume += M_PI / 6 * d * d * d, diameter_sum += d;
  const double d_max = diameters.front(), d_min = diameters.back();
  lab.mean_diameter = diameter_sum / diameters.size();
  lab.max_diameter = d_max;
  // Specimen at p'0: pi/4 D^2 (H/D) D = V_s (1 + e).
  const double diameter = std::cbrt(4 * solid_volume * (1 + void_ratio_for_size) / (M_PI * s.height_to_diameter));
  const double ratio = diameter / d_max;
  if (ratio < s.min_diameter_ratio && !s.allow_small_diameter_ratio)
    throw ConfigError(fmt::format(
        "{}: key 'specimen.{}': the specimen diameter would be {:.3f} mm = {:.2f} d_max (d_max = {:.3f} mm), below the "
        "criterion D/d_max >= {} (Head 1994, the paper); use more particles or a narrower grading, or set "
        "specimen.allow_small_diameter_ratio = true",
        spec_.file, s.particle_count > 0 ? "particles" : "diameter_mm", diameter * 1e3, ratio, d_max * 1e3,
        s.min_diameter_ratio));
  preparation_report_["particles"] = diameters.size();
  preparation_report_["diameter_ratio_D_over_dmax"] = ratio;
  preparation_report_["d_max_m"] = d_max;
  preparation_report_["d_min_m"] = d_min;
  preparation_report_["d_mean_m"] = lab.mean_diameter;

  // 2. Random non-overlapping cloud: full-size solid fraction 0.5 in the container, particles
  //    placed at 0.8 of their size (solid fraction 0.26), then the cloud and the container are
  //    compressed affinely to full size (equivalent to PFC's radius expansion), frictionless.
  const double phi_target = 1.0 / (1.0 + void_ratio_for_size);
  const double scale_loose = std::cbrt(phi_target / 0.5);
  const double placement_scale = 1.25;
  const double radius_c = 0.5 * diameter * scale_loose * placement_scale;
  const double height_c = s.height_to_diameter * diameter * scale_loose * placement_scale;

  sim = Simulation{};
  Material prep_grain = spec_.grain;
  prep_grain.friction = 0.0;
  sim.materials = {prep_grain, spec_.wall};
  lab.grain_friction = spec_.grain.friction;
  lab.density_scaling = spec_.density_scaling;
  lab.cell = TriaxialCell::create(sim, radius_c, 0.0, height_c, 1);
  {
    // Uniform grid for the overlap test; cell edge = d_max.
    const int nxy = std::max(1, static_cast<int>(2 * radius_c / d_max));
    const int nz = std::max(1, static_cast<int>(height_c / d_max));
    std::vector<std::vector<std::uint32_t>> grid(static_cast<std::size_t>(nxy) * nxy * nz);
    auto cell_of = [&](const Vec3& x, int& i, int& j, int& k) {
      i = std::clamp(static_cast<int>((x.x + radius_c) / (2 * radius_c) * nxy), 0, nxy - 1);
      j = std::clamp(static_cast<int>((x.y + radius_c) / (2 * radius_c) * nxy), 0, nxy - 1);
      k = std::clamp(static_cast<int>(x.z / height_c * nz), 0, nz - 1);
    };
    for (double d : diameters) {
      const double r = 0.5 * d;
      bool placed = false;
      for (int attempt = 0; attempt < 20000 && !placed; ++attempt) {
        const double rx = (2 * random.uniform() - 1) * (radius_c - r), ry = (2 * random.uniform() - 1) * (radius_c - r);
        if (rx * rx + ry * ry > (radius_c - r) * (radius_c - r)) continue;
        const Vec3 x{rx, ry, r + random.uniform() * (height_c - 2 * r)};
        int ci, cj, ck;
        cell_of(x, ci, cj, ck);
        bool free = true;
        for (int k = std::max(0, ck - 1); k <= std::min(nz - 1, ck + 1) && free; ++k)
          for (int j = std::max(0, cj - 1); j <= std::min(nxy - 1, cj + 1) && free; ++j)
            for (int i = std::max(0, ci - 1); i <= std::min(nxy - 1, ci + 1) && free; ++i)
              for (std::uint32_t q : grid[(static_cast<std::size_t>(k) * nxy + j) * nxy + i]) {
                const double reach = r + sim.particles.radius[q];
                if (norm2(sim.particles.position[q] - x) < reach * reach) { free = false; break; }
              }
        if (!free) continue;
        grid[(static_cast<std::size_t>(ck) * nxy + cj) * nxy + ci].push_back(static_cast<std::uint32_t>(sim.particles.size()));
        sim.particles.add(x, r, {}, {}, 0, spec_.grain.density);
        placed = true;
      }
      if (!placed) throw std::runtime_error("specimen generation: could not place a particle without overlap");
    }
  }
  for (std::size_t i = 0; i < sim.particles.size(); ++i) {  // density (mass) scaling, off by default
    sim.particles.mass[i] *= spec_.density_scaling;
    sim.particles.inertia[i] *= spec_.density_scaling;
  }
  sim.settings.time_step = spec_.time_step_factor * rayleigh_time_step(0.5 * d_min, spec_.grain.density * spec_.density_scaling,
                                                                     spec_.grain.shear_modulus, spec_.grain.poisson_ratio);
  sim.settings.local_damping = spec_.local_damping;
  sim.settings.skin = 0.2 * (0.5 * d_min);
  sim.settings.threads = spec_.threads;
  sim.initialize();

  // Affine compression of the cloud and the container by 1/placement_scale.
  const std::uint64_t growth_steps = s.growth_steps;
  const double factor_per_step = std::pow(1.0 / placement_scale, 1.0 / static_cast<double>(growth_steps));
  for (std::uint64_t k = 0; k < growth_steps; ++k) {
    const double z_mid = 0.5 * (sim.walls[lab.cell.bottom].point.z + sim.walls[lab.cell.top].point.z);
    for (Vec3& x : sim.particles.position) {
      x.x *= factor_per_step;
      x.y *= factor_per_step;
      x.z = z_mid + (x.z - z_mid) * factor_per_step;
    }
    const double dt = sim.settings.time_step;
    const double half_height = 0.5 * lab.cell.height(sim);
    sim.walls[lab.cell.bottom].normal_velocity = half_height * (1 - factor_per_step) / dt;
    sim.walls[lab.cell.top].normal_velocity = half_height * (1 - factor_per_step) / dt;
    sim.walls[lab.cell.lateral].radius_rate = -lab.cell.radius(sim) * (1 - factor_per_step) / dt;
    sim.advance();
  }
  for (Wall& w : sim.walls) w.normal_velocity = w.radius_rate = 0.0;
  const Simulation grown = sim;
  const std::uint64_t growth_total = sim.step;

  // 3. Isotropic compaction to p'0 with a compaction friction; friction search for a target e0.
  auto e_of = [&](const PreparationTrial& t) { return s.target_is_interior ? t.void_ratio_interior : t.void_ratio_chamber; };
  Simulation best;
  PreparationTrial best_trial{};
  double best_error = INFINITY;
  auto trial = [&](double friction) {
    Simulation result;
    PreparationTrial t{};
    run_compaction_trial(grown, friction, result, t);
    trials.push_back(t);
    if (!quiet)
      fmt::print("  compaction trial {}: friction {:.4f} -> e = {:.4f} (chamber), {:.4f} (interior), {} steps, {:.1f} s\n",
                  trials.size(), friction, t.void_ratio_chamber, t.void_ratio_interior, t.steps, t.wall_seconds);
    const double error = s.target_void_ratio ? std::abs(e_of(t) - *s.target_void_ratio) : 0.0;
    if (error < best_error) best_error = error, best = result, best_trial = t;
    return e_of(t);
  };
  if (!s.target_void_ratio) {
    trial(s.compaction_friction.value_or(spec_.grain.friction));
  } else {
    const double target = *s.target_void_ratio, tol = s.void_ratio_tolerance;
    double mu_lo = 0.0, mu_hi = spec_.grain.friction;
    double e_lo = trial(mu_lo);  // densest this preparer reaches
    if (std::abs(e_lo - target) > tol) {
      if (target < e_lo)
        throw ConfigError(fmt::format(
            "{}: key 'specimen.target_void_ratio': e0 = {} is not reachable: the densest specimen (frictionless "
            "compaction) has e = {:.4f} ({} void ratio) at p'0 = {} kPa",
            spec_.file, target, e_lo, s.target_is_interior ? "interior" : "chamber", s.confining_stress / kPa));
      double e_hi = trial(mu_hi);  // loosest: compaction at the test friction
      if (std::abs(e_hi - target) > tol) {
        if (target > e_hi)
          throw ConfigError(fmt::format(
              "{}: key 'specimen.target_void_ratio': e0 = {} is not reachable: the loosest specimen (compaction at the "
              "test friction {}) has e = {:.4f} at p'0 = {} kPa",
              spec_.file, target, mu_hi, e_hi, s.confining_stress / kPa));
        // Regula falsi (Illinois variant) on e(mu) = target.
        int side = 0;
        bool reached = false;
        while (static_cast<int>(trials.size()) < s.max_trials) {
          const double mu = mu_lo + (target - e_lo) * (mu_hi - mu_lo) / (e_hi - e_lo);
          const double e = trial(mu);
          if (std::abs(e - target) <= tol) { reached = true; break; }
          if (e < target) {
            mu_lo = mu, e_lo = e;
            if (side == -1) e_hi = target + 0.5 * (e_hi - target);
            side = -1;
          } else {
            mu_hi = mu, e_hi = e;
            if (side == 1) e_lo = target + 0.5 * (e_lo - target);
            side = 1;
          }
        }
        if (!reached)
          throw ConfigError(fmt::format(
              "{}: key 'specimen.target_void_ratio': e0 = {} not reached within max_trials = {} (closest e = {:.4f} "
              "at compaction friction {:.4f}); raise specimen.max_trials or void_ratio_tolerance",
              spec_.file, target, s.max_trials, e_of(best_trial), best_trial.compaction_friction));
      }
    }
  }
  sim = std::move(best);
  lab.reference_height = lab.cell.height(sim);
  lab.reference_radius = lab.cell.radius(sim);
  lab.random_state = random.state;
  const TriaxialMeasures m = measure();
  const Anisotropy fabric = measure_anisotropy(sim, m.stress_contacts);
  preparation_report_["growth_steps"] = growth_total;
  preparation_report_["time_step_s"] = sim.settings.time_step;
  preparation_report_["trials"] = nlohmann::json::array();
  for (const auto& t : trials)
    preparation_report_["trials"].push_back({{"compaction_friction", t.compaction_friction},
                                             {"void_ratio_chamber", t.void_ratio_chamber},
                                             {"void_ratio_interior", t.void_ratio_interior},
                                             {"steps", t.steps},
                                             {"wall_seconds", t.wall_seconds}});
  preparation_report_["compaction_friction"] = best_trial.compaction_friction;
  preparation_report_["void_ratio_chamber"] = m.void_ratio_chamber;
  preparation_report_["void_ratio_interior"] = m.void_ratio_interior;
  preparation_report_["target_void_ratio"] = s.target_void_ratio ? nlohmann::json(*s.target_void_ratio) : nlohmann::json();
  preparation_report_["target_definition"] = s.target_is_interior ? "interior" : "chamber";
  preparation_report_["deviatoric_fabric"] = fabric.fabric_deviatoric;
  preparation_report_["p_walls_kPa"] = m.walls.mean / kPa;
  preparation_report_["p_contacts_kPa"] = m.contacts.mean / kPa;
  preparation_report_["p_all_contacts_kPa"] = m.all_contacts.mean / kPa;
  preparation_report_["coordination"] = m.coordination;
  preparation_report_["specimen_diameter_m"] = 2 * m.radius;
  preparation_report_["specimen_height_m"] = m.height;
  preparation_report_["wall_seconds"] = seconds_since(start);
  if (!quiet)
    fmt::print("prepared: {} particles, D = {:.3f} mm, H = {:.3f} mm, e0 = {:.4f} (chamber) / {:.4f} (interior), "
               "p' = {:.1f} kPa (walls), Phi_d = {:.4f}, {} trials, {:.1f} s\n",
               sim.particles.size(), 2e3 * m.radius, 1e3 * m.height, m.void_ratio_chamber, m.void_ratio_interior,
               m.walls.mean / kPa, fabric.fabric_deviatoric, trials.size(), seconds_since(start));
}

void TriaxialTest::run_compaction_trial(const Simulation& grown, double friction, Simulation& out,
                                          PreparationTrial& trial) {
  const auto start = Clock::now();
  Simulation keep = std::move(sim);
  sim = grown;
  const std::uint64_t step0 = sim.step;
  sim.materials[0].friction = friction;
  sim.refresh_contact_properties();
  sim.settings.local_damping = spec_.specimen->compaction_damping;
  StageSpec compaction;
  compaction.name = "compaction";
  compaction.type = StageType::isotropic;
  compaction.mean_stress = spec_.specimen->confining_stress;
  compaction.stop.equilibrium = true;
  const ServoSettings servo = spec_.servo;
  spec_.servo = spec_.preparation_servo;
  run_stage(compaction, 0);
  // Restore the test friction and re-equilibrate under the same stress (the usual practice).
  sim.materials[0].friction = lab.grain_friction;
  sim.refresh_contact_properties();
  sim.settings.local_damping = spec_.local_damping;
  compaction.name = "re-equilibration";
  run_stage(compaction, 0);
  spec_.servo = servo;
  const TriaxialMeasures m = measure();
  trial = {friction, m.void_ratio_chamber, m.void_ratio_interior, sim.step - step0, seconds_since(start)};
  out = std::move(sim);
  sim = std::move(keep);
}

StatePoint state_point(const Simulation& sim, const TriaxialMeasures& m, const LabState& lab) {
  StatePoint o;
  o.found = true;
  o.time = sim.time, o.step = sim.step, o.p = m.contacts.mean, o.q = m.contacts.deviator;
  o.eta = m.contacts.mean != 0 ? m.contacts.deviator / m.contacts.mean : 0.0;
  o.void_ratio = m.void_ratio_chamber, o.coordination = m.coordination;
  o.axial_strain = 1.0 - m.height / lab.reference_height;
  return o;
}

StageResult TriaxialTest::run_stage(const StageSpec& stage, std::size_t index, const StageRuntime* resume) {
  StageResult result;
  result.name = stage.name;
  result.type = stage_type_name(stage.type);
  const auto start = Clock::now();
  const TriaxialCell& cell = lab.cell;
  StageRuntime rt;
  if (resume) {
    rt = *resume;
  } else {
    rt.t0 = sim.time;
    rt.step0 = sim.step;
    rt.height0 = cell.height(sim);
    rt.volume0 = cell.volume(sim);
    rt.p0 = (cell.axial_stress(sim) + 2 * cell.radial_stress(sim)) / 3;
    rt.confining = stage.confining_stress.value_or(cell.radial_stress(sim));
    rt.held_q = stage.held_q.value_or(cell.axial_stress(sim) - cell.radial_stress(sim));
    rt.mean_target = stage.mean_stress.value_or(rt.p0);
    rt.last_time = sim.time;
    rt.start = state_point(sim, measure(), lab);
  }
  const double t0 = rt.t0, height0 = rt.height0, volume0 = rt.volume0, p0 = rt.p0, confining = rt.confining,
               held_q = rt.held_q, mean_target = rt.mean_target;
  const std::uint64_t step0 = rt.step0;
  double& last_strain = rt.last_strain;
  double& last_time = rt.last_time;
  int& calm_checks = rt.calm_checks;
  int& negative_run = rt.negative_run;
  bool& warned_inertia = rt.warned_inertia;
  result.held_q = held_q;
  const double density = spec_.grain.density * lab.density_scaling;
  DirectionDrive axial, radial;
  double last_progress = 0.0;
  constexpr int kSustainedWindows = 3;  // physics.md §6.2: k = 3 consecutive negative windows
  std::uint64_t steps_this_session = 0;
  for (;;) {
    // Checkpoints (protocol stages only, not preparation): periodic, or on SIGINT/SIGTERM.
    if (series_) {
      const int signal = interrupt_signal().load();
      const bool due = (sim.step - step0) > 0 && ((sim.step - step0) % spec_.checkpoint_every == 0 ||
                                                  seconds_since(last_checkpoint_) > 60.0 * spec_.checkpoint_minutes);
      if (signal || due) {
        const std::string path = write_checkpoint(index - 1, &rt);
        if (signal) throw Interrupted{signal, path};
      }
    } else if (interrupt_signal().load()) {
      throw Interrupted{interrupt_signal().load(), ""};
    }
    // Stage law: the targets of the two directions for the next step (wall stresses control).
    const double sigma_a = cell.axial_stress(sim), sigma_r = cell.radial_stress(sim);
    const double stage_time = sim.time - t0;
    switch (stage.type) {
      case StageType::isotropic:
        axial = {DriveMode::stress, mean_target, 0.0};
        radial = {DriveMode::stress, mean_target, 0.0};
        break;
      case StageType::drained:
        axial = {DriveMode::strain_rate, 0.0, stage.axial_strain_rate};
        radial = {DriveMode::stress, confining, 0.0};
        break;
      case StageType::undrained:
        axial = {DriveMode::strain_rate, 0.0, stage.axial_strain_rate};
        radial = {DriveMode::constant_volume, 0.0, 0.0};
        break;
      case StageType::constant_p:
        axial = {DriveMode::strain_rate, 0.0, stage.axial_strain_rate};
        radial = {DriveMode::stress, std::max(0.5 * (3 * mean_target - sigma_a), 0.0), 0.0};
        break;
      case StageType::csd:
        if (stage.csd_mode == CsdMode::radial_strain) {
          // Radial wall moved outward at a set strain rate; the axial servo holds q (physics.md §4.3).
          radial = {DriveMode::strain_rate, 0.0, -stage.radial_expansion_rate};
          axial = {DriveMode::stress, sigma_r + held_q, 0.0};
        } else {
          // p' ramped down at a set rate with both directions servoed at constant q.
          const double p_target = p0 - stage.mean_stress_rate * stage_time;
          radial = {DriveMode::stress, std::max(p_target - held_q / 3, 0.0), 0.0};
          axial = {DriveMode::stress, std::max(p_target + 2 * held_q / 3, 0.0), 0.0};
        }
        break;
    }
    apply_drive(sim, cell, axial, radial, spec_.servo, volume0);
    sim.advance();
    ++steps_this_session;
    const std::uint64_t stage_steps = sim.step - step0;
    const double stage_axial_strain = 1.0 - cell.height(sim) / height0;

    if (sim.step % spec_.output_every == 0) {
      if (const std::string problem = sim.check_health(); !problem.empty())
        throw std::runtime_error(fmt::format("the simulation blew up at {} — stopped{}", problem,
                                             series_ ? "; the last good checkpoint is in " + dir_ + "/checkpoints" : ""));
    }
    if (series_ && sim.step % spec_.output_every == 0) {
      const TriaxialMeasures m = measure();
      const double strain_rate = std::abs(stage_axial_strain - last_strain) / std::max(sim.time - last_time, 1e-300);
      const double rate = std::max(strain_rate, std::max(stage.axial_strain_rate, stage.radial_expansion_rate));
      // Inertial number I = eps_dot d sqrt(rho/p') (MiDi 2004, the paper), scaled density.
      const double inertial = m.walls.mean > 0 ? rate * lab.mean_diameter * std::sqrt(density / m.walls.mean) : 0.0;
      last_strain = stage_axial_strain, last_time = sim.time;
      if (inertial > spec_.inertial_number_limit && !warned_inertia && stage.type != StageType::isotropic) {
        const std::string w = fmt::format("stage '{}': inertial number I = {:.2e} exceeds the quasi-static limit {:.1e} "
                                          "(reduce the strain rate)", stage.name, inertial, spec_.inertial_number_limit);
        warnings_.push_back(w);
        if (!quiet) fmt::print(stderr, "warning: {}\n", w);
        warned_inertia = true;
      }
      const MicroRow micro = micro_row(sim, lab, m, last_row_, last_snapshot_, have_snapshot_);
      last_row_ = m;
      series_->row(sim, lab, m, stage.name, index, stage_axial_strain, inertial, micro);
      // Instability: W2^P < 0 in a shearing stage (physics.md §6.2).
      if (stage.type != StageType::isotropic && micro.window_steps > 0) {
        if (micro.work.particle_scale < 0) {
          if (!rt.first_negative.found) rt.first_negative = state_point(sim, m, lab);
          if (negative_run == 0) rt.run_start = state_point(sim, m, lab);
          ++negative_run;
          if (negative_run == kSustainedWindows && !rt.sustained.found) rt.sustained = rt.run_start;
        } else {
          negative_run = 0;
        }
      }
    }
    if (vtk_ && sim.step % spec_.vtk_every == 0) vtk_->write(sim);
    if (!quiet && seconds_since(start) - last_progress > spec_.progress_seconds) {
      last_progress = seconds_since(start);
      const double p = (cell.axial_stress(sim) + 2 * cell.radial_stress(sim)) / 3;
      const double q = cell.axial_stress(sim) - cell.radial_stress(sim);
      // Progress towards the nearest stop condition that has a measurable distance.
      const StopConditions& c = stage.stop;
      double done = 0.0;
      auto towards = [&](double value) { if (std::isfinite(value)) done = std::max(done, std::clamp(value, 0.0, 1.0)); };
      if (c.axial_strain) towards(stage_axial_strain / *c.axial_strain);
      if (c.time) towards((sim.time - t0) / *c.time);
      if (c.max_steps) towards(static_cast<double>(stage_steps) / *c.max_steps);
      if (c.q_at_least) towards((q - rt.start.q) / (*c.q_at_least - rt.start.q));
      if (c.mean_stress_below) towards((p0 - p) / (p0 - *c.mean_stress_below));
      const double elapsed = seconds_since(start);
      const std::string eta = done > 0.001 ? fmt::format("ETA {:.0f} s", elapsed * (1 - done) / done) : "ETA n/a";
      const std::string line = fmt::format(
          "[{} {}] step {} t = {:.4e} s  eps_a = {:.4f} %  p' = {:.1f} kPa  q = {:.1f} kPa  eta = {:.3f}  "
          "unbalanced {:.1e}  {:.0f} steps/s  {}",
          stage_type_name(stage.type), stage.name, stage_steps, sim.time - t0, 100 * stage_axial_strain, p / kPa,
          q / kPa, p > 0 ? q / p : 0.0, unbalanced_force_ratio(sim), steps_this_session / elapsed, eta);
      // A live line on a terminal, plain periodic lines otherwise (logs, pipes).
      if (isatty(fileno(stdout))) fmt::print("\r{}\x1b[K", line);
      else fmt::print("{}\n", line);
      std::fflush(stdout);
    }

    // Stop conditions.
    if (stage_steps % spec_.check_every != 0) continue;
    const double sa = cell.axial_stress(sim), sr = cell.radial_stress(sim);
    const double p = (sa + 2 * sr) / 3, q = sa - sr;
    const StopConditions& c = stage.stop;
    std::string reason;
    if (c.q_at_least && q >= *c.q_at_least) reason = fmt::format("q reached {:.2f} kPa", q / kPa);
    else if (c.q_below_fraction && q < *c.q_below_fraction * held_q)
      reason = fmt::format("q fell below {} of the held {:.2f} kPa", *c.q_below_fraction, held_q / kPa);
    else if (c.axial_strain && stage_axial_strain >= *c.axial_strain) reason = "axial strain reached";
    else if (c.mean_stress_below && p < *c.mean_stress_below) reason = fmt::format("p' fell below {:.2f} kPa", *c.mean_stress_below / kPa);
    else if (c.time && sim.time - t0 >= *c.time) reason = "stage time reached";
    else if (c.max_steps && stage_steps >= *c.max_steps) reason = "step limit reached";
    else if (stage.type == StageType::csd && stage.csd_mode == CsdMode::mean_stress_ramp &&
             p0 - stage.mean_stress_rate * (sim.time - t0) - held_q / 3 <= 0)
      reason = "confining stress target reached zero";
    else if (c.instability && rt.sustained.found) reason = "instability (sustained negative W2^P)";
    else if (c.equilibrium) {
      const double tol = spec_.specimen ? spec_.specimen->stress_tolerance : 0.005;
      const double limit = !spec_.specimen ? 0.01
                           : stage.name == "compaction" ? spec_.specimen->compaction_unbalanced_force_limit
                                                        : spec_.specimen->unbalanced_force_limit;
      const bool on_target = std::abs(cell.axial_stress_top(sim) / mean_target - 1) < tol &&
                             std::abs(cell.axial_stress_bottom(sim) / mean_target - 1) < tol &&
                             std::abs(sr / mean_target - 1) < tol;
      calm_checks = on_target ? calm_checks + 1 : 0;
      if (calm_checks >= 10 && unbalanced_force_ratio(sim) < limit) reason = "equilibrium";
    }
    if (!reason.empty()) {
      result.stop_reason = reason;
      break;
    }
  }
  if (!quiet && isatty(fileno(stdout))) fmt::print("\n");
  // The state each stage ends in is always in the ParaView series.
  if (vtk_ && sim.step % spec_.vtk_every != 0) vtk_->write(sim);
  result.start = rt.start;
  result.first_negative = rt.first_negative;
  result.sustained = rt.sustained;
  result.steps = sim.step - step0;
  result.simulated_seconds = sim.time - t0;
  result.wall_seconds = seconds_since(start);
  result.end = measure();
  if (series_) series_->flush();
  return result;
}

nlohmann::json TriaxialTest::stage_json(const StageResult& r) const {
  const auto& m = r.end;
  auto onset = [&](const StatePoint& o) {
    if (!o.found) return nlohmann::json();
    return nlohmann::json{{"time_s", o.time},       {"step", o.step},
                          {"p_kPa", o.p / kPa},     {"q_kPa", o.q / kPa},
                          {"eta", o.eta},           {"void_ratio", o.void_ratio},
                          {"coordination", o.coordination}, {"axial_strain", o.axial_strain}};
  };
  nlohmann::json j{{"name", r.name},
                   {"start", onset(r.start)},
                   {"instability", r.type == "isotropic" ? nlohmann::json()
                                                          : nlohmann::json{{"first_negative", onset(r.first_negative)},
                                                                           {"sustained", onset(r.sustained)}}},
                   {"type", r.type},
                   {"stop_reason", r.stop_reason},
                   {"steps", r.steps},
                   {"simulated_seconds", r.simulated_seconds},
                   {"wall_seconds", r.wall_seconds},
                   {"end",
                    {{"p_walls_kPa", m.walls.mean / kPa},
                     {"q_walls_kPa", m.walls.deviator / kPa},
                     {"p_contacts_kPa", m.contacts.mean / kPa},
                     {"q_contacts_kPa", m.contacts.deviator / kPa},
                     {"eta_contacts", m.contacts.mean > 0 ? m.contacts.deviator / m.contacts.mean : 0.0},
                     {"void_ratio", m.void_ratio_chamber},
                     {"void_ratio_interior", m.void_ratio_interior},
                     {"axial_strain", 1 - m.height / lab.reference_height},
                     {"coordination", m.coordination},
                     {"unbalanced_force_ratio", m.unbalanced_force_ratio}}}};
  if (r.type == "csd") j["held_q_kPa"] = r.held_q / kPa;
  return j;
}

void TriaxialTest::write_summary(double wall_seconds) const {
  nlohmann::json s;
  s["protocol"] = spec_.file;
  if (spec_.specimen) s["preparation"] = preparation_report_;
  else s["start_state"] = spec_.start_state;
  s["stages"] = completed_;
  s["warnings"] = warnings_;
  s["wall_seconds"] = wall_seconds;
  write_json(dir_ + "/summary.json", s);
}

void TriaxialTest::write_manifest(double wall_seconds) const {
  nlohmann::json m = manifest_base(spec_.file, sim);
  m["kind"] = "triaxial protocol";
  m["density_scaling"] = lab.density_scaling;
  m["seed"] = spec_.specimen ? nlohmann::json(spec_.specimen->seed) : nlohmann::json();
  m["wall_clock_s"] = wall_seconds;
  write_json(dir_ + "/manifest.json", m);
}

int TriaxialTest::run() {
  const auto start = Clock::now();
  std::error_code ec;
  std::filesystem::create_directories(dir_, ec);
  if (ec) throw std::runtime_error(fmt::format("cannot create output directory {}: {}", dir_, ec.message()));
  // The protocol travels with its outputs: `grainlab resume` reads it from there.
  if (std::filesystem::absolute(spec_.file) != std::filesystem::absolute(dir_ + "/protocol.toml"))
    std::filesystem::copy_file(spec_.file, dir_ + "/protocol.toml", std::filesystem::copy_options::overwrite_existing, ec);
  if (spec_.specimen) {
    prepare();
    save(dir_ + "/consolidated.state");
  } else {
    load_start_state(spec_.start_state);
  }
  write_manifest(seconds_since(start));  // rewritten with the totals at the end
  series_ = std::make_unique<SeriesWriter>(dir_ + "/series.csv");
  if (spec_.vtk_every > 0) {
    std::vector<Vec3> reference(sim.particles.size());
    for (std::size_t i = 0; i < sim.particles.size(); ++i) reference[sim.particles.id[i]] = sim.particles.position[i];
    vtk_ = std::make_unique<VtkSeries>(dir_, std::move(reference));
    vtk_->write(sim);
  }
  {
    const TriaxialMeasures m = measure();
    const MicroRow micro = micro_row(sim, lab, m, m, last_snapshot_, have_snapshot_);
    last_row_ = m;
    series_->row(sim, lab, m, "start", 0, 0.0, 0.0, micro);
  }
  return run_stages(0, nullptr, start);
}

int TriaxialTest::run_stages(std::size_t first_stage, const StageRuntime* runtime, Clock::time_point start) {
  for (std::size_t i = first_stage; i < spec_.stages.size(); ++i) {
    const StageSpec& stage = spec_.stages[i];
    if (!quiet) fmt::print("stage {}/{}: {} ({})\n", i + 1, spec_.stages.size(), stage.name, stage_type_name(stage.type));
    stage_results.push_back(run_stage(stage, i + 1, i == first_stage ? runtime : nullptr));
    const StageResult& r = stage_results.back();
    if (!quiet)
      fmt::print("  end of {}: {} after {} steps ({:.2f} s wall): p' = {:.1f} kPa, q = {:.1f} kPa, e = {:.4f}\n",
                 stage.name, r.stop_reason, r.steps, r.wall_seconds, r.end.walls.mean / kPa, r.end.walls.deviator / kPa,
                 r.end.void_ratio_chamber);
    completed_.push_back(stage_json(r));
    if (!stage.save_state.empty()) save(dir_ + "/" + stage.save_state);
    write_summary(seconds_since(start));
    write_checkpoint(i + 1, nullptr);  // at every stage end
  }
  series_->flush();
  write_summary(seconds_since(start));
  write_manifest(seconds_since(start));
  return 0;
}

// ---------------------------------------------------------------------------------------------
// Checkpoints: the model state plus a run block (stage index and runtime, finished stages, the
// second-order-work window start, the size of series.csv), written atomically, the last few kept.

namespace {
constexpr std::uint32_t kRunBlockVersion = 1;

std::vector<std::string> checkpoints_newest_first(const std::string& dir) {
  std::vector<std::string> files;
  std::error_code ec;
  for (const auto& e : std::filesystem::directory_iterator(dir + "/checkpoints", ec))
    if (e.path().extension() == ".state") files.push_back(e.path().string());
  std::sort(files.begin(), files.end(), std::greater<>());  // step-NNNNNNNNNNNN.state: names sort by step
  return files;
}
}  // namespace

std::string TriaxialTest::write_checkpoint(std::size_t next_stage, const StageRuntime* runtime) {
  BinaryWriter w;
  w.vec(lab.serialize());
  w.pod(kRunBlockVersion);
  w.pod<std::uint64_t>(next_stage);
  w.pod<std::uint8_t>(runtime != nullptr);
  if (runtime) w.pod(*runtime);
  w.str(nlohmann::json(completed_).dump());
  w.str(nlohmann::json(warnings_).dump());
  w.str(preparation_report_.dump());
  w.pod<std::uint8_t>(have_snapshot_);
  w.vec(last_snapshot_.contact_key); w.vec(last_snapshot_.contact_force); w.vec(last_snapshot_.contact_branch);
  w.vec(last_snapshot_.wall_key); w.vec(last_snapshot_.wall_force); w.vec(last_snapshot_.position);
  w.vec(last_snapshot_.resultant); w.pod(last_snapshot_.time); w.pod(last_snapshot_.step);
  w.pod(last_row_.height); w.pod(last_row_.radius);
  for (int i = 0; i < 9; ++i) w.pod(last_row_.stress_contacts.data()[i]);
  w.pod(last_row_.contacts.mean); w.pod(last_row_.contacts.deviator);
  w.pod<std::uint64_t>(series_->bytes_written());
  w.pod<std::uint8_t>(vtk_ != nullptr);
  if (vtk_) {
    w.vec(vtk_->reference());
    std::vector<double> times;
    std::vector<std::int32_t> indices;
    for (const auto& [t, i] : vtk_->snapshots()) times.push_back(t), indices.push_back(i);
    w.vec(times);
    w.vec(indices);
  }
  std::error_code ec;
  std::filesystem::create_directories(dir_ + "/checkpoints", ec);
  const std::string path = fmt::format("{}/checkpoints/step-{:012d}.state", dir_, sim.step);
  save_state(path, sim, w.bytes());
  const auto files = checkpoints_newest_first(dir_);
  for (std::size_t k = static_cast<std::size_t>(spec_.checkpoints_kept); k < files.size(); ++k)
    std::filesystem::remove(files[k], ec);
  last_checkpoint_ = Clock::now();
  return path;
}

std::size_t TriaxialTest::restore_checkpoint(const std::vector<char>& block, std::optional<StageRuntime>& runtime) {
  BinaryReader r(block.data(), block.size());
  lab = LabState::deserialize(r.vec<char>());
  if (r.pod<std::uint32_t>() != kRunBlockVersion) throw std::runtime_error("unsupported checkpoint run block");
  const auto next_stage = static_cast<std::size_t>(r.pod<std::uint64_t>());
  runtime.reset();
  if (r.pod<std::uint8_t>()) runtime = r.pod<StageRuntime>();
  completed_ = nlohmann::json::parse(r.str()).get<std::vector<nlohmann::json>>();
  warnings_ = nlohmann::json::parse(r.str()).get<std::vector<std::string>>();
  preparation_report_ = nlohmann::json::parse(r.str());
  have_snapshot_ = r.pod<std::uint8_t>();
  last_snapshot_.contact_key = r.vec<std::uint64_t>(); last_snapshot_.contact_force = r.vec<Vec3>();
  last_snapshot_.contact_branch = r.vec<Vec3>(); last_snapshot_.wall_key = r.vec<std::uint64_t>();
  last_snapshot_.wall_force = r.vec<Vec3>(); last_snapshot_.position = r.vec<Vec3>();
  last_snapshot_.resultant = r.vec<Vec3>(); last_snapshot_.time = r.pod<double>();
  last_snapshot_.step = r.pod<std::uint64_t>();
  last_row_.height = r.pod<double>(); last_row_.radius = r.pod<double>();
  for (int i = 0; i < 9; ++i) last_row_.stress_contacts.data()[i] = r.pod<double>();
  last_row_.contacts.mean = r.pod<double>(); last_row_.contacts.deviator = r.pod<double>();
  checkpoint_series_bytes_ = r.pod<std::uint64_t>();
  if (r.pod<std::uint8_t>()) {
    std::vector<Vec3> reference = r.vec<Vec3>();
    const auto times = r.vec<double>();
    const auto indices = r.vec<std::int32_t>();
    std::vector<std::pair<double, int>> snapshots;
    for (std::size_t k = 0; k < times.size() && k < indices.size(); ++k) snapshots.push_back({times[k], indices[k]});
    vtk_ = std::make_unique<VtkSeries>(dir_, std::move(reference));
    vtk_->set_snapshots(std::move(snapshots));
  }
  return next_stage;
}

int TriaxialTest::resume(const std::string& directory, bool quiet) {
  const auto start = Clock::now();
  const std::string protocol = directory + "/protocol.toml";
  if (!std::filesystem::exists(protocol))
    throw std::runtime_error(fmt::format("{}: no protocol.toml — not a grainlab protocol run directory", directory));
  TriaxialTest test(load_protocol(protocol), directory);
  test.quiet = quiet;
  const auto files = checkpoints_newest_first(directory);
  if (files.empty()) throw std::runtime_error(fmt::format("{}: no checkpoint to resume from", directory));
  for (const std::string& file : files) {
    std::vector<char> block;
    std::optional<StageRuntime> runtime;
    std::size_t next_stage = 0;
    try {
      load_state(file, test.sim, block);
      next_stage = test.restore_checkpoint(block, runtime);
    } catch (const std::exception& e) {
      fmt::print(stderr, "warning: {}; trying an older checkpoint\n", e.what());
      continue;
    }
    if (test.spec_.threads > 0) omp_set_num_threads(test.spec_.threads);
    test.series_ = std::make_unique<SeriesWriter>(directory + "/series.csv", test.checkpoint_series_bytes_);
    if (!quiet) fmt::print("resuming {} from {} (step {}, stage {})\n", directory, file, test.sim.step, next_stage + 1);
    return test.run_stages(next_stage, runtime ? &*runtime : nullptr, start);
  }
  throw std::runtime_error(fmt::format("{}: no valid checkpoint (all {} unreadable)", directory, files.size()));
}

}  // namespace grainlab
