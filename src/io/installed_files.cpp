#include "io/installed_files.hpp"

#include <dlfcn.h>

#include <cstdlib>
#include <filesystem>
#include <fmt/format.h>
#include <stdexcept>
#include <vector>

namespace grainlab {

namespace fs = std::filesystem;

namespace {

// The file this code was loaded from: the grainlab binary, or the Python module _grainlab*.so
// (dladdr on a function of this library), and the running binary (/proc/self/exe).
std::vector<fs::path> own_files() {
  std::vector<fs::path> files;
  Dl_info info{};
  if (::dladdr(reinterpret_cast<const void*>(&shared_files_directory), &info) != 0 && info.dli_fname && *info.dli_fname) {
    std::error_code ec;
    const fs::path p = fs::canonical(info.dli_fname, ec);
    if (!ec) files.push_back(p);
  }
  std::error_code ec;
  if (const fs::path exe = fs::read_symlink("/proc/self/exe", ec); !ec) files.push_back(exe);
  return files;
}

// PREFIX/share/grainlab above one of own_files(): PREFIX/bin/grainlab, or
// PREFIX/lib/python3.X/{dist,site}-packages/grainlab/_grainlab*.so (a venv's too).
fs::path installed_share(fs::path* looked = nullptr) {
  for (const fs::path& file : own_files()) {
    fs::path dir = file.parent_path();
    for (int up = 0; up < 5 && !dir.empty(); ++up, dir = dir.parent_path()) {
      std::error_code ec;
      if (fs::is_directory(dir / "share" / "grainlab" / "scripts", ec)) return dir / "share" / "grainlab";
      if (dir == dir.root_path()) break;
    }
  }
  if (looked) {
    const std::vector<fs::path> files = own_files();
    *looked = files.empty() ? fs::path("?") : (files.front().parent_path() / ".." / "share" / "grainlab").lexically_normal();
  }
  return {};
}

}  // namespace

std::string shared_files_directory() {
#if defined(GRAINLAB_SOURCE_DIR) && defined(GRAINLAB_BUILD_DIR)
  // Code of the build tree (not an installed copy): the source tree it was built from, first,
  // so that a build under a prefix that holds an installed grainlab uses its own scripts.
  const std::string build = GRAINLAB_BUILD_DIR;
  std::error_code ec;
  for (const fs::path& file : own_files())
    if (file.string().rfind(build + "/", 0) == 0 && fs::is_directory(GRAINLAB_SOURCE_DIR "/scripts", ec))
      return GRAINLAB_SOURCE_DIR;
#endif
  if (const fs::path share = installed_share(); !share.empty()) return share.string();
  return "";
}

std::string installed_script(const char* variable, const char* name) {
  if (const char* env = std::getenv(variable); env != nullptr && *env != '\0') {
    if (!fs::is_regular_file(env)) throw std::runtime_error(fmt::format("script not found: {} (from {})", env, variable));
    return env;
  }
  const std::string share = shared_files_directory();
  const std::string script = share.empty() ? "" : share + "/scripts/" + name;
  if (script.empty() || !fs::is_regular_file(script))
  {
    fs::path looked;
    installed_share(&looked);
    throw std::runtime_error(fmt::format("the script {} is not installed beside this grainlab (looked in {}/scripts); "
                                         "reinstall grainlab, or set {} to the script", name, looked.string(), variable));
  }
  return script;
}

std::string shipped_file(const std::string& path) {
  std::error_code ec;
  if (fs::exists(path, ec)) return path;
  if (const std::string share = shared_files_directory(); !share.empty() && fs::exists(share + "/" + path, ec))
    return share + "/" + path;
  return path;
}

}  // namespace grainlab
