#pragma once
// Temporary files for the tests that write inputs and read outputs.
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <system_error>
#include <vector>

namespace grainlab::test {

// The temporary folders this process made (temp_folder), removed when it ends if every test
// passed; after a failure they are kept for a look, and named on the standard error. (ctest runs
// each test in a process of its own, so without this every run would leave a folder per test.)
class TempFolders {
 public:
  ~TempFolders() {
    if (::getpid() != owner_) return;  // a forked child (a death test) leaves its parent's folders alone
    // UnitTest's instance is a function-local static made before this one (temp_folders), so it
    // is still alive here: statics end in the reverse order of their making.
    const bool failed = ::testing::UnitTest::GetInstance()->Failed();
    for (const auto& dir : folders_) {
      if (failed) {
        std::fprintf(stderr, "a test failed: its files are kept in %s\n", dir.c_str());
      } else {
        std::error_code ignored;  // a folder already removed, or held open: nothing to report
        std::filesystem::remove_all(dir, ignored);
      }
    }
  }
  void add(const std::filesystem::path& dir) {
    if (std::find(folders_.begin(), folders_.end(), dir) == folders_.end()) folders_.push_back(dir);
  }

 private:
  std::vector<std::filesystem::path> folders_;
  pid_t owner_ = ::getpid();
};

inline TempFolders& temp_folders() {
  ::testing::UnitTest::GetInstance();  // made first, so that it outlives the list even at static initialisation
  static TempFolders folders;
  return folders;
}

// A folder under the system's temporary directory, created if needed, of this process: ctest
// runs tests in parallel processes, and no two may share files. Removed at the process's end
// (TempFolders).
inline std::string temp_folder(const std::string& name) {
  const auto dir = std::filesystem::temp_directory_path() / (name + "-" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  temp_folders().add(dir);
  return dir.string();
}

// How often `what` occurs in `text` (overlapping occurrences counted).
inline std::size_t count_occurrences(const std::string& text, const std::string& what) {
  std::size_t n = 0;
  for (std::size_t at = text.find(what); at != std::string::npos; at = text.find(what, at + 1)) ++n;
  return n;
}

inline std::string read_file(const std::string& path) {
  std::ifstream in(path);
  return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

// Writes `text` to folder/name and returns the path.
inline std::string write_file(const std::string& folder, const std::string& name, const std::string& text) {
  const std::string path = folder + "/" + name;
  std::ofstream(path) << text;
  return path;
}

}  // namespace grainlab::test
