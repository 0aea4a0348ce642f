// axxb/stats/random.h: seeded random distributions for property tests and simulations:
// random rotations and poses, anisotropic Gaussians on SO(3) and SE(3) with chosen principal
// standard deviations and frames, random covariances (SPD), and mixtures of Gaussians.
//
// Plain C++17 on Eigen, header-only except for the Gaussian classes (axxb::stats), and free of
// RapidCheck, so user code can drive it from any test framework. Every function takes the
// caller's uniform random bit generator (e.g. std::mt19937_64 seeded by the test); the draws are
// portable across standard libraries (sampling.h). Tangent order (omega, v), right
// perturbations: a sample of a Gaussian is M exp(x) (gaussian.h).
#pragma once

#include <Eigen/Core>
#include <Eigen/QR>
#include <cmath>
#include <cstddef>
#include <sstream>
#include <type_traits>
#include <utility>
#include <vector>

#include "axxb/lie/se3.h"
#include "axxb/stats/gaussian.h"
#include "axxb/stats/sampling.h"

namespace axxb::stats {

/// A rotation by exactly `angle` rad about an axis uniform on the sphere.
template <typename URBG>
lie::So3d random_rotation_with_angle(URBG& rng, double angle) {
  return lie::So3d::exp(angle * random_unit_vector(rng));
}

/// A random pose: rotation uniform on SO(3) (Haar), translation ~ N(0, translation_std^2 I) (m).
/// Throws InvalidArgument if translation_std < 0 or not finite.
template <typename URBG>
lie::Se3d random_pose(URBG& rng, double translation_std = 1.0) {
  if (!(translation_std >= 0) || !std::isfinite(translation_std)) {
    throw InvalidArgument("random_pose: translation_std must be finite and >= 0");
  }
  const lie::So3d R = uniform_rotation(rng);
  return lie::Se3d(R, translation_std * standard_normal_vector<3>(rng));
}

/// exp(hat6(angle n, v_norm u)) with n, u independent and uniform on the sphere: a screw motion
/// of rotation angle `angle` (rad) and |v| = v_norm (m). docs/math.md 6 uses angle 0.8, v_norm 0.3.
template <typename URBG>
lie::Se3d random_pose_with_screw(URBG& rng, double angle, double v_norm) {
  Vector6d xi;
  xi << angle * random_unit_vector(rng), v_norm * random_unit_vector(rng);
  return lie::Se3d::exp(xi);
}

/// A random orthogonal N x N matrix, Haar-distributed on O(N): Q of the QR factorization of a
/// matrix of N(0, 1) entries, with the columns' signs fixed so that diag(R) > 0 (Mezzadri 2007).
template <int N, typename URBG>
Eigen::Matrix<double, N, N> random_orthogonal(URBG& rng) {
  Eigen::Matrix<double, N, N> G;
  for (int j = 0; j < N; ++j) G.col(j) = standard_normal_vector<N>(rng);
  const Eigen::HouseholderQR<Eigen::Matrix<double, N, N>> qr(G);
  Eigen::Matrix<double, N, N> Q = qr.householderQ();
  const Eigen::Matrix<double, N, N> R = qr.matrixQR().template triangularView<Eigen::Upper>();
  for (int j = 0; j < N; ++j) {
    if (R(j, j) < 0) Q.col(j) = -Q.col(j);
  }
  return Q;
}

/// A random SPD N x N matrix Q diag(lambda) Q^T: Q Haar on O(N), eigenvalues lambda log-uniform
/// on [min_eig, max_eig] (so the condition number is at most max_eig/min_eig).
/// Throws InvalidArgument unless 0 < min_eig <= max_eig, both finite.
template <int N, typename URBG>
Eigen::Matrix<double, N, N> random_spd(URBG& rng, double min_eig, double max_eig) {
  if (!(min_eig > 0) || !(min_eig <= max_eig) || !std::isfinite(max_eig)) {
    throw InvalidArgument("random_spd: need finite 0 < min_eig <= max_eig");
  }
  const Eigen::Matrix<double, N, N> Q = random_orthogonal<N>(rng);
  Eigen::Matrix<double, N, 1> lambda;
  const double a = std::log(min_eig), b = std::log(max_eig);
  for (int i = 0; i < N; ++i) lambda(i) = std::exp(uniform(rng, a, b));
  const Eigen::Matrix<double, N, N> S = Q * lambda.asDiagonal() * Q.transpose();
  return 0.5 * (S + S.transpose());
}

/// docs/math.md 5's covariance generator: s^2 D C D with C = L L^T / 6 + 0.2 I, L a 6x6 matrix of
/// N(0, 1) entries, D = diag(1, 1, 1, d, d, d), d = translation_scale (m/rad; docs/math.md uses
/// 0.5). Correlated between all six coordinates. Throws InvalidArgument unless s > 0 and
/// translation_scale > 0.
template <typename URBG>
Matrix6d random_wishart_covariance(URBG& rng, double s, double translation_scale = 0.5) {
  if (!(s > 0) || !(translation_scale > 0) || !std::isfinite(s) ||
      !std::isfinite(translation_scale)) {
    throw InvalidArgument("random_wishart_covariance: need finite s > 0, translation_scale > 0");
  }
  Matrix6d L;
  for (int i = 0; i < 6; ++i) {
    for (int j = 0; j < 6; ++j) L(i, j) = standard_normal(rng);
  }
  const Matrix6d C = L * L.transpose() / 6.0 + 0.2 * Matrix6d::Identity();
  Vector6d d;
  d << 1, 1, 1, translation_scale, translation_scale, translation_scale;
  const Matrix6d S = s * s * d.asDiagonal() * C * d.asDiagonal();
  return 0.5 * (S + S.transpose());
}

/// P diag(stds^2) P^T: the covariance whose principal axes are the columns of `frame` with
/// standard deviations `stds` along them. Throws InvalidArgument unless every std is > 0 and
/// finite.
inline Eigen::Matrix3d principal_covariance(const Eigen::Vector3d& stds, const lie::So3d& frame) {
  if (!(stds.minCoeff() > 0) || !stds.allFinite()) {
    throw InvalidArgument("principal_covariance: standard deviations must be finite and > 0");
  }
  const Eigen::Matrix3d& P = frame.matrix();
  const Eigen::Matrix3d S = P * stds.array().square().matrix().asDiagonal() * P.transpose();
  return 0.5 * (S + S.transpose());
}

/// Block-diagonal SE(3) covariance in (omega, v): rotation block principal_covariance(rot_stds,
/// rot_frame) (rad^2), translation block principal_covariance(trans_stds, trans_frame) (m^2),
/// no rotation-translation correlation (the data model of docs/math.md 6).
inline Matrix6d pose_covariance(const Eigen::Vector3d& rot_stds, const lie::So3d& rot_frame,
                                const Eigen::Vector3d& trans_stds, const lie::So3d& trans_frame) {
  Matrix6d S = Matrix6d::Zero();
  S.topLeftCorner<3, 3>() = principal_covariance(rot_stds, rot_frame);
  S.bottomRightCorner<3, 3>() = principal_covariance(trans_stds, trans_frame);
  return S;
}

/// An SO(3) Gaussian with mean `mean` and principal stds `stds` (rad) along a random principal
/// frame (uniform on SO(3)).
template <typename URBG>
So3Gaussian random_anisotropic_so3_gaussian(URBG& rng, const lie::So3d& mean,
                                            const Eigen::Vector3d& stds) {
  return So3Gaussian(mean, principal_covariance(stds, uniform_rotation(rng)));
}

/// An SE(3) Gaussian with mean `mean`, rotation principal stds rot_stds (rad) and translation
/// principal stds trans_stds (m), each along its own random principal frame (uniform on SO(3)):
/// docs/math.md 6's x = (P_r diag(rot_stds) g1, P_t diag(trans_stds) g2).
template <typename URBG>
Se3Gaussian random_anisotropic_gaussian(URBG& rng, const lie::Se3d& mean,
                                        const Eigen::Vector3d& rot_stds,
                                        const Eigen::Vector3d& trans_stds) {
  const lie::So3d Pr = uniform_rotation(rng);
  const lie::So3d Pt = uniform_rotation(rng);
  return Se3Gaussian(mean, pose_covariance(rot_stds, Pr, trans_stds, Pt));
}

/// n independent draws of dist.sample(rng) (any type with a templated sample(URBG&)).
template <typename Dist, typename URBG>
auto sample_n(const Dist& dist, URBG& rng, std::size_t n) {
  std::vector<decltype(dist.sample(rng))> out;
  out.reserve(n);
  for (std::size_t i = 0; i < n; ++i) out.push_back(dist.sample(rng));
  return out;
}

/// A finite mixture sum_k w_k g_k of Gaussians (G = So3Gaussian or Se3Gaussian), weights
/// normalized to sum 1. Use it for multimodal test data (e.g. the bimodal +-pi/2 sets that the
/// group mean must refuse, docs/math.md 2).
template <typename G>
class GaussianMixture {
 public:
  using Group = std::decay_t<decltype(std::declval<const G&>().mean())>;

