// `grainlab run` writes byte-identical output files with 1 and 2 threads (the parallel loops
// start at 2,048 particles; this scene has 2,744 and asks for them below the model's default
// parallel_min_particles).
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fmt/format.h>
#include <fstream>

#include "support/files.hpp"

using grainlab::test::read_file;

TEST(ThreadOutputs, OneAndTwoThreadsWriteIdenticalFiles) {
  const std::filesystem::path dir = grainlab::test::temp_folder("grainlab-thread-outputs");
  std::string scene = R"([simulation]
time_step = 2e-8
steps = 600
local_damping = 0.1
gravity = [0.0, 0.0, -9.81]
skin = 5e-6
threads = THREADS
parallel_min_particles = 0

[[materials]]
name = "grain"
density = 2650.0
shear_modulus = 12e9
poisson_ratio = 0.15
friction = 0.3

[[walls]]
point = [0.0, 0.0, 0.0]
normal = [0.0, 0.0, 1.0]
material = "grain"

[output]
every = 200
)";
  // 14^3 spheres on a slightly compressed lattice with a deterministic jitter: they push apart.
  for (int i = 0; i < 14; ++i)
    for (int j = 0; j < 14; ++j)
      for (int k = 0; k < 14; ++k) {
        const double jitter = 1e-6 * (((i * 73 + j * 37 + k * 11) % 17) - 8) / 8.0;
        scene += fmt::format("[[particles]]\nposition = [{:.9e}, {:.9e}, {:.9e}]\nradius = 1e-4\nmaterial = \"grain\"\n",
                             i * 1.99e-4 + jitter, j * 1.99e-4 - jitter, 1e-4 + k * 1.99e-4 + 0.5 * jitter);
      }
  for (const char* threads : {"1", "2"}) {
    std::string text = scene;
    text.replace(text.find("THREADS"), 7, threads);
    std::ofstream(dir / (std::string("scene-") + threads + ".toml")) << text;
    std::filesystem::remove_all(dir / (std::string("out-") + threads));  // a directory holding a run is refused
    const std::string command = fmt::format("{} run {}/scene-{}.toml -o {}/out-{} > /dev/null", GRAINLAB_BINARY,
                                            dir.string(), threads, dir.string(), threads);
    ASSERT_EQ(std::system(command.c_str()), 0) << command;
  }
  for (const char* file : {"series.csv", "particles.csv", "contacts.csv", "walls.csv"}) {
    const std::string a = read_file((dir / "out-1" / file).string()), b = read_file((dir / "out-2" / file).string());
    EXPECT_GT(a.size(), 100u) << file;
    EXPECT_TRUE(a == b) << file << " differs between 1 and 2 threads";
  }
}
