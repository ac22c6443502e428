#include "io/run_output.hpp"

#include "util/build_info.hpp"
#include "util/host_info.hpp"
#include "util/simd_level.hpp"

#include "engine/contact_view.hpp"
#include "util/parallel.hpp"

#include <algorithm>
#include <numeric>


#include <cerrno>
#include <cstring>
#include <filesystem>
#include <fmt/format.h>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <stdexcept>

namespace grainlab {

CsvWriter::CsvWriter(const std::string& path, const std::string& header) : path_(path) {
  file_ = std::fopen(path.c_str(), "w");
  if (!file_) throw std::runtime_error(fmt::format("cannot write {}: {}", path, std::strerror(errno)));
  row(header);
}

std::unique_ptr<CsvWriter> CsvWriter::resume(const std::string& path, std::uint64_t keep_bytes) {
  std::error_code ec;
  const auto size = std::filesystem::file_size(path, ec);
  if (ec || size < keep_bytes)
    throw std::runtime_error(fmt::format("cannot resume {}: it is shorter than at the checkpoint ({} < {} bytes)", path,
                                         ec ? 0 : size, keep_bytes));
  std::filesystem::resize_file(path, keep_bytes, ec);
  if (ec) throw std::runtime_error(fmt::format("cannot truncate {}: {}", path, ec.message()));
  std::unique_ptr<CsvWriter> w(new CsvWriter());
  w->path_ = path;
  w->file_ = std::fopen(path.c_str(), "a");
  if (!w->file_) throw std::runtime_error(fmt::format("cannot append to {}: {}", path, std::strerror(errno)));
  return w;
}

std::uint64_t CsvWriter::bytes_written() {
  flush();
  const long pos = std::ftell(file_);
  if (pos < 0) throw std::runtime_error(fmt::format("cannot tell position in {}", path_));
  return static_cast<std::uint64_t>(pos);
}

CsvWriter::~CsvWriter() {
  if (file_) std::fclose(file_);
}

void CsvWriter::row(const std::string& line) {
  if (std::fputs(line.c_str(), file_) < 0 || std::fputc('\n', file_) == EOF)
    throw std::runtime_error(fmt::format("write to {} failed: {}", path_, std::strerror(errno)));
}

void CsvWriter::flush() {
  if (std::fflush(file_) != 0) throw std::runtime_error(fmt::format("write to {} failed: {}", path_, std::strerror(errno)));
}

SceneOutput::SceneOutput(const Scene& scene, const std::string& directory) : scene_(scene), directory_(directory) {
  std::error_code ec;
  std::filesystem::create_directories(directory, ec);
  if (ec) throw std::runtime_error(fmt::format("cannot create output directory {}: {}", directory, ec.message()));
  std::string series_header = "time_s,step,kinetic_energy_J,elastic_energy_J,total_energy_J,contacts,neighbor_builds";
  for (const Wall& w : scene.simulation.walls)
    series_header += fmt::format(",{0}_force_x_N,{0}_force_y_N,{0}_force_z_N,{0}_contacts", w.name);
  series_ = std::make_unique<CsvWriter>(directory + "/series.csv", series_header);
  if (scene.output.particles)
    particles_ = std::make_unique<CsvWriter>(
        directory + "/particles.csv",
        "step,time_s,id,material,radius_m,x_m,y_m,z_m,vx_m_s,vy_m_s,vz_m_s,wx_rad_s,wy_rad_s,wz_rad_s,fx_N,fy_N,fz_N");
  if (scene.output.contacts)
    contacts_ = std::make_unique<CsvWriter>(
        directory + "/contacts.csv",
        "step,time_s,kind,i,j,overlap_m,normal_force_N,tangential_force_x_N,tangential_force_y_N,tangential_force_z_N");
  walls_ = std::make_unique<CsvWriter>(
      directory + "/walls.csv",
      "step,time_s,wall,type,position_m,radius_m,force_x_N,force_y_N,force_z_N,contacts,stiffness_N_m");
}

void SceneOutput::write(const Simulation& sim) {
  const double ke = sim.kinetic_energy(), ee = sim.elastic_energy();
  std::string row = fmt::format("{:.10e},{},{:.10e},{:.10e},{:.10e},{},{}", sim.time, sim.step, ke, ee, ke + ee,
                                sim.contact_count(), sim.neighbors.build_count);
  for (const Wall& w : sim.walls)
    row += fmt::format(",{:.10e},{:.10e},{:.10e},{}", w.force.x, w.force.y, w.force.z, w.contact_count);
  series_->row(row);
  const Particles& p = sim.particles;
  if (particles_) {
    // Rows in id order (the arrays may be spatially sorted, Settings::sort_every).
    std::vector<std::size_t> by_id(p.size());
    std::iota(by_id.begin(), by_id.end(), std::size_t{0});
    std::stable_sort(by_id.begin(), by_id.end(), [&](std::size_t a, std::size_t b) { return p.id[a] < p.id[b]; });
    for (const std::size_t i : by_id)
      particles_->row(fmt::format("{},{:.10e},{},{},{:.10e},{:.10e},{:.10e},{:.10e},{:.10e},{:.10e},{:.10e},{:.10e},{:.10e},{:.10e},{:.10e},{:.10e},{:.10e}",
                                  sim.step, sim.time, p.id[i], sim.materials[p.material[i]].name, p.radius[i], p.position[i].x,
                                  p.position[i].y, p.position[i].z, p.velocity[i].x, p.velocity[i].y, p.velocity[i].z,
                                  p.angular_velocity[i].x, p.angular_velocity[i].y, p.angular_velocity[i].z,
                                  p.force[i].x, p.force[i].y, p.force[i].z));
  }
  if (contacts_) {
    const ContactView view(sim);
    view.for_each_pair([&](const PairContact& c) {
      const Vec3& ft = c.shear_force;
      contacts_->row(fmt::format("{},{:.10e},particle,{},{},{:.10e},{:.10e},{:.10e},{:.10e},{:.10e}", sim.step, sim.time,
                                 p.id[c.i], p.id[c.j], c.overlap, c.normal_force, ft.x, ft.y, ft.z));
    });
    view.for_each_wall_contact([&](const WallContact& c) {
      const Vec3& ft = c.shear_force;
      contacts_->row(fmt::format("{},{:.10e},wall,{},{},{:.10e},{:.10e},{:.10e},{:.10e},{:.10e}", sim.step, sim.time,
                                 p.id[c.particle], sim.walls[c.wall].name, c.overlap, c.normal_force, ft.x, ft.y, ft.z));
    });
  }
  for (const Wall& w : sim.walls) {
    const bool plane = w.type == WallType::plane;
    walls_->row(fmt::format("{},{:.10e},{},{},{:.10e},{:.10e},{:.10e},{:.10e},{:.10e},{},{:.10e}", sim.step, sim.time,
                            w.name, plane ? "plane" : "cylinder", plane ? dot(w.point, w.normal) : 0.0,
                            plane ? 0.0 : w.radius, w.force.x, w.force.y, w.force.z, w.contact_count, w.stiffness_sum));
  }
}

nlohmann::json manifest_base(const std::string& input_file, const Simulation& sim) {
  std::ifstream in(input_file);
  std::stringstream text;
  text << in.rdbuf();
  nlohmann::json m;
  m["program"] = "grainlab";
  m["version"] = GRAINLAB_VERSION;
  // The build that ran it, as `grainlab --version` says it (util/build_info.hpp).
  const BuildInfo build = build_info();
  m["build"] = {{"version", build.version},       {"commit", build.commit},
                {"compiler", build.compiler},     {"build_type", build.build_type},
                {"simd_levels", build.simd_levels}, {"simd_level", simd_level_name(simd_level())}};
  // The machine it ran on, so that every time in a report names its CPU (util/host_info.hpp).
  const HostInfo host = host_info();
  m["host"] = {{"cpu", host.cpu}, {"cpu_family", host.cpu_family}, {"cpu_model", host.cpu_model},
               {"cores", host.cores}, {"text", host_text(host)}};
  m["command"] = "run";
  m["input_file"] = input_file;
  m["input"] = text.str();
  m["time_step_s"] = sim.settings.time_step;
  m["threads"] = team_size(sim.settings.threads);    // the model's own thread count
  m["loop_threads"] = team_size(sim.loop_threads());  // the team its loops ran with (1 below parallel_min_particles)
  m["particles"] = sim.particles.size();
  m["steps"] = sim.step;
  return m;
}

void write_json(const std::string& path, const nlohmann::json& value) { write_text_file(path, value.dump(2) + "\n"); }

void write_text_file(const std::string& path, const std::string& text) {
  // Atomically (a temporary file renamed over the old one): a run stopped while writing never
  // leaves half a manifest, which resume reads.
  const std::string tmp = path + ".tmp";
  {
    std::ofstream out(tmp);
    out << text;
    out.flush();
    if (!out) throw std::runtime_error(fmt::format("cannot write {}", tmp));
  }
  std::error_code ec;
  std::filesystem::rename(tmp, path, ec);
  if (ec) throw std::runtime_error(fmt::format("cannot rename {} to {}: {}", tmp, path, ec.message()));
}

void SceneOutput::finish(const Simulation& sim, double wall_clock_seconds, int interrupted_by_signal) {
  series_->flush();
  if (particles_) particles_->flush();
  if (contacts_) contacts_->flush();
  walls_->flush();
  nlohmann::json m = manifest_base(scene_.file, sim);
  m["critical_time_step_s"] = {{"rayleigh", scene_.time_step_estimate.rayleigh},
                               {"stiffness", scene_.time_step_estimate.stiffness},
                               {"linear", scene_.time_step_estimate.linear}};
  m["simulated_time_s"] = sim.time;
  m["neighbor_builds"] = sim.neighbors.build_count;
  m["skin_m"] = sim.settings.skin;
  m["wall_clock_s"] = wall_clock_seconds;
  if (interrupted_by_signal) m["interrupted_by_signal"] = interrupted_by_signal;
  write_json(directory_ + "/manifest.json", m);
}

}  // namespace grainlab
