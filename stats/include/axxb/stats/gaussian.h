// axxb/stats/gaussian.h: Gaussians on SO(3) and SE(3) in exponential coordinates
// (Ma and Chirikjian's review, Section 3.8.1; docs/math.md sections 1-2 for the conventions).
//
// The model. A Gaussian with mean M and covariance Sigma is the law of
//     H = M exp(hat(x)),   x ~ N(0, Sigma),
// with x = (omega, v) in SE(3) (rotation first) or x = omega in SO(3): the perturbation is on the
// RIGHT, and the deviation of H from M is x = log^v(M^-1 H) (principal log, angle in [0, pi]),
// the same convention as the group mean and covariance of mean.h (docs/math.md 2; Ma and
// Chirikjian's review, Eqs. 50-51).
//
// The measure. Densities are with respect to the Haar measure dH of the group (SE(3) is
// unimodular, so left and right Haar measures agree; Ma and Chirikjian's review, Appendix A, Eq.
// 74), normalized to agree with Lebesgue measure in exponential coordinates at the identity:
//     dH = |det J_r(x)| dx,   |det J_r| = j(theta)^k,   j(theta) = (sin(theta/2) / (theta/2))^2,
// with k = 1 for SO(3) and k = 2 for SE(3) (the SE(3) Jacobian is block triangular with two
// copies of the SO(3) one), theta = |omega|. With this normalization vol(SO(3)) = 8 pi^2, and on
// SE(3) dH = dR dt (t in metres).
//
// Two densities are offered:
//  * density / log_density: the review's form (Section 3.8.1, the unnumbered definition
//    between Eqs. 47 and 48),
//        rho(H; M, Sigma) = exp(-F/2) / ((2 pi)^(N/2) |Sigma|^(1/2)),  F = x^T Sigma^-1 x,
//    N = 6 for SE(3) (the review's (2 pi)^3) and N = 3 for SO(3). In exponential coordinates it
//    is exactly the Euclidean Gaussian N(x; 0, Sigma). As a density on the group it is an
//    approximation for small Sigma, for two reasons: it omits the factor 1/|det J_r(x)|, and it
//    ignores the probability mass with |omega| > pi that wraps around the cut locus. Hence
//        int rho dH = E[ j(theta)^k 1{theta < pi} ] = 1 - tr(Sigma_omega_omega) k/12 +
//        O(|Sigma|^2).
//  * exact_density / exact_log_density: the density of the law of H = M exp(x) itself,
//        p(H) = sum_m N(x_m; 0, Sigma) / j(|omega_m|)^k,
//    summed over the preimages x_m of M^-1 H under exp: omega_m = (theta + 2 pi m) n for
//    |m| <= wraps (m = 0 is the principal log), v_m = J_l(omega_m)^-1 t. With wraps = 0 it is
//    exact up to the mass beyond the cut locus (negligible for rotation stds below ~0.5 rad).
//    With wraps > 0 note that every shell |omega| = 2 pi m maps to the identity rotation, so
//    the wrapped density has an integrable singularity there (+inf at angle exactly 0).
#pragma once

#include <Eigen/Core>

#include "axxb/lie/se3.h"
#include "axxb/stats/sampling.h"

namespace axxb::stats {

/// j(theta) = (sin(theta/2)/(theta/2))^2 = 2 (1 - cos theta)/theta^2 = det J_l(omega) =
/// det J_r(omega) on SO(3), theta = |omega| (any theta >= 0; 1 at theta = 0).
double so3_jacobian_determinant(double theta);

/// Throws InvalidArgument unless Sigma is finite, symmetric (|Sigma - Sigma^T|_max <=
/// 1e-10 |Sigma|_max) and positive definite (Cholesky succeeds and the smallest eigenvalue is
/// > 0). what names the caller in the message.
void validate_covariance(const Eigen::Ref<const Eigen::MatrixXd>& Sigma, const char* what);

/// Gaussian on SO(3): R = M exp(hat(omega)), omega ~ N(0, Sigma), Sigma 3x3 SPD (rad^2).
class So3Gaussian {
 public:
  static constexpr int kDim = 3;

  /// Throws InvalidArgument unless covariance is finite, symmetric and positive definite
  /// (validate_covariance). The stored covariance is the symmetrized input.
  So3Gaussian(const lie::So3d& mean, const Eigen::Matrix3d& covariance);

  const lie::So3d& mean() const { return mean_; }
  const Eigen::Matrix3d& covariance() const { return Sigma_; }
  /// Lower Cholesky factor L, L L^T = Sigma.
  const Eigen::Matrix3d& covariance_sqrt() const { return L_; }
  /// Sigma^-1 (symmetrized).
  const Eigen::Matrix3d& precision() const { return Sigma_inv_; }