  /// Throws InvalidArgument on empty components, a size mismatch, or a weight that is negative
  /// or not finite, or weights summing to 0.
  GaussianMixture(std::vector<double> weights, std::vector<G> components)
      : weights_(std::move(weights)), components_(std::move(components)) {
    if (components_.empty()) throw InvalidArgument("GaussianMixture: no components");
    if (weights_.size() != components_.size()) {
      std::ostringstream msg;
      msg << "GaussianMixture: " << weights_.size() << " weights for " << components_.size()
          << " components";
      throw InvalidArgument(msg.str());
    }
    double total = 0;
    for (double w : weights_) {
      if (!(w >= 0) || !std::isfinite(w)) {
        throw InvalidArgument("GaussianMixture: weights must be finite and >= 0");
      }
      total += w;
    }
    if (!(total > 0)) throw InvalidArgument("GaussianMixture: weights sum to 0");
    for (double& w : weights_) w /= total;
  }

  const std::vector<double>& weights() const { return weights_; }
  const std::vector<G>& components() const { return components_; }

  /// sum_k w_k rho_k(H) with the component density of Ma and Chirikjian's review (gaussian.h,
  /// docs/math.md 14 (b)).
  double density(const Group& H) const {
    double p = 0;
    for (std::size_t k = 0; k < components_.size(); ++k)
      p += weights_[k] * components_[k].density(H);
    return p;
  }
  /// sum_k w_k p_k(H) with the exact component densities (gaussian.h).
  double exact_density(const Group& H, int wraps = 0) const {
    double p = 0;
    for (std::size_t k = 0; k < components_.size(); ++k) {
      p += weights_[k] * components_[k].exact_density(H, wraps);
    }
    return p;
  }

  /// Index of a component drawn with probabilities w_k (inverse CDF of one uniform).
  template <typename URBG>
  std::size_t sample_component(URBG& rng) const {
    const double u = uniform01(rng);
    double c = 0;
    for (std::size_t k = 0; k + 1 < weights_.size(); ++k) {
      c += weights_[k];
      if (u < c) return k;
    }
    return weights_.size() - 1;
  }
  /// A draw: component k ~ w, then a sample of g_k.
  template <typename URBG>
  Group sample(URBG& rng) const {
    return components_[sample_component(rng)].sample(rng);
  }

 private:
  std::vector<double> weights_;
  std::vector<G> components_;
};

using So3GaussianMixture = GaussianMixture<So3Gaussian>;
using Se3GaussianMixture = GaussianMixture<Se3Gaussian>;

}  // namespace axxb::stats
