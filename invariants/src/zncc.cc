// Zero-normalized cross-correlation (zncc.h; docs/math.md 12 (b)).
#include "axxb/invariants/zncc.h"

#include <algorithm>
#include <cmath>

#include "axxb/lie/core.h"

namespace axxb::invariants {

double zncc_from_moments(const ZnccMoments& m, std::size_t min_count, double floor_x,
                         double floor_y) {
  const double n = m.count;
  if (n < static_cast<double>(std::max<std::size_t>(min_count, 1))) return kZnccUndefined;
  const double vx = m.sxx - m.sx * m.sx / n;
  const double vy = m.syy - m.sy * m.sy / n;
  if (!(vx > floor_x * n) || !(vy > floor_y * n)) return kZnccUndefined;
  return std::clamp((m.sxy - m.sx * m.sy / n) / std::sqrt(vx * vy), -1.0, 1.0);
}

double zncc(const std::vector<double>& x, const std::vector<double>& y, std::size_t min_count) {
  if (x.size() != y.size()) throw InvalidArgument("zncc: x and y sizes differ");
  const std::size_t n = x.size();
  if (n == 0 || n < min_count) return kZnccUndefined;
  double sx = 0, sy = 0;
  for (std::size_t i = 0; i < n; ++i) {
    sx += x[i];
    sy += y[i];
  }
  const double mx = sx / n, my = sy / n;
  ZnccMoments c;
  c.count = static_cast<double>(n);
  for (std::size_t i = 0; i < n; ++i) {
    const double dx = x[i] - mx, dy = y[i] - my;
    c.sxy += dx * dy;
    c.sxx += dx * dx;
    c.syy += dy * dy;
  }
  return zncc_from_moments(c, min_count);
}

double zncc_at_lag(const std::vector<double>& x, const std::vector<char>& x_valid,
                   const std::vector<double>& y, const std::vector<char>& y_valid, long lag,
                   std::size_t min_count, std::size_t* overlap) {
  if (x.size() != x_valid.size() || y.size() != y_valid.size()) {
    throw InvalidArgument("zncc_at_lag: value and valid sizes differ");
  }
  const long nx = static_cast<long>(x.size()), ny = static_cast<long>(y.size());
  const long j0 = std::max(0L, -lag), j1 = std::min(ny, nx - lag);
  double sx = 0, sy = 0;
  std::size_t n = 0;
  for (long j = j0; j < j1; ++j) {
    if (y_valid[j] && x_valid[j + lag]) {
      sx += x[j + lag];
      sy += y[j];
      ++n;
    }
  }
  if (overlap) *overlap = n;
  if (n == 0 || n < min_count) return kZnccUndefined;
  const double mx = sx / n, my = sy / n;
  ZnccMoments c;
  c.count = static_cast<double>(n);
  for (long j = j0; j < j1; ++j) {
    if (y_valid[j] && x_valid[j + lag]) {
      const double dx = x[j + lag] - mx, dy = y[j] - my;
      c.sxy += dx * dy;
      c.sxx += dx * dx;
      c.syy += dy * dy;
    }
  }
  return zncc_from_moments(c, min_count);
}

}  // namespace axxb::invariants
