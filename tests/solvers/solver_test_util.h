// Test data for the hand-eye solvers: random X, motions A_i with chosen rotation angles, and
// B_i = X^-1 A_i X (optionally with noise on B).
#pragma once

#include <cmath>
#include <random>
#include <vector>

#include "axxb/lie/se3.h"

namespace axxb::solvers::testing {

inline Eigen::Vector3d random_unit(std::mt19937& rng) {
  std::normal_distribution<double> g;
  Eigen::Vector3d v;
  do {
    v = Eigen::Vector3d(g(rng), g(rng), g(rng));
  } while (v.norm() < 1e-6);
  return v.normalized();
}

/// Uniform on SO(3) (normalized Gaussian quaternion).
inline lie::So3d random_rotation(std::mt19937& rng) {
  std::normal_distribution<double> g;
  Eigen::Quaterniond q(g(rng), g(rng), g(rng), g(rng));
  return lie::So3d::from_quaternion(q.normalized());
}

/// Random X: uniform rotation, |t| = 0.3 in a random direction.
inline lie::Se3d random_x(std::mt19937& rng) {
  return lie::Se3d(random_rotation(rng), 0.3 * random_unit(rng));
}

/// Motions with the given rotation angles about random axes and translations of ~0.5.
inline std::vector<lie::Se3d> motions_with_angles(const std::vector<double>& angles,
                                                  std::mt19937& rng) {
  std::normal_distribution<double> g;
  std::vector<lie::Se3d> A;
  for (double th : angles) {
    const Eigen::Vector3d t(0.5 * g(rng), 0.5 * g(rng), 0.5 * g(rng));
    A.emplace_back(lie::So3d::exp(th * random_unit(rng)), t);
  }
  return A;
}

/// n angles evenly spread over [lo, hi] (radians).
inline std::vector<double> spread_angles(int n, double lo, double hi) {
  std::vector<double> a;
  for (int i = 0; i < n; ++i) a.push_back(n == 1 ? lo : lo + (hi - lo) * i / (n - 1));
  return a;
}

/// B_i = X^-1 A_i X exp(eta_i), eta ~ N(0, diag(sr^2 I3, st^2 I3)).
inline std::vector<lie::Se3d> eye_motions(const std::vector<lie::Se3d>& A, const lie::Se3d& X,
                                          std::mt19937& rng, double sr = 0, double st = 0) {
  std::normal_distribution<double> g;
  std::vector<lie::Se3d> B;
  const lie::Se3d Xi = X.inverse();
  for (const lie::Se3d& a : A) {
    lie::Se3d b = Xi * a * X;
    if (sr > 0 || st > 0) {
      Vector6d eta;
      eta << sr * g(rng), sr * g(rng), sr * g(rng), st * g(rng), st * g(rng), st * g(rng);
      b = b * lie::Se3d::exp(eta);
    }
    B.push_back(b);
  }
  return B;
}

inline double rotation_error(const lie::Se3d& X, const lie::Se3d& Y) {
  return (X.so3().inverse() * Y.so3()).angle();
}
inline double translation_error(const lie::Se3d& X, const lie::Se3d& Y) {
  return (X.translation() - Y.translation()).norm() / X.translation().norm();
}

}  // namespace axxb::solvers::testing
