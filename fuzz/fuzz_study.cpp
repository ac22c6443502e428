// libFuzzer target: the study readers on arbitrary bytes. The same input is read as a study
// file (its variants merged, its jobs generated and every job's protocol checked through the
// protocol reader) and as a study directory's study.json; each either validates or is refused
// with an exception, never a crash, a hang or an absurd allocation.
#include <unistd.h>

#include <cstdint>
#include <filesystem>
#include <fstream>
#include <string>

#include "study/study_files.hpp"
#include "study/study_spec.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const std::string dir = [] {
    const std::string d = "/tmp/grainlab-fuzz-study-" + std::to_string(getpid());
    std::filesystem::create_directories(d);
    return d;
  }();
  if (size > 16384) return 0;  // a study file is a page or two; keep each input fast
  const std::string file = dir + "/study.toml";
  std::ofstream(file, std::ios::binary).write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(size));
  try {
    grainlab::load_study(file, grainlab::StudyOptions{});
  } catch (const std::exception&) {
  }
  std::ofstream(dir + "/study.json", std::ios::binary)
      .write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(size));
  try {
    grainlab::read_study_state(dir);
  } catch (const std::exception&) {
  }
  return 0;
}
