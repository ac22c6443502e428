// libFuzzer target: the TOML loaders (scenes and protocols) on arbitrary bytes. They must
// either load or throw ConfigError / std::runtime_error, never crash or hang.
#include <unistd.h>

#include <cstdint>
#include <fstream>
#include <string>

#include "io/scene_loader.hpp"
#include "lab/triaxial/protocol.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const std::string path = "/tmp/grainlab-fuzz-toml-" + std::to_string(getpid()) + ".toml";
  std::ofstream(path, std::ios::binary).write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(size));
  try {
    grainlab::load_protocol(path);
  } catch (const std::exception&) {
  }
  try {
    // Scenes build their particles: keep inputs small so each run stays fast.
    if (size < 4096) grainlab::load_scene(path);
  } catch (const std::exception&) {
  }
  return 0;
}
