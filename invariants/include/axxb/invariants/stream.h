// axxb/invariants/stream.h: a stamped pose log and its piecewise-geodesic interpolation on SE(3).
//
// Used by the time alignment (docs/math.md 7 (ii) step 1) and by the calibrate pipeline. A stream
// is (t_k, H_k), k = 0..n-1, stamps in seconds on the stream's own clock, strictly increasing.
//
// Why the SE(3) geodesic (screw interpolation) and not rotation geodesic + linear translation:
// the SE(3) geodesic commutes with fixed left and right factors,
//   interp(W H_k X, W H_{k+1} X, u) = W interp(H_k, H_{k+1}, u) X,
// because log(X^-1 M X) = Ad(X^-1) log(M) on the principal branch. So an eye stream
// Q = W P X interpolates exactly like W P X, and every invariant of relative motions (angle and
// translation alike) is the same function of time for both streams (docs/math.md 7 (ii) step 2).
#pragma once

#include <cstddef>
#include <vector>

#include "axxb/lie/se3.h"

namespace axxb::invariants {

/// A pose log: stamps t (s, own clock) and poses T_frame_body, one pose per stamp.
struct PoseStream {
  std::vector<double> t;
  std::vector<lie::Se3d> pose;

  /// Number of samples.
  std::size_t size() const { return t.size(); }
  /// First and last stamp. Precondition: validate() passed.
  double front() const { return t.front(); }
  double back() const { return t.back(); }

  /// Throws InvalidArgument unless: t.size() == pose.size() >= 2; every stamp finite; stamps
  /// strictly increasing (exact duplicates must be dropped by the reader first); every pose
  /// has a finite rotation and translation.
  void validate() const;
};

/// The segment containing s: the largest k in [0, n-2] with t[k] <= s (k = 0 for s < t[0],
/// k = n-2 for s >= t[n-1]). O(log n). Precondition: stream.size() >= 2.
std::size_t segment_index(const PoseStream& stream, double s);

/// Piecewise-geodesic interpolation H(s) = H_k exp(u log(H_k^-1 H_{k+1})),
/// u = (s - t_k) / (t_{k+1} - t_k), k = segment_index(s). Outside [t_0, t_{n-1}] the end
/// segment is extrapolated (callers check the range with contains()). Frames as the stream's
/// poses. Precondition: stream.size() >= 2.
lie::Se3d interpolate(const PoseStream& stream, double s);

/// True when s lies in [t_0, t_{n-1}].
bool contains(const PoseStream& stream, double s);

/// Median of t_{k+1} - t_k (s; stats::median, the mean of the two middle intervals for an even
/// count): the nominal sample period. Precondition: size() >= 2.
double median_period(const PoseStream& stream);

/// The gap rule every stage applies (alignment, outlier rejection, correspondence, conventions,
/// hand noise): a stamp interval longer than this is a gap, not interpolated across. max_gap (s)
/// when positive, else max_gap_factor times the stream's median period (passed as `period` when
/// the caller has it). Options carry the two numbers under the names max_gap / max_gap_factor
/// (invariants) and max_gap / gap_factor (calibrate); their checks are the callers'.
inline double gap_threshold(double period, double max_gap, double max_gap_factor) {
  return max_gap > 0 ? max_gap : max_gap_factor * period;
}
inline double gap_threshold(const PoseStream& stream, double max_gap, double max_gap_factor) {
  return max_gap > 0 ? max_gap : max_gap_factor * median_period(stream);
}

/// The result of reject_outlier_poses.
struct OutlierRejection {
  PoseStream kept;                   ///< the stream without the rejected samples
  std::vector<std::size_t> removed;  ///< indices (into the input) of the rejected samples
};

/// Removes isolated outlier poses (spikes) from a stream. Each sample k is predicted by the
/// geodesic through its two nearest neighbours (interpolated for interior samples, extrapolated
/// for the two ends), and its residual log^v(prediction^-1 H_k) is split into an angle r_k (rad)
/// and a translation norm q_k (m). With robust scales m + threshold * max(stats::mad_sigma, 0.01 x
/// the 90th percentile of the step H_k^-1 H_{k+1}) of each (m the median; docs/math.md 11 (a);
/// the step floor keeps a mostly static log's few moving samples), a sample
/// is rejected when its larger normalized residual exceeds 1 and is the largest of its
/// neighbourhood (k-1..k+1): a spike also raises its neighbours' residuals by about half, and
/// those must stay. Up to three passes, until none is rejected. Neighbours across a gap (a stamp
/// interval longer than max_gap; 0: max_gap_factor times the median period) are not used.
/// Good samples with unusual curvature may be rejected too; with smooth motion that is rare and
/// harmless for the invariant signals (their windows are then interpolated over two periods).
/// Throws InvalidArgument: invalid stream, threshold <= 0, bad max_gap. Streams with fewer than
/// 5 samples are returned unchanged.
OutlierRejection reject_outlier_poses(const PoseStream& stream, double threshold = 6.0,
                                      double max_gap = 0, double max_gap_factor = 3.0);

/// The `removed` indices of reject_outlier_poses (ascending), without the copy of the stream: a
/// long log is then not held twice when nothing is rejected (1.8M hand poses are ~190 MB). Same
/// rule, same preconditions and throws.
std::vector<std::size_t> outlier_pose_indices(const PoseStream& stream, double threshold = 6.0,
                                              double max_gap = 0, double max_gap_factor = 3.0);

/// The stream without the samples at `removed` (ascending indices into it, as
/// outlier_pose_indices returns them).
PoseStream without_samples(const PoseStream& stream, const std::vector<std::size_t>& removed);

/// Sequential interpolation for non-decreasing query times: amortized O(1) per query instead of
/// O(log n). Results are identical to interpolate(). The stream must outlive the cursor.
class StreamCursor {
 public:
  explicit StreamCursor(const PoseStream& stream) : stream_(&stream) {}
  /// H(s) as interpolate(stream, s); fastest when s does not decrease between calls.
  lie::Se3d at(double s);
  /// The segment index used by the last call of at() (or 0 before the first call).
  std::size_t segment() const { return k_; }

 private:
  const PoseStream* stream_;
  std::size_t k_ = 0;
};

}  // namespace axxb::invariants
