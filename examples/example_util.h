// examples/example_util.h: the few helpers the example programs share (synthetic motions with
// known truth, error metrics). Conventions: X = T_hand_eye, A_i = P_i^-1 P_j (hand frame),
// B_i = Q_i^-1 Q_j (eye frame), A_i X = X B_i; tangent vectors (omega, v), right perturbations.
#pragma once

#include <algorithm>
#include <cstdio>
#include <random>
#include <vector>

#include "axxb/axxb.h"

namespace axxb::examples {

/// The hand-eye transform every example tries to recover (rad, m).
inline lie::Se3d true_hand_eye() {
  return lie::Se3d::exp((Vector6d() << 0.4, -0.9, 1.3, 0.05, -0.12, 0.08).finished());
}

/// n hand motions A_i = exp(mu + diag(s) n_i), n_i ~ N(0, I). The three rotation spreads differ,
/// as the Batch method needs distinct eigenvalues of the rotation covariance (docs/math.md 4).
inline std::vector<lie::Se3d> hand_motions(std::size_t n, std::mt19937_64& rng) {
  const Vector6d mu = (Vector6d() << 0.3, 0.2, -0.1, 0.1, 0.0, 0.05).finished();
  const Vector6d s = (Vector6d() << 0.25, 0.45, 0.7, 0.1, 0.2, 0.3).finished();
  std::vector<lie::Se3d> A;
  for (std::size_t i = 0; i < n; ++i) {
    const Vector6d xi = mu + s.cwiseProduct(stats::standard_normal_vector<6>(rng));
    A.push_back(lie::Se3d::exp(xi));
  }
  return A;
}

/// Eye motions B_i = X^-1 A_i X exp(eta_i), eta_i ~ N(0, sigma^2 I6) (rad and m).
inline std::vector<lie::Se3d> eye_motions(const std::vector<lie::Se3d>& A, const lie::Se3d& X,
                                          double sigma, std::mt19937_64& rng) {
  std::vector<lie::Se3d> B;
  for (const lie::Se3d& a : A) {
    const lie::Se3d b = X.inverse() * a * X;
    B.push_back(sigma > 0 ? b * lie::Se3d::exp(sigma * stats::standard_normal_vector<6>(rng)) : b);
  }
  return B;
}

/// Rotation error ||log(R_true^T R_est)|| (rad) and relative translation error.
struct Errors {
  double rotation = 0, translation = 0;
};
inline Errors errors(const lie::Se3d& truth, const lie::Se3d& est) {
  return {lie::rotation_error(truth.so3(), est.so3()),
          lie::translation_error(truth.translation(), est.translation())};
}

}  // namespace axxb::examples
