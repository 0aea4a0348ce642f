// The split-half agreement of a calibration (pipeline.h, calibrate.h HalvesAgreement): the two
// halves of the eye log refitted alone, started at the full answer, and their difference
// measured against the uncertainty each half reports.
#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <Eigen/LU>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>

#include "pipeline.h"

namespace axxb::calibrate::detail {

namespace {

// The eye samples of eye with first_half ? t < split : t >= split.
PoseStream half_of(const PoseStream& eye, double split, bool first_half) {
  PoseStream h;
  for (std::size_t k = 0; k < eye.size(); ++k) {
    if ((eye.t[k] < split) == first_half) {
      h.t.push_back(eye.t[k]);
      h.pose.push_back(eye.pose[k]);
    }
  }
  return h;
}

// delta^T (C1 + C2)^-1 delta (NaN when a covariance is missing or the sum is singular).
double mahalanobis2(const Vector6d& delta, const std::optional<Matrix6d>& C1,
                    const std::optional<Matrix6d>& C2) {
  if (!C1 || !C2) return std::numeric_limits<double>::quiet_NaN();
  const Eigen::LDLT<Matrix6d> ldlt(*C1 + *C2);
  if (ldlt.info() != Eigen::Success || !(ldlt.vectorD().minCoeff() > 0)) {
    return std::numeric_limits<double>::quiet_NaN();
  }
  return delta.dot(ldlt.solve(delta));
}

double z_score(double a, double b, double sa, double sb) { return (a - b) / std::hypot(sa, sb); }

}  // namespace

Result<HalvesAgreement> split_halves(const PoseStream& hand, const PoseStream& eye,
                                     const Calibration& cal, const CalibrateOptions& o) {
  const auto t0 = std::chrono::steady_clock::now();
  HalvesAgreement h;
  h.split_time = 0.5 * (eye.front() + eye.back());
  CalibrateOptions ho = o;
  ho.split_halves = false;
  ho.progress = nullptr;
  if (ho.covariance_bandwidth <= 0) {
    ho.covariance_bandwidth = cal.diagnostics.covariance_estimator.bandwidth_s;
  }
  const InitialGuess start{cal.X, cal.time_offset, cal.W};
  const PoseStream first = half_of(eye, h.split_time, true);
  const PoseStream second = half_of(eye, h.split_time, false);
  if (std::min(first.size(), second.size()) < std::max<std::size_t>(o.min_correspondences, 2)) {
    return Error{ErrorCode::kTooFewSamples, "a half of the eye log has too few samples"};
  }
  Result<Calibration> a = refine(hand, first, start, ho);
  if (!a.ok()) return with_context(a.error(), "first half");
  Result<Calibration> b = refine(hand, second, start, ho);
  if (!b.ok()) return with_context(b.error(), "second half");
  h.inliers_first = a->inliers;
  h.inliers_second = b->inliers;
  const lie::Se3d D = a->X.inverse() * b->X;
  h.rotation_deg = D.so3().log().norm() * kRadToDeg;
  h.translation = (a->X.translation() - b->X.translation()).norm();
  const Vector6d delta = D.log();
  h.d2 = mahalanobis2(delta, a->covariance, b->covariance);
  h.d2_iid = mahalanobis2(delta, a->covariance_iid, b->covariance_iid);
  h.tau_z = z_score(a->time_offset, b->time_offset, a->time_offset_std, b->time_offset_std);
  h.tau_z_iid =
      z_score(a->time_offset, b->time_offset, a->time_offset_std_iid, b->time_offset_std_iid);
  h.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return h;
}

}  // namespace axxb::calibrate::detail
