#include "lab/cyclic_law.hpp"

#include <algorithm>
#include <cmath>
#include <fmt/format.h>

namespace grainlab {

namespace {
constexpr double kPa = 1e3;

void start_cycle(CycleState& c, const BoundaryReading& r) {
  c.current = CycleRecord{};
  c.current.cycle = c.done.size() + 1;
  c.current.start_step = r.step;
  c.current.q_max = c.current.q_min = r.deviator_stress();
  c.current.strain_max = c.current.strain_min = r.stage_axial_strain;
  c.reversals_at_cycle_start = c.reversals;
}

void finish_record(CycleRecord& rec, const BoundaryReading& r) {
  rec.end_step = r.step;
  rec.end_time = r.time;
  rec.mean_stress_end = r.mean_stress();
  rec.volumetric_strain_end = r.stage_volumetric_strain;
}
}  // namespace

double CycleRecord::secant_modulus() const {
  const double de = strain_max - strain_min;
  return de > 0 ? (q_max - q_min) / de : NAN;
}

double CycleRecord::damping_ratio() const {
  const double w = 0.5 * M_PI * (q_max - q_min) * (strain_max - strain_min);  // 4 pi x 1/2 q_sa eps_sa
  return w > 0 ? std::abs(loop_area) / w : NAN;
}

void advance_cycle(const StageSpec& stage, CycleState& c, const BoundaryReading& r) {
  const CyclicSpec& spec = stage.cyclic;
  const double q = r.deviator_stress(), e = r.stage_axial_strain;
  if (!c.started) {
    c.started = true;
    start_cycle(c, r);
  } else {
    // Trapezoidal rule over the step: the loop's area in the q - eps_a plane.
    c.current.loop_area += 0.5 * (q + c.last.deviator_stress()) * (e - c.last.stage_axial_strain);
    c.current.q_max = std::max(c.current.q_max, q), c.current.q_min = std::min(c.current.q_min, q);
    c.current.strain_max = std::max(c.current.strain_max, e), c.current.strain_min = std::min(c.current.strain_min, e);
  }
  c.last = r;
  const bool stress = spec.control == CyclicControl::stress;
  const double x = stress ? q : e;  // the controlled quantity
  const double upper = stress ? spec.q_max : spec.axial_strain_amplitude;
  const double lower = stress ? spec.q_min : -spec.axial_strain_amplitude;
  if (c.direction > 0 && x >= upper) {
    c.direction = -1;
    ++c.reversals;
  } else if (c.direction < 0 && x <= lower) {
    c.direction = 1;
    ++c.reversals;
  }
  // Back at the centre on the way up after an upper and a lower reversal: the cycle is closed.
  if (c.direction > 0 && c.reversals >= c.reversals_at_cycle_start + 2 && x >= 0.5 * (upper + lower)) {
    finish_record(c.current, r);
    c.done.push_back(c.current);
    start_cycle(c, r);
  }
}

std::string cyclic_stop_reason(const StageSpec& stage, const CycleState& c) {
  const StopConditions& stop = stage.stop;
  if (stop.cycles && c.done.size() >= *stop.cycles) return fmt::format("{} cycles done", c.done.size());
  if (stop.double_amplitude_strain && c.started && c.current.double_amplitude_strain() >= *stop.double_amplitude_strain)
    return fmt::format("liquefaction: double-amplitude axial strain {:.2f} % in cycle {}",
                       100 * c.current.double_amplitude_strain(), c.current.cycle);
  return "";
}

CycleRecord partial_cycle(const CycleState& c) {
  CycleRecord rec = c.current;
  rec.complete = false;
  finish_record(rec, c.last);
  return rec;
}

// ---------------------------------------------------------------------------------------------
// The table: one declaration per column (name with its unit, value).

namespace {
struct CycleColumn {
  const char* name;
  double (*value)(const CycleRecord& r, double p0, bool undrained);
  bool integer = false;
};

constexpr CycleColumn kColumns[] = {
    {"cycle", [](const CycleRecord& r, double, bool) { return double(r.cycle); }, true},
    {"complete", [](const CycleRecord& r, double, bool) { return r.complete ? 1.0 : 0.0; }, true},
    {"start_step", [](const CycleRecord& r, double, bool) { return double(r.start_step); }, true},
    {"end_step", [](const CycleRecord& r, double, bool) { return double(r.end_step); }, true},
    {"end_time_s", [](const CycleRecord& r, double, bool) { return r.end_time; }},
    {"q_max_kPa", [](const CycleRecord& r, double, bool) { return r.q_max / kPa; }},
    {"q_min_kPa", [](const CycleRecord& r, double, bool) { return r.q_min / kPa; }},
    {"axial_strain_max", [](const CycleRecord& r, double, bool) { return r.strain_max; }},
    {"axial_strain_min", [](const CycleRecord& r, double, bool) { return r.strain_min; }},
    // Single amplitude eps_sa = (max - min)/2 and double amplitude DA = max - min.
    {"axial_strain_amplitude", [](const CycleRecord& r, double, bool) { return 0.5 * r.double_amplitude_strain(); }},
    {"axial_strain_double_amplitude", [](const CycleRecord& r, double, bool) { return r.double_amplitude_strain(); }},
    {"p_end_kPa", [](const CycleRecord& r, double, bool) { return r.mean_stress_end / kPa; }},
    // r_u = 1 - p'/p'0: the excess pore pressure of a constant-volume (undrained) test over p'0.
    {"pore_pressure_ratio",
     [](const CycleRecord& r, double p0, bool undrained) { return undrained ? 1.0 - r.mean_stress_end / p0 : NAN; }},
    {"volumetric_strain_end", [](const CycleRecord& r, double, bool) { return r.volumetric_strain_end; }},
    {"secant_modulus_MPa", [](const CycleRecord& r, double, bool) { return r.secant_modulus() / 1e6; }},
    {"damping_ratio", [](const CycleRecord& r, double, bool) { return r.damping_ratio(); }},
    {"loop_area_kJ_m3", [](const CycleRecord& r, double, bool) { return r.loop_area / kPa; }},
};
}  // namespace

nlohmann::json cycle_json(const std::string& stage, const CycleRecord& r, double p0, bool undrained) {
  nlohmann::json j{{"stage", stage}};
  for (const CycleColumn& c : kColumns) {
    const double v = c.value(r, p0, undrained);
    j[c.name] = !std::isfinite(v) ? nlohmann::json()  // JSON has no NaN: null
                : c.integer        ? nlohmann::json(static_cast<std::uint64_t>(v))
                                   : nlohmann::json(v);
  }
  return j;
}

std::string cycle_table_csv(const std::vector<nlohmann::json>& rows) {
  std::string out = "stage";
  for (const CycleColumn& c : kColumns) out += fmt::format(",{}", c.name);
  out += "\n";
  for (const nlohmann::json& row : rows) {
    out += row.value("stage", "");
    for (const CycleColumn& c : kColumns) {
      const nlohmann::json& v = row.at(c.name);
      out += v.is_null()            ? std::string(",nan")
             : v.is_number_integer() ? fmt::format(",{}", v.get<std::uint64_t>())
                                     : fmt::format(",{:.10g}", v.get<double>());
    }
    out += "\n";
  }
  return out;
}

}  // namespace grainlab
