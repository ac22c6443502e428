#include "lab/checkpoint.hpp"

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <fmt/format.h>

namespace grainlab {

namespace {

void write_point(BinaryWriter& w, const StatePoint& p) {
  w.pod<std::uint8_t>(p.found);
  w.pod(p.time); w.pod(p.p); w.pod(p.q); w.pod(p.eta); w.pod(p.void_ratio); w.pod(p.coordination);
  w.pod(p.axial_strain); w.pod(p.step);
}

StatePoint read_point(BinaryReader& r) {
  StatePoint p;
  p.found = r.pod<std::uint8_t>() != 0;
  p.time = r.pod<double>(); p.p = r.pod<double>(); p.q = r.pod<double>(); p.eta = r.pod<double>();
  p.void_ratio = r.pod<double>(); p.coordination = r.pod<double>(); p.axial_strain = r.pod<double>();
  p.step = r.pod<std::uint64_t>();
  return p;
}

void write_reading(BinaryWriter& w, const BoundaryReading& r) {
  w.pod(r.axial_stress); w.pod(r.lateral_stress); w.pod(r.stage_axial_strain); w.pod(r.stage_volumetric_strain);
  w.pod(r.stage_time); w.pod(r.time); w.pod(r.step);
}

BoundaryReading read_reading(BinaryReader& r) {
  BoundaryReading b;
  b.axial_stress = r.pod<double>(); b.lateral_stress = r.pod<double>(); b.stage_axial_strain = r.pod<double>();
  b.stage_volumetric_strain = r.pod<double>(); b.stage_time = r.pod<double>(); b.time = r.pod<double>();
  b.step = r.pod<std::uint64_t>();
  return b;
}

void write_cycle(BinaryWriter& w, const CycleRecord& c) {
  w.pod(c.cycle); w.pod<std::uint8_t>(c.complete); w.pod(c.start_step); w.pod(c.end_step); w.pod(c.end_time);
  w.pod(c.q_max); w.pod(c.q_min); w.pod(c.strain_max); w.pod(c.strain_min); w.pod(c.loop_area);
  w.pod(c.mean_stress_end); w.pod(c.volumetric_strain_end);
}

CycleRecord read_cycle(BinaryReader& r) {
  CycleRecord c;
  c.cycle = r.pod<std::uint64_t>(); c.complete = r.pod<std::uint8_t>() != 0; c.start_step = r.pod<std::uint64_t>();
  c.end_step = r.pod<std::uint64_t>();
  c.end_time = r.pod<double>(); c.q_max = r.pod<double>(); c.q_min = r.pod<double>();
  c.strain_max = r.pod<double>(); c.strain_min = r.pod<double>(); c.loop_area = r.pod<double>();
  c.mean_stress_end = r.pod<double>(); c.volumetric_strain_end = r.pod<double>();
  return c;
}

void write_cycle_state(BinaryWriter& w, const CycleState& c) {
  w.pod<std::int32_t>(c.direction); w.pod(c.reversals); w.pod(c.reversals_at_cycle_start);
  w.pod<std::uint8_t>(c.started);
  write_reading(w, c.last);
  write_cycle(w, c.current);
  w.pod<std::uint64_t>(c.done.size());
  for (const CycleRecord& d : c.done) write_cycle(w, d);
}

CycleState read_cycle_state(BinaryReader& r) {
  CycleState c;
  c.direction = r.pod<std::int32_t>(); c.reversals = r.pod<std::uint64_t>();
  c.reversals_at_cycle_start = r.pod<std::uint64_t>(); c.started = r.pod<std::uint8_t>() != 0;
  c.last = read_reading(r);
  c.current = read_cycle(r);
  const auto n = r.pod<std::uint64_t>();
  for (std::uint64_t k = 0; k < n; ++k) c.done.push_back(read_cycle(r));
  return c;
}

}  // namespace

void write_stage_state(BinaryWriter& w, const StageState& s) {
  w.pod(s.start_time); w.pod(s.start_step); w.pod(s.start_height); w.pod(s.start_volume);
  w.pod(s.references.mean_stress); w.pod(s.references.confining_stress); w.pod(s.references.held_q);
  w.pod(s.references.mean_target);
  w.pod(s.last_strain); w.pod(s.last_time);
  w.pod<std::int32_t>(s.calm_checks);
  w.pod<std::uint8_t>(s.warned_inertia);
  write_point(w, s.start);
  write_cycle_state(w, s.cycle);
  w.pod<std::uint64_t>(s.onset_rows.size());
  for (const OnsetRow& o : s.onset_rows) {
    w.pod(o.mean_stress); w.pod(o.deviator_stress); w.pod(o.axial_strain); w.pod(o.time); w.pod(o.w2);
    w.pod(o.w2_scale);
    write_point(w, o.point);
  }
}

StageState read_stage_state(BinaryReader& r) {
  StageState s;
  s.start_time = r.pod<double>(); s.start_step = r.pod<std::uint64_t>();
  s.start_height = r.pod<double>(); s.start_volume = r.pod<double>();
  s.references.mean_stress = r.pod<double>(); s.references.confining_stress = r.pod<double>();
  s.references.held_q = r.pod<double>(); s.references.mean_target = r.pod<double>();
  s.last_strain = r.pod<double>(); s.last_time = r.pod<double>();
  s.calm_checks = r.pod<std::int32_t>();
  s.warned_inertia = r.pod<std::uint8_t>() != 0;
  s.start = read_point(r);
  s.cycle = read_cycle_state(r);
  const auto rows = r.pod<std::uint64_t>();
  for (std::uint64_t k = 0; k < rows; ++k) {
    OnsetRow o;
    o.mean_stress = r.pod<double>(); o.deviator_stress = r.pod<double>(); o.axial_strain = r.pod<double>();
    o.time = r.pod<double>(); o.w2 = r.pod<double>(); o.w2_scale = r.pod<double>();
    o.point = read_point(r);
    s.onset_rows.push_back(o);
  }
  return s;
}

void write_work_snapshot(BinaryWriter& w, const WorkSnapshot& s) {
  w.vec(s.contact_key); w.vec(s.contact_force); w.vec(s.contact_branch);
  w.vec(s.wall_key); w.vec(s.wall_force); w.vec(s.position); w.vec(s.resultant);
  w.pod(s.time); w.pod(s.step);
}

WorkSnapshot read_work_snapshot(BinaryReader& r) {
  WorkSnapshot s;
  s.contact_key = r.vec<std::uint64_t>(); s.contact_force = r.vec<Vec3>(); s.contact_branch = r.vec<Vec3>();
  s.wall_key = r.vec<std::uint64_t>(); s.wall_force = r.vec<Vec3>(); s.position = r.vec<Vec3>();
  s.resultant = r.vec<Vec3>(); s.time = r.pod<double>(); s.step = r.pod<std::uint64_t>();
  return s;
}

std::vector<std::string> checkpoints_newest_first(const std::string& dir) {
  std::vector<std::string> files;
  std::error_code ec;
  for (const auto& e : std::filesystem::directory_iterator(dir + "/checkpoints", ec))
    if (e.path().extension() == ".state" && e.path().filename().string().rfind("step-", 0) == 0)
      files.push_back(e.path().string());
  std::sort(files.begin(), files.end(), std::greater<>());  // step-NNNNNNNNNNNN.state: names sort by step
  return files;
}

std::string checkpoint_path(const std::string& dir, std::uint64_t step) {
  return fmt::format("{}/checkpoints/step-{:012d}.state", dir, step);
}

std::string preparation_checkpoint_path(const std::string& dir) { return dir + "/checkpoints/preparation.state"; }

std::string preparation_progress_path(const std::string& dir) { return dir + "/checkpoints/preparation-progress.state"; }

std::string preparation_trial_path(const std::string& dir, std::size_t trial) {
  return fmt::format("{}/checkpoints/preparation-trial-{:03d}.state", dir, trial);
}

void remove_preparation_checkpoints(const std::string& dir, const std::vector<std::string>& keep) {
  std::error_code ec;
  std::vector<std::filesystem::path> files;
  for (const auto& e : std::filesystem::directory_iterator(dir + "/checkpoints", ec))
    if (e.path().filename().string().rfind("preparation", 0) == 0 &&
        std::none_of(keep.begin(), keep.end(), [&](const std::string& k) {
          return e.path().string() == k || e.path().string() == run_record_path(k);  // a kept file and its run record
        }))
      files.push_back(e.path());
  for (const auto& f : files) std::filesystem::remove(f, ec);
}

void prune_checkpoints(const std::string& dir, int kept) {
  const auto files = checkpoints_newest_first(dir);
  std::error_code ec;
  for (std::size_t k = static_cast<std::size_t>(kept); k < files.size(); ++k) {
    std::filesystem::remove(files[k], ec);
    std::filesystem::remove(run_record_path(files[k]), ec);
  }
}

std::string run_record_path(const std::string& checkpoint_file) {
  const std::string stem = checkpoint_file.ends_with(".state") ? checkpoint_file.substr(0, checkpoint_file.size() - 6)
                                                              : checkpoint_file;
  return stem + ".run.json";
}

void write_run_record(const std::string& checkpoint_file, const nlohmann::json& record) {
  const std::string path = run_record_path(checkpoint_file), tmp = path + ".tmp";
  {
    std::ofstream out(tmp);
    out << record.dump() << "\n";
    out.flush();
    if (!out) throw std::runtime_error(fmt::format("cannot write {}", tmp));
  }
  std::filesystem::rename(tmp, path);
}

std::optional<nlohmann::json> read_run_record(const std::string& checkpoint_file) {
  std::ifstream in(run_record_path(checkpoint_file));
  if (!in) return std::nullopt;
  try {
    return nlohmann::json::parse(in);
  } catch (const nlohmann::json::exception&) {
    return std::nullopt;
  }
}

nlohmann::json take_key(nlohmann::json& doc, const std::string& key) {
  nlohmann::json taken;
  if (doc.is_object()) {
    if (doc.contains(key)) {
      taken[key] = doc[key];
      doc.erase(key);
    }
    for (auto& [k, v] : doc.items())
      if (v.is_structured())
        if (nlohmann::json t = take_key(v, key); !t.is_null()) taken[k] = std::move(t);
  } else if (doc.is_array()) {
    bool any = false;
    nlohmann::json list = nlohmann::json::array();
    for (auto& v : doc) {
      list.push_back(v.is_structured() ? take_key(v, key) : nlohmann::json());
      any = any || !list.back().is_null();
    }
    if (any) taken = std::move(list);
  }
  return taken;
}

void put_back_key(nlohmann::json& doc, const nlohmann::json& taken) {
  if (taken.is_object() && doc.is_object()) {
    for (const auto& [k, v] : taken.items()) {
      if (v.is_structured() && doc.contains(k)) put_back_key(doc[k], v);
      else doc[k] = v;
    }
  } else if (taken.is_array() && doc.is_array()) {
    for (std::size_t i = 0; i < taken.size() && i < doc.size(); ++i) put_back_key(doc[i], taken[i]);
  }
}

}  // namespace grainlab
