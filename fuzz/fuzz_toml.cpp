// libFuzzer target: the TOML loaders (scenes and protocols) on arbitrary bytes. An input either
// validates and then goes on to its first work — a protocol's specimen plan (the particle
// sizes drawn, the checks of size and memory before any preparation), a scene's first steps —
// or is refused with ConfigError / std::runtime_error; never a crash, a hang or an absurd
// allocation.
#include <unistd.h>

#include <cstdint>
#include <fstream>
#include <string>

#include "io/scene_loader.hpp"
#include "lab/preparation.hpp"
#include "lab/protocol.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const std::string path = "/tmp/grainlab-fuzz-toml-" + std::to_string(getpid()) + ".toml";
  std::ofstream(path, std::ios::binary).write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(size));
  try {
    const grainlab::ProtocolSpec spec = grainlab::load_protocol(path);
    if (spec.specimen) {
      grainlab::check_specimen_size(spec);  // refuses what cannot be prepared, before any work
      // Keep each input fast: draw the sizes of small specimens only.
      if (spec.specimen->particle_count > 0 && spec.specimen->particle_count <= 5000) {
        grainlab::Random random{spec.specimen->seed};
        grainlab::plan_specimen(spec, random);
      }
    }
  } catch (const std::exception&) {
  }
  try {
    // Scenes build their particles: keep inputs small so each run stays fast.
    if (size < 4096) {
      grainlab::Scene scene = grainlab::load_scene(path);
      if (scene.simulation.particles.size() <= 200)
        for (int step = 0; step < 20; ++step) scene.simulation.advance();  // the first steps
    }
  } catch (const std::exception&) {
  }
  return 0;
}
