// libFuzzer target: the state/checkpoint reader on arbitrary bytes (corrupt, truncated,
// hostile). It must refuse them with an exception, never crash.
#include <unistd.h>

#include <cstdint>
#include <fstream>
#include <string>

#include "io/binary_io.hpp"
#include "io/state_file.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const std::string path = "/tmp/grainlab-fuzz-state-" + std::to_string(getpid()) + ".state";
  // Half of the inputs get a valid checksum appended, so the parser behind it is exercised too.
  std::string bytes(reinterpret_cast<const char*>(data), size);
  if (size > 0 && (data[0] & 1)) {
    const std::string magic = "GRNLSTAT";
    bytes = magic + bytes.substr(1);
    const std::uint64_t h = grainlab::fnv1a64(bytes.data(), bytes.size());
    bytes.append(reinterpret_cast<const char*>(&h), sizeof h);
  }
  std::ofstream(path, std::ios::binary).write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  try {
    grainlab::Simulation sim;
    std::vector<char> extra;
    grainlab::load_state(path, sim, extra);
  } catch (const std::exception&) {
  }
  return 0;
}
