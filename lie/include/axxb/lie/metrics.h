// axxb/lie/metrics.h: error metrics of Ma and Chirikjian's review, Section 4.2.1 (Eqs. 67-73).
#pragma once

#include <algorithm>
#include <cmath>
#include <vector>

#include "axxb/lie/se3.h"

namespace axxb::lie {

/// Eq. 67: |R_true - R_est|_F. Equals 2 sqrt(2) sin(theta/2) for an error angle theta.
inline double rotation_error_matrix(const So3d& R_true, const So3d& R_est) {
  return (R_true.matrix() - R_est.matrix()).norm();
}

/// Eq. 68: |q_true - q_est| with the sign of q_est chosen so that q_true . q_est >= 0
/// (otherwise the metric is 2 for identical rotations). Equals 2 sin(theta/4) (docs/math.md 8.17).
inline double rotation_error_quaternion(const So3d& R_true, const So3d& R_est) {
  const Eigen::Vector4d a = R_true.quaternion().coeffs(), b = R_est.quaternion().coeffs();
  return std::min((a - b).norm(), (a + b).norm());
}

/// Eq. 69, corrected (docs/math.md 8.16): |R_true^T R_est - I|_F = 2 sqrt(2) sin(theta/2). The
/// review's |R_true^T R_est| is the constant sqrt(3).
inline double rotation_error_relative(const So3d& R_true, const So3d& R_est) {
  return (R_true.matrix().transpose() * R_est.matrix() - Eigen::Matrix3d::Identity()).norm();
}

/// Eq. 70: |log^v(R_true^T R_est)|, the error angle in radians. axxb's default metric.
inline double rotation_error(const So3d& R_true, const So3d& R_est) {
  return (R_true.inverse() * R_est).angle();
}

/// Eq. 71: |t_true - t_est| / |t_true|. Precondition: t_true != 0 (throws InvalidArgument).
inline double translation_error(const Eigen::Vector3d& t_true, const Eigen::Vector3d& t_est) {
  const double n = t_true.norm();
  if (!(n > 0))
    throw InvalidArgument("translation_error: |t_true| is zero; the relative error is undefined");
  return (t_true - t_est).norm() / n;
}

/// Eqs. 72-73: root mean square over trials, sqrt(mean(E_i^2)). Throws on an empty set.
inline double rms(const std::vector<double>& errors) {
  if (errors.empty()) throw InvalidArgument("rms of an empty set");
  double s = 0;
  for (double e : errors) s += e * e;
  return std::sqrt(s / static_cast<double>(errors.size()));
}

}  // namespace axxb::lie
