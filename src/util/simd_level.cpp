#include "util/simd_level.hpp"

#include <atomic>
#include <cstdlib>
#include <stdexcept>
#include <string>

#include <fmt/format.h>

namespace grainlab {

namespace {
constexpr SimdLevel kLevels[] = {SimdLevel::baseline, SimdLevel::avx2, SimdLevel::avx512};
constexpr int kUnresolved = -1;
std::atomic<int> active_level{kUnresolved};

bool cpu_runs(SimdLevel level) {
#if defined(GRAINLAB_SIMD_MULTILEVEL)
  // libgcc's feature test also checks that the OS saves the YMM/ZMM state (XGETBV).
  __builtin_cpu_init();
  const bool avx2 = __builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma") &&
                    __builtin_cpu_supports("bmi") && __builtin_cpu_supports("bmi2") &&
                    __builtin_cpu_supports("popcnt") && __builtin_cpu_supports("sse4.2");
  switch (level) {
    case SimdLevel::baseline: return true;
    case SimdLevel::avx2: return avx2;
    case SimdLevel::avx512:
      return avx2 && __builtin_cpu_supports("avx512f") && __builtin_cpu_supports("avx512vl") &&
             __builtin_cpu_supports("avx512dq") && __builtin_cpu_supports("avx512bw") &&
             __builtin_cpu_supports("avx512cd");
  }
  return false;
#else
  return level == SimdLevel::baseline;
#endif
}
}  // namespace

const char* simd_level_name(SimdLevel level) {
  switch (level) {
    case SimdLevel::baseline: return "baseline";
    case SimdLevel::avx2: return "avx2";
    case SimdLevel::avx512: return "avx512";
  }
  return "?";
}

std::optional<SimdLevel> parse_simd_level(std::string_view name) {
  for (const SimdLevel level : kLevels)
    if (name == simd_level_name(level)) return level;
  return std::nullopt;
}

bool simd_level_compiled(SimdLevel level) {
#if defined(GRAINLAB_SIMD_MULTILEVEL)
  (void)level;
  return true;
#else
  return level == SimdLevel::baseline;
#endif
}

bool simd_level_supported(SimdLevel level) { return simd_level_compiled(level) && cpu_runs(level); }

std::vector<SimdLevel> supported_simd_levels() {
  std::vector<SimdLevel> out;
  for (const SimdLevel level : kLevels)
    if (simd_level_supported(level)) out.push_back(level);
  return out;
}

SimdLevel best_simd_level() { return supported_simd_levels().back(); }

std::string supported_simd_level_names() {
  std::string out;
  for (const SimdLevel level : supported_simd_levels()) out += (out.empty() ? "" : ", ") + std::string(simd_level_name(level));
  return out;
}

void set_simd_level(SimdLevel level) {
  if (!simd_level_supported(level))
    throw std::invalid_argument(fmt::format("{}: SIMD level not available here ({}; this CPU and build run: {})",
                                            simd_level_name(level),
                                            simd_level_compiled(level) ? "the CPU lacks its instructions"
                                                                       : "this build has no kernels for it",
                                            supported_simd_level_names()));
  active_level.store(static_cast<int>(level), std::memory_order_relaxed);
}

void set_simd_level(std::string_view name) {
  const std::optional<SimdLevel> level = parse_simd_level(name);
  if (!level)
    throw std::invalid_argument(fmt::format("{}: not a SIMD level (baseline, avx2 or avx512; this CPU runs: {})", name,
                                            supported_simd_level_names()));
  set_simd_level(*level);
}

void apply_simd_level_from_environment() {
  const char* text = std::getenv("GRAINLAB_SIMD");
  if (text == nullptr || *text == '\0') {
    int expected = kUnresolved;
    active_level.compare_exchange_strong(expected, static_cast<int>(best_simd_level()), std::memory_order_relaxed);
    return;
  }
  try {
    set_simd_level(std::string_view(text));
  } catch (const std::invalid_argument& e) {
    throw std::invalid_argument(std::string("GRAINLAB_SIMD=") + e.what());
  }
}

SimdLevel simd_level() {
  int level = active_level.load(std::memory_order_relaxed);
  if (level == kUnresolved) {
    apply_simd_level_from_environment();
    level = active_level.load(std::memory_order_relaxed);
  }
  return static_cast<SimdLevel>(level);
}

}  // namespace grainlab
