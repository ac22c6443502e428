#include "io/installed_files.hpp"

#include <cstdlib>
#include <filesystem>
#include <fmt/format.h>
#include <stdexcept>

namespace grainlab {

namespace fs = std::filesystem;

namespace {

fs::path running_binary() {
  std::error_code ec;
  const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  return ec ? fs::path() : exe;
}

fs::path installed_share() {
  const fs::path exe = running_binary();
  if (exe.empty()) return {};
  return (exe.parent_path() / ".." / "share" / "grainlab").lexically_normal();
}

}  // namespace

std::string shared_files_directory() {
  std::error_code ec;
  if (const fs::path share = installed_share(); !share.empty() && fs::is_directory(share / "scripts", ec))
    return share.string();
#if defined(GRAINLAB_SOURCE_DIR) && defined(GRAINLAB_BUILD_DIR)
  // A binary of the build tree (not an installed copy): the source tree it was built from.
  const std::string exe = running_binary().string(), build = GRAINLAB_BUILD_DIR;
  if (exe.rfind(build + "/", 0) == 0 && fs::is_directory(GRAINLAB_SOURCE_DIR "/scripts", ec)) return GRAINLAB_SOURCE_DIR;
#endif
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
    throw std::runtime_error(fmt::format("the script {} is not installed beside this grainlab (looked in {}/scripts); "
                                         "reinstall grainlab, or set {} to the script", name,
                                         installed_share().string(), variable));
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
