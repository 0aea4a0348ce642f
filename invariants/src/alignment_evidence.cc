// Evidence of a time alignment (alignment_evidence.h).
#include "axxb/invariants/alignment_evidence.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>

namespace axxb::invariants {

namespace {

// Sigmas a ZNCC peak must stand above the largest chance peak (docs/trust.md).
constexpr double kSignificanceMargin = 3.0;

// The correlation whose Fisher z is taken in place of a peak of 1 (exact data): z stays finite.
constexpr double kMaxCorrelation = 1 - 1e-12;

std::string fmt(double v) {
  std::ostringstream s;
  s.precision(3);
  s << v;
  return s.str();
}

}  // namespace

double correlation_time(const TimeAlignment& a, const TimeAlignmentOptions& o) {
  return a.peak_curvature > 0 && a.peak > 0 ? std::sqrt(a.peak / a.peak_curvature) : o.window;
}

Check time_offset_significance(const TimeAlignment& a, const PoseStream& hand,
                               const PoseStream& eye, const TimeAlignmentOptions& o,
                               double margin) {
  const double T = correlation_time(a, o);
  const double duration = static_cast<double>(a.overlap_samples) * o.step;
  const double n_eff = std::max(duration / (T * std::sqrt(kPi)), 1.0);
  const double span = std::min(
      std::isfinite(o.max_offset) ? 2 * o.max_offset : std::numeric_limits<double>::infinity(),
      (hand.back() - hand.front()) + (eye.back() - eye.front()));
  const double m = std::max(span / (T * std::sqrt(kPi)), 2.0);
  Check s;
  s.name = "time_offset_significance";
  s.value = std::atanh(std::min(a.peak, kMaxCorrelation)) * std::sqrt(std::max(n_eff - 3, 1.0));
  s.limit = std::sqrt(2 * std::log(m)) + margin;
  s.ok = s.value >= s.limit;
  s.message = "the time alignment's ZNCC peak " + fmt(a.peak) + " over " + fmt(duration) +
              " s of overlap (" + fmt(n_eff) + " independent samples of a " + fmt(T) +
              " s correlation time) stands " + fmt(s.value) +
              " sigma (Fisher z) above chance (at least " + fmt(s.limit) + " needed among " +
              fmt(m) + " independent offsets searched)";
  s.advice =
      "record a longer overlap with varied motion, or bound the search with --max-offset "
      "if the offset is roughly known";
  return s;
}

Verdict alignment_verdict(const TimeAlignment& a, const PoseStream& hand, const PoseStream& eye,
                          const TimeAlignmentOptions& o) {
  Verdict v;
  v.add(time_offset_significance(a, hand, eye, o, kSignificanceMargin));
  return v;
}

}  // namespace axxb::invariants
