#pragma once
// The repository's own text files, for the architecture tests (tests/architecture/): listed
// under a root folder, with their paths relative to it, in sorted order.
#include <algorithm>
#include <filesystem>
#include <string>
#include <vector>

#include "support/files.hpp"

namespace grainlab::test {

struct TextFile {
  std::string path;  // relative to the root, '/' separated
  std::string text;
};

// Source, build and documentation files under root/folder (a folder or a single file), by
// extension; data files (packings, LAMMPS data) are left out by their extensions.
inline std::vector<TextFile> text_files(const std::string& root, const std::string& folder) {
  static const std::vector<std::string> kExtensions = {".cpp", ".hpp", ".h", ".md", ".sh", ".py", ".toml", ".in", ".cmake"};
  std::vector<TextFile> out;
  auto take = [&](const std::filesystem::path& p) {
    const std::string name = p.filename().string();
    const bool wanted = name == "CMakeLists.txt" ||
                        std::find(kExtensions.begin(), kExtensions.end(), p.extension().string()) != kExtensions.end();
    if (wanted) out.push_back({std::filesystem::relative(p, root).generic_string(), read_file(p.string())});
  };
  const std::filesystem::path start = std::filesystem::path(root) / folder;
  if (std::filesystem::is_regular_file(start)) {
    take(start);
  } else if (std::filesystem::is_directory(start)) {
    for (const auto& e : std::filesystem::recursive_directory_iterator(start))
      if (e.is_regular_file()) take(e.path());
  }
  std::sort(out.begin(), out.end(), [](const TextFile& a, const TextFile& b) { return a.path < b.path; });
  return out;
}

// 1-based line of a character offset.
inline std::size_t line_of(const std::string& text, std::size_t offset) {
  return 1 + static_cast<std::size_t>(std::count(text.begin(), text.begin() + static_cast<std::ptrdiff_t>(offset), '\n'));
}

}  // namespace grainlab::test
