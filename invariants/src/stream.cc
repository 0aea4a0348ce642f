// Pose-stream validation and piecewise-geodesic interpolation (stream.h).
#include "axxb/invariants/stream.h"

#include <algorithm>
#include <cmath>
#include <sstream>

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
  const std::size_t mid = dt.size() / 2;
  std::nth_element(dt.begin(), dt.begin() + static_cast<std::ptrdiff_t>(mid), dt.end());
  return dt[mid];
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
