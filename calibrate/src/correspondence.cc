// Correspondences between eye samples and the interpolated hand log, W averaged from them,
// windowed motions of one stream, and residual scores (calibrate.h, pipeline.h).
#include <algorithm>
#include <cmath>
#include <sstream>

#include "axxb/calibrate/calibrate.h"
#include "pipeline.h"

namespace axxb::calibrate {

using lie::Se3d;
using lie::So3d;

namespace detail {

void require(bool ok, const std::string& what, double value) {
  if (!ok) {
    std::ostringstream msg;
    msg << "calibrate: " << what << " (got " << value << ")";
    throw InvalidArgument(msg.str());
  }
}

// An eye sample interpolated next to an outlier hand pose gets a pose close to the good
// neighbour (a small residual that passes the inlier gate) but the spike's segment velocity as
// its tau derivative, which then dominates tau's information (measured with 2 % outliers: the
// reported tau std fell 10x below the clean log's). Such samples are left out, with a margin of
// one segment for tau moving during the refinement. Only flagged, never re-interpolated, so a
// good sample flagged on smooth exact data costs a few eye samples, not exactness.
Correspondences drop_near_hand_outliers(const HandLog& hand_log, const PoseStream& eye,
                                        Correspondences c, double tau, std::size_t* dropped) {
  *dropped = 0;
  if (hand_log.outlier.empty()) return c;
  const PoseStream& hand = hand_log.stream;
  const std::vector<char>& bad = hand_log.outlier;
  Correspondences kept;
  kept.dropped_outside = c.dropped_outside;
  kept.dropped_gap = c.dropped_gap;
  for (std::size_t i = 0; i < c.eye_index.size(); ++i) {
    const std::size_t sg = invariants::segment_index(hand, eye.t[c.eye_index[i]] + tau);
    bool near_bad = false;
    for (std::size_t j = sg > 0 ? sg - 1 : 0; j <= std::min(sg + 2, hand.size() - 1); ++j) {
      near_bad = near_bad || bad[j];
    }
    if (near_bad) {
      ++*dropped;
      continue;
    }
    kept.eye_index.push_back(c.eye_index[i]);
    kept.hand_pose.push_back(c.hand_pose[i]);
  }
  return kept;
}

std::vector<Vector6d> residuals(const HandModel& hand, const PoseStream& eye,
                                const std::vector<std::size_t>& idx, const Se3d& X, const Se3d& W,
                                double tau, std::vector<double>* u) {
  std::vector<Vector6d> out(idx.size());
  if (u) u->resize(idx.size());
  for (std::size_t i = 0; i < idx.size(); ++i) {
    const std::size_t k = idx[i];
    double uk = 0;
    const Se3d E = eye.pose[k].inverse() * W * hand.at(eye.t[k] + tau, &uk) * X;
    out[i] << E.so3().log(), E.translation();
    if (u) (*u)[i] = uk;
  }
  return out;
}

ResidualStats stats_of(const std::vector<Vector6d>& r) {
  ResidualStats s;
  s.count = r.size();
  if (r.empty()) return s;
  std::vector<double> a(r.size()), t(r.size());
  double sa = 0, st = 0;
  for (std::size_t i = 0; i < r.size(); ++i) {
    a[i] = r[i].head<3>().norm();
    t[i] = r[i].tail<3>().norm();
    sa += a[i] * a[i];
    st += t[i] * t[i];
  }
  const double n = static_cast<double>(r.size());
  s.rotation_rms_deg = std::sqrt(sa / n) * kRadToDeg;
  s.translation_rms = std::sqrt(st / n);
  s.rotation_max_deg = *std::max_element(a.begin(), a.end()) * kRadToDeg;
  s.translation_max = *std::max_element(t.begin(), t.end());
  s.rotation_median_deg = stats::median(a) * kRadToDeg;
  s.translation_median = stats::median(t);
  return s;
}

}  // namespace detail

using detail::gap_threshold;
using detail::require;

Correspondences correspond(const PoseStream& hand, const PoseStream& eye, double tau,
                           double max_gap, double gap_factor) {
  hand.validate();
  eye.validate();
  return detail::correspond_with_gap(hand, eye, tau, gap_threshold(hand, max_gap, gap_factor));
}

Correspondences detail::correspond_with_gap(const PoseStream& hand, const PoseStream& eye,
                                            double tau, double gap) {
  Correspondences c;
  c.eye_index.reserve(eye.size());
  c.hand_pose.reserve(eye.size());
  invariants::StreamCursor cursor(hand);
  for (std::size_t k = 0; k < eye.size(); ++k) {
    const double th = eye.t[k] + tau;
    if (!invariants::contains(hand, th)) {
      ++c.dropped_outside;
      continue;
    }
    const lie::Se3d P = cursor.at(th);
    const std::size_t seg = cursor.segment();
    if (hand.t[seg + 1] - hand.t[seg] > gap) {
      ++c.dropped_gap;
      continue;
    }
    c.eye_index.push_back(k);
    c.hand_pose.push_back(P);
  }
  return c;
}

lie::Se3d average_world(const PoseStream& eye, const Correspondences& c, const lie::Se3d& X) {
  if (c.eye_index.empty()) throw InvalidArgument("average_world: no correspondences");
  Eigen::Matrix3d S = Eigen::Matrix3d::Zero();
  Eigen::Vector3d t = Eigen::Vector3d::Zero();
  const Se3d Xi = X.inverse();
  for (std::size_t i = 0; i < c.eye_index.size(); ++i) {
    const Se3d Wi = eye.pose[c.eye_index[i]] * Xi * c.hand_pose[i].inverse();
    S += Wi.rotation();
    t += Wi.translation();
  }
  return Se3d(So3d::project(S), t / static_cast<double>(c.eye_index.size()));
}

Result<ResidualStats> score(const PoseStream& hand, const PoseStream& eye, const lie::Se3d& X,
                            double tau, const std::optional<lie::Se3d>& W, double max_gap,
                            double gap_factor) {
  const Correspondences c = correspond(hand, eye, tau, max_gap, gap_factor);
  if (c.eye_index.empty()) {
    std::ostringstream msg;
    msg << "no eye sample has a hand pose at tau = " << tau << " s";
    return Error{ErrorCode::kTooFewSamples, msg.str()};
  }
  const Se3d Wu = W ? *W : average_world(eye, c, X);
  std::vector<Vector6d> r(c.eye_index.size());
  for (std::size_t i = 0; i < r.size(); ++i) {
    const Se3d E = eye.pose[c.eye_index[i]].inverse() * Wu * c.hand_pose[i] * X;
    r[i] << E.so3().log(), E.translation();
  }
  return detail::stats_of(r);
}

std::vector<lie::Se3d> windowed_motions(const PoseStream& stream, double window, double step,
                                        double start, double end, double max_gap,
                                        double gap_factor) {
  stream.validate();
  require(std::isfinite(window) && window > 0, "window must be positive and finite", window);
  require(std::isfinite(step) && step > 0, "motion step must be positive and finite", step);
  const double gap = gap_threshold(stream, max_gap, gap_factor);
  start = std::max(start, stream.front());
  end = std::min(end, stream.back());
  std::vector<Se3d> out;
  for (long i = 0;; ++i) {
    const double s = start + static_cast<double>(i) * step;
    if (s + window > end) break;
    const std::size_t k0 = invariants::segment_index(stream, s);
    const std::size_t k1 = invariants::segment_index(stream, s + window);
    bool gap_hit = false;
    for (std::size_t k = k0; k <= k1 && !gap_hit; ++k) {
      gap_hit = stream.t[k + 1] - stream.t[k] > gap;
    }
    if (gap_hit) continue;
    out.push_back(invariants::interpolate(stream, s).inverse() *
                  invariants::interpolate(stream, s + window));
  }
  return out;
}

}  // namespace axxb::calibrate
