#include "io/scene_loader.hpp"

#include <cmath>
#include <fmt/format.h>
#include <map>

#include "io/material_reader.hpp"

namespace grainlab {

namespace {
constexpr double kMaxSceneSteps = 1e12;  // a run longer than this is a mistake (years at 1e4 steps/s)
}  // namespace

void read_simulation_settings(TableReader& t, Settings& s) {
  s.time_step = t.number("time_step");
  t.require_positive("time_step", s.time_step);
  s.local_damping = t.number("local_damping", 0.0);
  t.require_range("local_damping", s.local_damping, 0.0, 1.0, false, true);
  s.gravity = t.vec3("gravity", Vec3{});
  s.contact_law = t.choice("contact_law", {"hertz_mindlin", "linear_spring"}, "hertz_mindlin") == "hertz_mindlin"
                      ? ContactLaw::hertz_mindlin
                      : ContactLaw::linear_spring;
  const std::string convention =
      t.choice("wall_convention", {"elastic_half_space", "rigid", "mirror_sphere"}, "elastic_half_space");
  s.wall_convention = convention == "elastic_half_space" ? WallConvention::elastic_half_space
                      : convention == "rigid"            ? WallConvention::rigid
                                                         : WallConvention::mirror_sphere;
  s.skin = t.number("skin", -1.0);  // negative = default, set from the particle sizes
  if (t.has("skin")) t.require_non_negative("skin", s.skin);
  s.threads = static_cast<int>(t.integer_in("threads", 0, 0, kMaxThreads));
  s.parallel_min_particles = static_cast<std::size_t>(
      t.integer_in("parallel_min_particles", static_cast<std::int64_t>(s.parallel_min_particles), 0, 1ll << 40));
  const std::int64_t sort_every = t.integer("sort_every", static_cast<std::int64_t>(s.sort_every));
  if (sort_every < 0) t.fail("sort_every", "must be >= 0 (0 = never sort)");
  s.sort_every = static_cast<std::uint64_t>(sort_every);
}

namespace {

std::uint8_t parse_blocked_dofs(TableReader& t) {
  const std::string s = t.string("blocked_dofs", "");
  std::uint8_t flags = 0;
  for (char c : s) {
    switch (c) {
      case 'x': flags |= kBlockX; break;
      case 'y': flags |= kBlockY; break;
      case 'z': flags |= kBlockZ; break;
      case 'X': flags |= kBlockSpinX; break;
      case 'Y': flags |= kBlockSpinY; break;
      case 'Z': flags |= kBlockSpinZ; break;
      default: t.fail("blocked_dofs", fmt::format("unknown degree of freedom '{}' (use x y z for translation, X Y Z for rotation)", c));
    }
  }
  return flags;
}

Wall read_wall(TableReader& t, const std::map<std::string, std::uint16_t>& material_index, std::size_t index) {
  Wall w;
  const std::string type = t.choice("type", {"plane", "cylinder"}, "plane");
  w.name = t.label("name", fmt::format("wall{}", index));
  const std::string mat = t.string("material");
  auto it = material_index.find(mat);
  if (it == material_index.end()) t.fail("material", fmt::format("unknown material \"{}\"", mat));
  w.material = it->second;
  if (type == "plane") {
    w.type = WallType::plane;
    w.point = t.vec3("point");
    const Vec3 n = t.vec3("normal");
    if (norm(n) == 0.0) t.fail("normal", "must be a non-zero vector");
    w.normal = n * (1.0 / norm(n));
    w.normal_velocity = t.number("velocity", 0.0);
  } else {
    w.type = WallType::cylinder;
    std::vector<double> axis{0.0, 0.0};
    if (t.has("axis")) axis = t.numbers("axis");
    if (axis.size() != 2) t.fail("axis", "must be [x, y], the point where the z-parallel axis crosses z = 0");
    w.axis_x = axis[0];
    w.axis_y = axis[1];
    w.radius = t.number("radius");
    t.require_positive("radius", w.radius);
    w.radius_rate = t.number("radius_rate", 0.0);
    w.z_min = t.number("z_min", -INFINITY);
    w.z_max = t.number("z_max", INFINITY);
    if (t.has("z_min") && t.has("z_max") && !(w.z_max > w.z_min)) t.fail("z_max", "must be > z_min");
  }
  t.reject_unknown_keys();
  return w;
}

}  // namespace

Scene load_scene(const std::string& file) {
  const toml::table root_table = parse_toml_file(file);
  TableReader root(root_table, file, "");
  Scene scene;
  scene.file = file;
  Simulation& sim = scene.simulation;

  auto sim_table = root.table("simulation");
  if (!sim_table) root.fail("simulation", "missing required table [simulation]");
  read_simulation_settings(*sim_table, sim.settings);
  const bool has_duration = sim_table->has("duration"), has_steps = sim_table->has("steps");
  if (has_duration == has_steps) sim_table->fail(has_steps ? "steps" : "duration", "give exactly one of 'duration' (s) or 'steps'");
  if (has_duration) {
    const double duration = sim_table->number("duration");
    sim_table->require_positive("duration", duration);
    const double steps = duration / sim.settings.time_step;
    if (!(steps <= kMaxSceneSteps))
      sim_table->fail("duration", fmt::format("{} s at a time step of {} s is {:.3g} steps, more than the limit {:.0e}",
                                              duration, sim.settings.time_step, steps, kMaxSceneSteps));
    if (!(steps >= 0.5))
      sim_table->fail("duration", fmt::format("{} s is shorter than half the time step {} s: no step would run", duration,
                                              sim.settings.time_step));
    scene.steps = static_cast<std::uint64_t>(std::llround(steps));
  } else {
    const std::int64_t steps = sim_table->integer("steps");
    if (steps <= 0) sim_table->fail("steps", fmt::format("must be > 0 (got {})", steps));
    if (static_cast<double>(steps) > kMaxSceneSteps)
      sim_table->fail("steps", fmt::format("{} steps is more than the limit {:.0e}", steps, kMaxSceneSteps));
    scene.steps = static_cast<std::uint64_t>(steps);
  }
  scene.allow_supercritical_time_step = sim_table->boolean("allow_supercritical_time_step", false);
  sim_table->reject_unknown_keys();

  std::map<std::string, std::uint16_t> material_index;
  auto material_tables = root.tables("materials");
  if (material_tables.empty()) root.fail("materials", "missing required array [[materials]] (at least one)");
  for (auto& mt : material_tables) {
    Material m = read_material(mt, sim.settings.contact_law);
    if (material_index.count(m.name)) mt.fail("name", fmt::format("duplicate material name \"{}\"", m.name));
    material_index[m.name] = static_cast<std::uint16_t>(sim.materials.size());
    sim.materials.push_back(m);
  }

  auto particle_tables = root.tables("particles");
  if (particle_tables.empty()) root.fail("particles", "missing required array [[particles]] (at least one)");
  double min_radius = INFINITY;
  for (auto& pt : particle_tables) {
    const Vec3 x = pt.vec3("position");
    const double r = pt.number("radius");
    pt.require_positive("radius", r);
    min_radius = std::min(min_radius, r);
    const Vec3 v = pt.vec3("velocity", Vec3{});
    const Vec3 w = pt.vec3("angular_velocity", Vec3{});
    const std::string mat = pt.string("material");
    auto it = material_index.find(mat);
    if (it == material_index.end()) pt.fail("material", fmt::format("unknown material \"{}\"", mat));
    const Vec3 f = pt.vec3("applied_force", Vec3{});
    const std::uint8_t blocked = parse_blocked_dofs(pt);
    pt.reject_unknown_keys();
    sim.particles.add(x, r, v, w, it->second, sim.materials[it->second].density, f, blocked);
  }

  std::size_t wall_index = 0;
  for (auto& wt : root.tables("walls")) sim.walls.push_back(read_wall(wt, material_index, wall_index++));
  // Every particle starts inside every wall: on the side a plane's normal points to, inside a
  // cylinder over its axial extent (it may touch or overlap the wall).
  for (std::size_t i = 0; i < sim.particles.size(); ++i) {
    const Vec3 x = sim.particles.position[i];
    for (const Wall& w : sim.walls) {
      if (w.type == WallType::plane) {
        const double d = dot(x - w.point, w.normal);
        if (d < 0)
          particle_tables[i].fail("position", fmt::format("the centre is outside wall '{}': {:.4g} m behind the plane "
                                                          "(particles start on the side its normal points to)",
                                                          w.name, -d));
      } else if (x.z >= w.z_min && x.z <= w.z_max) {
        const double r = std::hypot(x.x - w.axis_x, x.y - w.axis_y);
        if (r > w.radius)
          particle_tables[i].fail("position", fmt::format("the centre is outside cylinder wall '{}': {:.4g} m from its "
                                                          "axis, radius {:.4g} m",
                                                          w.name, r, w.radius));
      }
    }
  }

  if (auto out = root.table("output")) {
    const std::int64_t every = out->integer("every", 1000);
    if (every <= 0) out->fail("every", fmt::format("must be > 0 steps (got {})", every));
    scene.output.every = static_cast<std::uint64_t>(every);
    scene.output.particles = out->boolean("particles", true);
    scene.output.contacts = out->boolean("contacts", true);
    out->reject_unknown_keys();
  }
  root.reject_unknown_keys();

  // Default skin: 10% of the smallest radius (quasi-static motion; LAMMPS uses a fixed distance).
  if (sim.settings.skin < 0) sim.settings.skin = 0.1 * min_radius;

  sim.initialize();
  scene.time_step_estimate = estimate_time_step(sim);
  const double critical = scene.time_step_estimate.critical();
  if (sim.settings.time_step > critical && !scene.allow_supercritical_time_step)
    sim_table->fail("time_step", fmt::format("{:.4g} s exceeds the critical time step {:.4g} s ({}); reduce it or set "
                                             "simulation.allow_supercritical_time_step = true",
                                             sim.settings.time_step, critical,
                                             sim.settings.contact_law == ContactLaw::hertz_mindlin
                                                 ? "Rayleigh step of the smallest particle"
                                                 : "sqrt(m_min/k_n)"));
  return scene;
}

std::string scene_time_step_text(const Scene& scene) {
  const auto& e = scene.time_step_estimate;
  return fmt::format("time step {:.4g} s; critical: Rayleigh {} , stiffness {} , linear {}\n",
                     scene.simulation.settings.time_step, e.rayleigh > 0 ? fmt::format("{:.4g} s", e.rayleigh) : "n/a",
                     e.stiffness > 0 ? fmt::format("{:.4g} s", e.stiffness) : "n/a (no contacts yet)",
                     e.linear > 0 ? fmt::format("{:.4g} s", e.linear) : "n/a");
}

}  // namespace grainlab
