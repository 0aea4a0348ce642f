// Robust-statistics primitives (robust.h; docs/math.md 11 (a)).
#include "axxb/stats/robust.h"

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <limits>
#include <utility>

namespace axxb::stats {

double median(std::vector<double> values) {
  constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
  if (values.empty()) return kNaN;
  // nth_element needs a strict weak order, which NaN breaks.
  for (double v : values) {
    if (std::isnan(v)) return kNaN;
  }
  const std::size_t mid = values.size() / 2;
  const auto upper = values.begin() + static_cast<std::ptrdiff_t>(mid);
  std::nth_element(values.begin(), upper, values.end());
  if (values.size() % 2 == 1) return *upper;
  // Everything before `upper` is <= it, so the lower middle value is the largest of them.
  const double lower = *std::max_element(values.begin(), upper);
  return 0.5 * (lower + *upper);
}

double mad_sigma(std::vector<double> values) {
  const double m = median(values);
  if (std::isnan(m)) return m;
  for (double& v : values) v = std::abs(v - m);
  return kMadToSigma * median(std::move(values));
}

double mad_sigma_about_zero(std::vector<double> values) {
  for (double& v : values) v = std::abs(v);
  return kMadToSigma * median(std::move(values));
}

}  // namespace axxb::stats
