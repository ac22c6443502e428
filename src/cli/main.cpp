// grainlab command line: run, check (more subcommands arrive with the lab and analysis issues).
#include <CLI/CLI.hpp>
#include <chrono>
#include <fmt/format.h>

#include "io/run_output.hpp"
#include "io/scene_loader.hpp"

using namespace grainlab;

namespace {

void print_time_step(const Scene& scene) {
  const auto& e = scene.time_step_estimate;
  fmt::print("time step {:.4g} s; critical: Rayleigh {} , stiffness {} , linear {}\n", scene.simulation.settings.time_step,
             e.rayleigh > 0 ? fmt::format("{:.4g} s", e.rayleigh) : "n/a",
             e.stiffness > 0 ? fmt::format("{:.4g} s", e.stiffness) : "n/a (no contacts yet)",
             e.linear > 0 ? fmt::format("{:.4g} s", e.linear) : "n/a");
}

int run_scene(const std::string& file, const std::string& out_dir) {
  Scene scene = load_scene(file);
  Simulation& sim = scene.simulation;
  fmt::print("grainlab {}: scene {} — {} particles, {} walls, {} steps\n", GRAINLAB_VERSION, file, sim.particles.size(),
             sim.walls.size(), scene.steps);
  print_time_step(scene);
  SceneOutput output(scene, out_dir);
  const auto start = std::chrono::steady_clock::now();
  output.write(sim);
  for (std::uint64_t s = 0; s < scene.steps; ++s) {
    sim.advance();
    if (sim.step % scene.output.every == 0 || s + 1 == scene.steps) output.write(sim);
  }
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  output.finish(sim, seconds);
  fmt::print("done: {} steps in {:.2f} s, {} neighbour builds; outputs in {}\n", sim.step, seconds,
             sim.neighbors.build_count, out_dir);
  return 0;
}

int check_scene(const std::string& file) {
  Scene scene = load_scene(file);
  fmt::print("{}: valid scene — {} particles, {} walls, {} materials, {} steps ({:.4g} s simulated)\n", file,
             scene.simulation.particles.size(), scene.simulation.walls.size(), scene.simulation.materials.size(),
             scene.steps, scene.steps * scene.simulation.settings.time_step);
  print_time_step(scene);
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"grainlab — discrete element method for geomechanics laboratory tests"};
  app.require_subcommand(1);
  std::string file, out_dir;
  auto* run = app.add_subcommand("run", "run a scene or protocol (TOML)");
  run->add_option("input", file, "input TOML file")->required();
  run->add_option("-o,--output", out_dir, "output directory")->required();
  auto* check = app.add_subcommand("check", "validate an input file without running it");
  check->add_option("input", file, "input TOML file")->required();
  CLI11_PARSE(app, argc, argv);
  try {
    if (run->parsed()) return run_scene(file, out_dir);
    if (check->parsed()) return check_scene(file);
  } catch (const ConfigError& e) {
    fmt::print(stderr, "error: {}\n", e.what());
    return 2;
  } catch (const std::exception& e) {
    fmt::print(stderr, "error: {}\n", e.what());
    return 1;
  }
  return 0;
}
