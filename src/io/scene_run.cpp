#include "io/scene_run.hpp"

#include <chrono>
#include <fmt/format.h>
#include <stdexcept>

#include "io/run_directory.hpp"
#include "io/run_output.hpp"
#include "io/scene_loader.hpp"
#include "util/interrupt.hpp"

namespace grainlab {

int run_scene_file(const std::string& file, const std::string& out_dir, bool overwrite) {
  Scene scene = load_scene(file);
  const NewRunDirectory directory = open_new_run_directory(out_dir, overwrite);  // locked until the end
  Simulation& sim = scene.simulation;
  fmt::print("grainlab {}: scene {} — {} particles, {} walls, {} steps\n", GRAINLAB_VERSION, file, sim.particles.size(),
             sim.walls.size(), scene.steps);
  fmt::print("{}", scene_time_step_text(scene));
  SceneOutput output(scene, out_dir);
  const auto start = std::chrono::steady_clock::now();
  output.write(sim);
  for (std::uint64_t s = 0; s < scene.steps; ++s) {
    sim.advance();
    const int signal = interrupt_signal().load();
    if (sim.step % scene.output.every == 0 || s + 1 == scene.steps || signal) {
      if (const std::string problem = sim.check_health(); !problem.empty())
        throw std::runtime_error("the simulation blew up at " + problem);
      output.write(sim);
    }
    if (signal) {  // the step is done and written: flush the outputs, write the manifest, stop
      output.finish(sim, std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count(), signal);
      throw Interrupted{signal, "",
                        fmt::format("at step {} of {}: outputs flushed and manifest.json written in {} (a scene run "
                                    "cannot be resumed)", sim.step, scene.steps, out_dir)};
    }
  }
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  output.finish(sim, seconds);
  fmt::print("done: {} steps in {:.2f} s, {} neighbour builds; outputs in {}\n", sim.step, seconds,
             sim.neighbors.build_count, out_dir);
  return 0;
}

}  // namespace grainlab
