#include "util/host_info.hpp"

#include <fmt/format.h>
#include <fstream>
#include <thread>

namespace grainlab {

namespace {
// The value of a "key\t: value" line of /proc/cpuinfo (its first processor's), "" if absent.
std::string cpuinfo_value(const std::string& text, const std::string& key) {
  std::size_t at = 0;
  while (at < text.size()) {
    const std::size_t end = std::min(text.find('\n', at), text.size());
    const std::string line = text.substr(at, end - at);
    at = end + 1;
    if (line.rfind(key, 0) != 0) continue;
    const std::size_t colon = line.find(':');
    if (colon == std::string::npos || line.find_first_not_of(" \t", key.size()) != colon) continue;
    const std::size_t value = line.find_first_not_of(' ', colon + 1);
    return value == std::string::npos ? "" : line.substr(value);
  }
  return "";
}
int to_int(const std::string& s) {
  try {
    return s.empty() ? -1 : std::stoi(s, nullptr, 0);
  } catch (const std::exception&) {
    return -1;
  }
}
}  // namespace

HostInfo host_info() {
  HostInfo h;
  h.cores = std::thread::hardware_concurrency();
  std::ifstream in("/proc/cpuinfo");
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  if (const std::string name = cpuinfo_value(text, "model name"); !name.empty()) {
    h.cpu = name;
    h.cpu_family = to_int(cpuinfo_value(text, "cpu family"));
    h.cpu_model = to_int(cpuinfo_value(text, "model"));
  } else if (const std::string part = cpuinfo_value(text, "CPU part"); !part.empty()) {
    h.cpu = fmt::format("ARM implementer {} part {}", cpuinfo_value(text, "CPU implementer"), part);
  }
  return h;
}

std::string host_text(const HostInfo& host) {
  const std::string id = host.cpu_family >= 0 ? fmt::format(" (family {}, model {})", host.cpu_family, host.cpu_model) : "";
  return fmt::format("{}{}, {} cores", host.cpu, id, host.cores);
}

}  // namespace grainlab
