#pragma once
// The wording of a refused number, shared by every reader of values (the TOML readers, the state
// file's reader, the Python setters): "" when the value is allowed, else why not, e.g.
// "must be in [0, 1) (got 5)". A reader puts its own place in front (file and key, or the
// setter's name).
#include <cmath>
#include <string>

#include <fmt/format.h>

namespace grainlab {

inline std::string finite_problem(double value) {
  return std::isfinite(value) ? "" : fmt::format("must be a finite number (got {})", value);
}

inline std::string positive_problem(double value) {
  if (std::string p = finite_problem(value); !p.empty()) return p;
  return value > 0 ? "" : fmt::format("must be > 0 (got {})", value);
}

inline std::string non_negative_problem(double value) {
  if (std::string p = finite_problem(value); !p.empty()) return p;
  return value >= 0 ? "" : fmt::format("must be >= 0 (got {})", value);
}

inline std::string range_problem(double value, double lo, double hi, bool lo_open, bool hi_open) {
  if (std::string p = finite_problem(value); !p.empty()) return p;
  const bool ok = (lo_open ? value > lo : value >= lo) && (hi_open ? value < hi : value <= hi);
  return ok ? "" : fmt::format("must be in {}{}, {}{} (got {})", lo_open ? "(" : "[", lo, hi, hi_open ? ")" : "]", value);
}

}  // namespace grainlab
