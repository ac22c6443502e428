#include "study/slurm_settings.hpp"

#include <cctype>

namespace grainlab {

namespace {

// Non-negative integers separated by ':' (at most three), or nullopt.
std::optional<std::vector<long>> colon_fields(const std::string& text) {
  std::vector<long> fields;
  std::string digits;
  for (std::size_t k = 0; k <= text.size(); ++k) {
    if (k == text.size() || text[k] == ':') {
      if (digits.empty() || digits.size() > 9) return std::nullopt;
      fields.push_back(std::stol(digits));
      digits.clear();
    } else if (std::isdigit(static_cast<unsigned char>(text[k]))) {
      digits += text[k];
    } else {
      return std::nullopt;
    }
  }
  if (fields.size() > 3) return std::nullopt;
  return fields;
}

}  // namespace

std::optional<double> slurm_time_limit_minutes(const std::string& text) {
  const auto dash = text.find('-');
  if (dash == std::string::npos) {
    const auto f = colon_fields(text);
    if (!f) return std::nullopt;
    if (f->size() == 1) return (*f)[0];                                   // minutes
    if (f->size() == 2) return (*f)[0] + (*f)[1] / 60.0;                  // minutes:seconds
    return (*f)[0] * 60.0 + (*f)[1] + (*f)[2] / 60.0;                     // hours:minutes:seconds
  }
  const auto days = colon_fields(text.substr(0, dash));
  const auto rest = colon_fields(text.substr(dash + 1));
  if (!days || days->size() != 1 || !rest) return std::nullopt;
  double minutes = (*days)[0] * 1440.0 + (*rest)[0] * 60.0;               // days-hours
  if (rest->size() >= 2) minutes += (*rest)[1];                           // days-hours:minutes
  if (rest->size() == 3) minutes += (*rest)[2] / 60.0;                    // days-hours:minutes:seconds
  return minutes;
}

}  // namespace grainlab
