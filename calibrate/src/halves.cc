// The split-half agreement of a calibration (pipeline.h, calibrate.h HalvesAgreement): the two
// halves of the eye log refitted alone, started at the full answer, and their difference
// measured against the uncertainty each half reports.
#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <Eigen/LU>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <exception>
#include <limits>
#include <optional>

#include "pipeline.h"

namespace axxb::calibrate::detail {

namespace {

// The eye samples of eye with first_half ? t < split : t >= split.
PoseStream half_of(const PoseStream& eye, double split, bool first_half) {
  PoseStream h;
  h.t.reserve(eye.size() / 2 + 1);
  h.pose.reserve(eye.size() / 2 + 1);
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

Result<HalvesAgreement> split_halves(const HandLog& hand, const PoseStream& eye,
                                     const Calibration& cal, const CalibrateOptions& o) {
  const auto t0 = std::chrono::steady_clock::now();
  HalvesAgreement h;
  h.split_time = 0.5 * (eye.front() + eye.back());
  CalibrateOptions ho = o;
  ho.split_halves = false;
  ho.progress = nullptr;  // the halves may run on other threads
  if (ho.covariance_bandwidth <= 0) {
    ho.covariance_bandwidth = cal.diagnostics.covariance_estimator.bandwidth_s;
  }
  const InitialGuess start{cal.X, cal.time_offset, cal.W};
  const PoseStream halves[2] = {half_of(eye, h.split_time, true),
                                half_of(eye, h.split_time, false)};
  if (std::min(halves[0].size(), halves[1].size()) <
      std::max<std::size_t>(o.min_correspondences, 2)) {
    return Error{ErrorCode::kTooFewSamples, "a half of the eye log has too few samples"};
  }
  // Both halves at once, the threads shared between them (each refinement's answer does not
  // depend on its thread count, so neither does the agreement).
  const int threads = thread_count(o);
  ho.threads = std::max(1, threads / 2);
  std::optional<Result<Calibration>> fit[2];
  std::exception_ptr thrown[2];
  parallel_for(2, threads, [&](std::size_t i) {
    try {
      fit[i] = refine_on(hand, halves[i], start, ho);
    } catch (...) {
      thrown[i] = std::current_exception();
    }
  });
  for (const std::exception_ptr& e : thrown) {
    if (e) std::rethrow_exception(e);
  }
  const Result<Calibration>& a = *fit[0];
  const Result<Calibration>& b = *fit[1];
  if (!a.ok()) return with_context(a.error(), "first half");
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