  /// x = log^v(M^T R) (rad), principal branch.
  Eigen::Vector3d deviation(const lie::So3d& R) const;
  /// F = x^T Sigma^-1 x with x = deviation(R).
  double mahalanobis_squared(const lie::So3d& R) const;
  /// log N(x; 0, Sigma) = -F/2 - (3/2) log(2 pi) - (1/2) log|Sigma| for a tangent vector x.
  double tangent_log_density(const Eigen::Vector3d& x) const;
  /// The review's form (header comment): log rho(R) = tangent_log_density(deviation(R)).
  double log_density(const lie::So3d& R) const;
  double density(const lie::So3d& R) const;
  /// The exact density of the law of M exp(x) w.r.t. the Haar measure (vol 8 pi^2), summed
  /// over the 1 + 2 wraps preimages (header comment). Throws InvalidArgument if wraps < 0.
  double exact_log_density(const lie::So3d& R, int wraps = 0) const;
  double exact_density(const lie::So3d& R, int wraps = 0) const;
  /// The integral of the review's rho over SO(3): E[j(|x|) 1{|x| < pi}], estimated here by the
  /// second-order expansion 1 - tr(Sigma)/12 (relative error O(|Sigma|^2)).
  double review_normalization_estimate() const;

  /// x ~ N(0, Sigma): L z with z standard normal.
  template <typename URBG>
  Eigen::Vector3d sample_tangent(URBG& rng) const {
    return L_ * standard_normal_vector<3>(rng);
  }
  /// R = M exp(hat(x)), x = sample_tangent(rng).
  template <typename URBG>
  lie::So3d sample(URBG& rng) const {
    return mean_ * lie::So3d::exp(sample_tangent(rng));
  }

 private:
  lie::So3d mean_;
  Eigen::Matrix3d Sigma_, L_, Sigma_inv_;
  double log_norm_ = 0;  // (3/2) log(2 pi) + (1/2) log|Sigma|
};

/// Gaussian on SE(3): H = M exp(hat6(x)), x = (omega, v) ~ N(0, Sigma), Sigma 6x6 SPD in the
/// (omega, v) order (rad^2, rad m, m^2). Ma and Chirikjian's review, Section 3.8.1.
class Se3Gaussian {
 public:
  static constexpr int kDim = 6;

  /// Throws InvalidArgument unless covariance is finite, symmetric and positive definite
  /// (validate_covariance). The stored covariance is the symmetrized input.
  Se3Gaussian(const lie::Se3d& mean, const Matrix6d& covariance);

  const lie::Se3d& mean() const { return mean_; }
  const Matrix6d& covariance() const { return Sigma_; }
  /// Lower Cholesky factor L, L L^T = Sigma.
  const Matrix6d& covariance_sqrt() const { return L_; }
  /// Sigma^-1 (symmetrized).
  const Matrix6d& precision() const { return Sigma_inv_; }

  /// x = log^v(M^-1 H) = (omega, J_l^-1(omega) t), principal branch.
  Vector6d deviation(const lie::Se3d& H) const;
  /// F(M^-1 H) = x^T Sigma^-1 x (the review's F).
  double mahalanobis_squared(const lie::Se3d& H) const;
  /// log N(x; 0, Sigma) = -F/2 - 3 log(2 pi) - (1/2) log|Sigma| for a tangent vector x.
  double tangent_log_density(const Vector6d& x) const;
  /// The review's form: log rho(H; M, Sigma) = tangent_log_density(deviation(H)).
  double log_density(const lie::Se3d& H) const;
  double density(const lie::Se3d& H) const;
  /// The exact density of the law of M exp(x) w.r.t. dH = dR dt (vol SO(3) = 8 pi^2), summed
  /// over 1 + 2 wraps preimages (header comment). Throws InvalidArgument if wraps < 0.
  double exact_log_density(const lie::Se3d& H, int wraps = 0) const;
  double exact_density(const lie::Se3d& H, int wraps = 0) const;
  /// Second-order estimate of the integral of the review's rho: 1 - tr(Sigma_omega_omega)/6.
  double review_normalization_estimate() const;
  /// The rotation marginal: an So3Gaussian with mean R_M and covariance Sigma_omega_omega
  /// (exact: the rotation of M exp(x) is R_M exp(omega)).
  So3Gaussian rotation_marginal() const;

  /// x ~ N(0, Sigma): L z with z standard normal.
  template <typename URBG>
  Vector6d sample_tangent(URBG& rng) const {
    return L_ * standard_normal_vector<6>(rng);
  }
  /// H = M exp(hat6(x)), x = sample_tangent(rng).
  template <typename URBG>
  lie::Se3d sample(URBG& rng) const {
    return mean_ * lie::Se3d::exp(sample_tangent(rng));
  }

 private:
  lie::Se3d mean_;
  Matrix6d Sigma_, L_, Sigma_inv_;
  double log_norm_ = 0;  // 3 log(2 pi) + (1/2) log|Sigma|
};

}  // namespace axxb::stats
