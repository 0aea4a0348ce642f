// Pose-stream validation and piecewise-geodesic interpolation (stream.h).
#include "axxb/invariants/stream.h"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <utility>

#include "axxb/stats/robust.h"

namespace axxb::invariants {

void PoseStream::validate() const {
  if (t.size() != pose.size()) {
    std::ostringstream msg;
    msg << "pose stream has " << t.size() << " stamps but " << pose.size() << " poses";
    throw InvalidArgument(msg.str());
  }
  if (t.size() < 2) {
    std::ostringstream msg;
    msg << "pose stream needs at least 2 samples to interpolate, got " << t.size();
    throw InvalidArgument(msg.str());
  }
  for (std::size_t k = 0; k < t.size(); ++k) {
    if (!std::isfinite(t[k])) {
      std::ostringstream msg;
      msg << "pose stream stamp " << k << " is not finite";
      throw InvalidArgument(msg.str());
    }
    if (k > 0 && !(t[k] > t[k - 1])) {
      std::ostringstream msg;
      msg.precision(17);
      msg << "pose stream stamps are not strictly increasing: t[" << k - 1 << "] = " << t[k - 1]
          << ", t[" << k << "] = " << t[k];
      throw InvalidArgument(msg.str());
    }
    if (!pose[k].rotation().allFinite() || !pose[k].translation().allFinite()) {
      std::ostringstream msg;
      msg << "pose stream pose " << k << " has a NaN or infinite entry";
      throw InvalidArgument(msg.str());
    }
  }
}

std::size_t segment_index(const PoseStream& stream, double s) {
  const std::size_t n = stream.t.size();
  // upper_bound gives the first stamp > s; the segment starts one before it.
  const auto it = std::upper_bound(stream.t.begin(), stream.t.end(), s);
  const std::ptrdiff_t k = (it - stream.t.begin()) - 1;
  return static_cast<std::size_t>(
      std::clamp<std::ptrdiff_t>(k, 0, static_cast<std::ptrdiff_t>(n) - 2));
}

namespace {
lie::Se3d interpolate_in_segment(const PoseStream& stream, std::size_t k, double s) {
  const double u = (s - stream.t[k]) / (stream.t[k + 1] - stream.t[k]);
  // Exactly at a stamp the sample itself is returned (no exp/log rounding).
  if (u == 0) return stream.pose[k];
  if (u == 1) return stream.pose[k + 1];
  return lie::interpolate(stream.pose[k], stream.pose[k + 1], u);
}
}  // namespace

lie::Se3d interpolate(const PoseStream& stream, double s) {
  return interpolate_in_segment(stream, segment_index(stream, s), s);
}

bool contains(const PoseStream& stream, double s) {
  return s >= stream.t.front() && s <= stream.t.back();
}

double median_period(const PoseStream& stream) {
  std::vector<double> dt(stream.t.size() - 1);
  for (std::size_t k = 0; k + 1 < stream.t.size(); ++k) dt[k] = stream.t[k + 1] - stream.t[k];
  return stats::median(std::move(dt));
}

namespace {
// Relative floor of the robust residual scale in reject_outlier_poses: rounding of the
// interpolated prediction is ~1e-15 relative, so 1e-9 (1 + m) is far above it and far below
// any real pose noise.
constexpr double kRoundingScale = 1e-9;
// Floor of the robust scale as a fraction of the motion between samples (the 90th percentile of
// the angle and translation of H_k^-1 H_{k+1}): a sample closer to its neighbours' geodesic than
// a hundredth of a typical step is no spike (the curvature of smooth motion is ~1e-3 of a step at
// 100 Hz; a precise robot log's noise is about 1e-2 of it, so the floor leaves its gate alone).
// Without it a log that stands still for most of its length (stop-and-go) has a median and MAD of
// ~0 from the static samples, and the curvature residuals of the moving ones (|acceleration| dt^2 /
// 8) all read as outliers: noise-free stop-and-go logs lost their motion and the alignment failed
// as "periodic".
constexpr double kStepFraction = 0.01;
constexpr double kStepPercentile = 0.9;

// The kStepPercentile quantile of the rotation angles and translation norms of the steps
// H_k^-1 H_{k+1} that do not span a gap.
std::pair<double, double> typical_step(const PoseStream& s, double gap) {
  std::vector<double> a, t;
  for (std::size_t k = 0; k + 1 < s.size(); ++k) {
    if (s.t[k + 1] - s.t[k] > gap) continue;
    const lie::Se3d d = s.pose[k].inverse() * s.pose[k + 1];
    a.push_back(d.so3().angle());
    t.push_back(d.translation().norm());
  }
  auto quantile = [](std::vector<double> v) {
    if (v.empty()) return 0.0;
    const auto k = static_cast<std::ptrdiff_t>(kStepPercentile * static_cast<double>(v.size() - 1));
    std::nth_element(v.begin(), v.begin() + k, v.end());
    return v[static_cast<std::size_t>(k)];
  };
  return {quantile(std::move(a)), quantile(std::move(t))};
}
}  // namespace

std::vector<std::size_t> outlier_pose_indices(const PoseStream& stream, double threshold,
                                              double max_gap, double max_gap_factor) {
  stream.validate();
  if (!(threshold > 0) || !std::isfinite(threshold)) {
    throw InvalidArgument("reject_outlier_poses: threshold must be positive and finite");
  }
  if (!(max_gap >= 0) || !std::isfinite(max_gap) || !(max_gap_factor > 0)) {
    throw InvalidArgument("reject_outlier_poses: bad max_gap or max_gap_factor");
  }
  // The first pass reads the input itself; a copy (kept) is made only of what a pass keeps.
  PoseStream kept;
  std::vector<std::size_t> removed;
  bool copied = false;
  std::vector<std::size_t> index(stream.size());
  for (std::size_t k = 0; k < index.size(); ++k) index[k] = k;
  const double gap = gap_threshold(stream, max_gap, max_gap_factor);
  for (int pass = 0; pass < 3; ++pass) {
    const PoseStream& s = copied ? kept : stream;
    const std::size_t n = s.size();
    if (n < 5) break;
    std::vector<double> r(n, 0.0), q(n, 0.0);
    std::vector<char> have(n, 0);
    for (std::size_t k = 0; k < n; ++k) {
      // Neighbours: k-1, k+1 inside; 1, 2 for the first sample; n-3, n-2 for the last.
      const std::size_t i = k == 0 ? 1 : (k + 1 == n ? n - 3 : k - 1);
      const std::size_t j = k == 0 ? 2 : (k + 1 == n ? n - 2 : k + 1);
      const double lo = std::min({s.t[i], s.t[j], s.t[k]}), hi = std::max({s.t[i], s.t[j], s.t[k]});
      if (hi - lo > 2 * gap) continue;  // across a gap: no prediction
      const double u = (s.t[k] - s.t[i]) / (s.t[j] - s.t[i]);
      const lie::Se3d pred = lie::interpolate(s.pose[i], s.pose[j], u);
      const lie::Se3d e = pred.inverse() * s.pose[k];
      r[k] = e.so3().angle();
      q[k] = e.translation().norm();
      have[k] = 1;
    }
    std::vector<double> rv, qv;
    for (std::size_t k = 0; k < n; ++k) {
      if (have[k]) {
        rv.push_back(r[k]);
        qv.push_back(q[k]);
      }
    }
    if (rv.empty()) break;  // every sample sits next to a gap: nothing to compare
    const std::pair<double, double> step = typical_step(s, gap);
    const auto limit = [threshold](const std::vector<double>& v, double typical) {
      const double m = stats::median(v);
      // The floors keep exact streams from rejecting rounding, and mostly static ones from
      // rejecting the curvature of their motion (kStepFraction).
      return m + threshold * std::max({stats::mad_sigma(v), kRoundingScale * (1 + m),
                                       kStepFraction * typical});
    };
    const double lr = limit(rv, step.first), lq = limit(qv, step.second);
    std::vector<double> z(n, 0.0);
    for (std::size_t k = 0; k < n; ++k) {
      if (have[k]) z[k] = std::max(r[k] / lr, q[k] / lq);
    }
    std::vector<char> drop(n, 0);
    bool any = false;
    for (std::size_t k = 0; k < n; ++k) {
      const bool peak = (k == 0 || z[k] >= z[k - 1]) && (k + 1 == n || z[k] >= z[k + 1]);
      if (z[k] > 1 && peak) {
        drop[k] = 1;
        any = true;
      }
    }
    if (!any) break;
    PoseStream next;
    std::vector<std::size_t> next_index;
    next.t.reserve(n);
    next.pose.reserve(n);
    next_index.reserve(n);
    for (std::size_t k = 0; k < n; ++k) {
      if (drop[k]) {
        removed.push_back(index[k]);
      } else {
        next.t.push_back(s.t[k]);
        next.pose.push_back(s.pose[k]);
        next_index.push_back(index[k]);
      }
    }
    kept = std::move(next);
    copied = true;
    index = std::move(next_index);
  }
  std::sort(removed.begin(), removed.end());
  return removed;
}

PoseStream without_samples(const PoseStream& stream, const std::vector<std::size_t>& removed) {
  PoseStream out;
  const std::size_t n = stream.size() - std::min(removed.size(), stream.size());
  out.t.reserve(n);
  out.pose.reserve(n);
  std::size_t r = 0;
  for (std::size_t k = 0; k < stream.size(); ++k) {
    if (r < removed.size() && removed[r] == k) {
      ++r;
      continue;
    }
    out.t.push_back(stream.t[k]);
    out.pose.push_back(stream.pose[k]);
  }
  return out;
}

OutlierRejection reject_outlier_poses(const PoseStream& stream, double threshold, double max_gap,
                                      double max_gap_factor) {
  OutlierRejection out;
  out.removed = outlier_pose_indices(stream, threshold, max_gap, max_gap_factor);
  out.kept = without_samples(stream, out.removed);
  return out;
}

lie::Se3d StreamCursor::at(double s) {
  const std::vector<double>& t = stream_->t;
  const std::size_t n = t.size();
  // Walk forward while the next segment still starts at or before s; fall back to the binary
  // search when the query went backwards.
  if (k_ > n - 2 || s < t[k_]) {
    k_ = segment_index(*stream_, s);
  } else {
    while (k_ + 2 < n && t[k_ + 1] <= s) ++k_;
  }
  return interpolate_in_segment(*stream_, k_, s);
}

}  // namespace axxb::invariants
