#include "lab/psd.hpp"

#include <cmath>
#include <fmt/format.h>

namespace grainlab {

GradingCurve GradingCurve::toyoura_like() {
  GradingCurve g;
  g.diameter = {0.08e-3, 0.10e-3, 0.115e-3, 0.14e-3, 0.17e-3, 0.185e-3, 0.21e-3, 0.25e-3, 0.30e-3};
  g.passing_fraction = {0.0, 0.04, 0.10, 0.28, 0.50, 0.60, 0.76, 0.93, 1.0};
  return g;
}

std::string GradingCurve::validate() const {
  if (diameter.size() < 2 || diameter.size() != passing_fraction.size())
    return "needs at least two points, as many diameters as passing percentages";
  for (std::size_t i = 0; i < diameter.size(); ++i) {
    if (!(diameter[i] > 0)) return fmt::format("diameter {} must be > 0", i);
    if (i > 0 && !(diameter[i] > diameter[i - 1])) return fmt::format("diameters must increase strictly (entry {})", i);
    if (i > 0 && passing_fraction[i] < passing_fraction[i - 1])
      return fmt::format("percent passing must not decrease (entry {}: {} after {})", i, 100 * passing_fraction[i],
                         100 * passing_fraction[i - 1]);
  }
  if (passing_fraction.front() != 0.0) return fmt::format("percent passing must start at 0 (got {})", 100 * passing_fraction.front());
  if (std::abs(passing_fraction.back() - 1.0) > 1e-12)
    return fmt::format("percent passing must end at 100 (got {})", 100 * passing_fraction.back());
  return "";
}

double GradingCurve::diameter_at(double fraction) const {
  for (std::size_t i = 1; i < diameter.size(); ++i)
    if (fraction <= passing_fraction[i] && passing_fraction[i] > passing_fraction[i - 1]) {
      const double t = (fraction - passing_fraction[i - 1]) / (passing_fraction[i] - passing_fraction[i - 1]);
      return diameter[i - 1] + t * (diameter[i] - diameter[i - 1]);
    }
  return diameter.back();
}

std::vector<double> GradingCurve::sample(std::size_t count, Random& random) const {
  std::vector<double> out;
  out.reserve(count);
  const double d_min = diameter.front();
  while (out.size() < count) {
    const double d = diameter_at(random.uniform());
    const double ratio = d_min / d;
    if (random.uniform() < ratio * ratio * ratio) out.push_back(d);
  }
  return out;
}

}  // namespace grainlab
