// tests/support/numdiff.h: central-difference Jacobians, on vector spaces and on SO(3)/SE(3)
// with the perturbation conventions of docs/conventions.md (right: X (+) d = X exp(d)).
//
// Step and accuracy: the central difference has truncation error ~ h^2 |f'''| / 6 and rounding
// error ~ eps |f| / h; with h = 1e-6 both are near 1e-10, so comparisons against analytic
// Jacobians use a tolerance of 1e-8 (relative to max(1, |J|)).
#pragma once

#include <Eigen/Core>
#include <algorithm>

#include "axxb/lie/se3.h"

namespace axxb::testing {

inline constexpr double kNumDiffStep = 1e-6;

/// J(:, i) = (f(x + h e_i) - f(x - h e_i)) / (2 h) for f: R^N -> R^M.
template <int M, int N, typename F>
Eigen::Matrix<double, M, N> central_difference(const F& f, const Eigen::Matrix<double, N, 1>& x,
                                               double h = kNumDiffStep) {
  Eigen::Matrix<double, M, N> J;
  for (int i = 0; i < N; ++i) {
    Eigen::Matrix<double, N, 1> xp = x, xm = x;
    xp(i) += h;
    xm(i) -= h;
    const Eigen::Matrix<double, M, 1> fp = f(xp), fm = f(xm);
    J.col(i) = (fp - fm) / (2 * h);
  }
  return J;
}

/// Right difference on SO(3): log(R0^T R), the d with R = R0 exp(d).
inline Eigen::Vector3d right_minus(const axxb::lie::So3d& R, const axxb::lie::So3d& R0) {
  return (R0.inverse() * R).log();
}
/// Left difference on SO(3): log(R R0^T), the d with R = exp(d) R0.
inline Eigen::Vector3d left_minus(const axxb::lie::So3d& R, const axxb::lie::So3d& R0) {
  return (R * R0.inverse()).log();
}
/// Right difference on SE(3): log(H0^-1 H).
inline axxb::Vector6d right_minus(const axxb::lie::Se3d& H, const axxb::lie::Se3d& H0) {
  return (H0.inverse() * H).log();
}
/// Left difference on SE(3): log(H H0^-1).
inline axxb::Vector6d left_minus(const axxb::lie::Se3d& H, const axxb::lie::Se3d& H0) {
  return (H * H0.inverse()).log();
}

/// d/dd right_minus(f(x + d), f(x)) at d = 0 for f: R^N -> SO(3): the right Jacobian of f.
template <int N, typename F>
Eigen::Matrix<double, 3, N> so3_right_derivative(const F& f, const Eigen::Matrix<double, N, 1>& x,
                                                 double h = kNumDiffStep) {
  const axxb::lie::So3d f0 = f(x);
  return central_difference<3, N>(
      [&](const Eigen::Matrix<double, N, 1>& y) { return right_minus(f(y), f0); }, x, h);
}
/// d/dd left_minus(f(x + d), f(x)) at d = 0: the left Jacobian of f.
template <int N, typename F>
Eigen::Matrix<double, 3, N> so3_left_derivative(const F& f, const Eigen::Matrix<double, N, 1>& x,
                                                double h = kNumDiffStep) {
  const axxb::lie::So3d f0 = f(x);
  return central_difference<3, N>(
      [&](const Eigen::Matrix<double, N, 1>& y) { return left_minus(f(y), f0); }, x, h);
}
/// SE(3) analogue of so3_right_derivative.
template <int N, typename F>
Eigen::Matrix<double, 6, N> se3_right_derivative(const F& f, const Eigen::Matrix<double, N, 1>& x,
                                                 double h = kNumDiffStep) {
  const axxb::lie::Se3d f0 = f(x);
  return central_difference<6, N>(
      [&](const Eigen::Matrix<double, N, 1>& y) { return right_minus(f(y), f0); }, x, h);
}
/// SE(3) analogue of so3_left_derivative.
template <int N, typename F>
Eigen::Matrix<double, 6, N> se3_left_derivative(const F& f, const Eigen::Matrix<double, N, 1>& x,
                                                double h = kNumDiffStep) {
  const axxb::lie::Se3d f0 = f(x);
  return central_difference<6, N>(
      [&](const Eigen::Matrix<double, N, 1>& y) { return left_minus(f(y), f0); }, x, h);
}

/// Derivative of a vector-valued function of a rotation under a right perturbation of the input:
/// d/dd g(R exp(d)) at d = 0.
template <int M, typename G>
Eigen::Matrix<double, M, 3> so3_input_right_derivative(const G& g, const axxb::lie::So3d& R,
                                                       double h = kNumDiffStep) {
  return central_difference<M, 3>(
      [&](const Eigen::Vector3d& d) {
        return Eigen::Matrix<double, M, 1>(g(R * axxb::lie::So3d::exp(d)));
      },
      Eigen::Vector3d::Zero().eval(), h);
}
/// SE(3) analogue: d/dd g(H exp(d)) at d = 0.
template <int M, typename G>
Eigen::Matrix<double, M, 6> se3_input_right_derivative(const G& g, const axxb::lie::Se3d& H,
                                                       double h = kNumDiffStep) {
  return central_difference<M, 6>(
      [&](const axxb::Vector6d& d) {
        return Eigen::Matrix<double, M, 1>(g(H * axxb::lie::Se3d::exp(d)));
      },
      axxb::Vector6d::Zero().eval(), h);
}

/// |A - B|_max / max(1, |B|_max): the comparison used against numerical derivatives.
template <typename DA, typename DB>
double scaled_max_error(const Eigen::MatrixBase<DA>& A, const Eigen::MatrixBase<DB>& B) {
  const double scale = std::max(1.0, B.cwiseAbs().maxCoeff());
  return (A - B).cwiseAbs().maxCoeff() / scale;
}

}  // namespace axxb::testing
