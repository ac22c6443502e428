// libFuzzer target: the packing importers (LAMMPS data, x y z r text) on arbitrary bytes.
#include <unistd.h>

#include <cstdint>
#include <fstream>
#include <string>

#include "io/packing.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const std::string base = "/tmp/grainlab-fuzz-packing-" + std::to_string(getpid());
  for (const char* ext : {".data", ".txt"}) {
    const std::string path = base + ext;
    std::ofstream(path, std::ios::binary).write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(size));
    try {
      grainlab::read_packing(path);
    } catch (const std::exception&) {
    }
  }
  return 0;
}
