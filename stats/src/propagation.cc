#include "axxb/stats/propagation.h"

#include <Eigen/Eigenvalues>
#include <array>
#include <cmath>
#include <sstream>
#include <string>

namespace axxb::stats {

using lie::Se3d;

namespace {

// A zero covariance is legal here (a Dirac delta, Ma and Chirikjian's review, Eqs. 49-55), so only
// semidefiniteness is required; the tolerance admits rounding in covariances built as products.
void validate_psd(const Matrix6d& S, const char* what) {
  if (!S.allFinite()) {
    throw InvalidArgument(std::string(what) + ": covariance has a NaN or infinite entry");
  }
  const double scale = S.cwiseAbs().maxCoeff();
  const double asym = (S - S.transpose()).cwiseAbs().maxCoeff();
  if (asym > 1e-10 * scale) {
    std::ostringstream msg;
    msg << what << ": covariance is not symmetric: max |Sigma - Sigma^T| = " << asym;
    throw InvalidArgument(msg.str());
  }
  const Matrix6d Ss = 0.5 * (S + S.transpose());
  const double min_eig =
      Eigen::SelfAdjointEigenSolver<Matrix6d>(Ss, Eigen::EigenvaluesOnly).eigenvalues()(0);
  if (min_eig < -1e-12 * scale) {
    std::ostringstream msg;
    msg << what << ": covariance is not positive semidefinite: smallest eigenvalue " << min_eig;
    throw InvalidArgument(msg.str());
  }
}

// ad(E_i) for the standard basis of se(3), (omega, v) order.
const std::array<Matrix6d, 6>& ad_basis() {
  static const std::array<Matrix6d, 6> basis = [] {
    std::array<Matrix6d, 6> b;
    for (int i = 0; i < 6; ++i) b[i] = lie::ad<double>(Vector6d::Unit(i));
    return b;
  }();
  return basis;
}

// Ad(M2^-1) Sigma1 Ad(M2^-1)^T, symmetrized.
Matrix6d transported(const Se3d& M2, const Matrix6d& Sigma1) {
  const Matrix6d Ad = lie::adjoint<double>(M2.inverse());
  const Matrix6d A = Ad * Sigma1 * Ad.transpose();
  return 0.5 * (A + A.transpose());
}

}  // namespace

Matrix6d expected_ad_squared(const Matrix6d& A) {
  const std::array<Matrix6d, 6>& E = ad_basis();
  Matrix6d out = Matrix6d::Zero();
  for (int i = 0; i < 6; ++i) {
    for (int j = 0; j < 6; ++j) {
      if (A(i, j) != 0) out.noalias() += A(i, j) * (E[i] * E[j]);
    }
  }
  return out;
}

Matrix6d second_order_correction(const Matrix6d& A, const Matrix6d& B) {
  const std::array<Matrix6d, 6>& E = ad_basis();
  // E[(ad_a b)(ad_a b)^T] = E[ad_a B ad_a^T] = sum_ij A_ij ad(E_i) B ad(E_j)^T (a linear in E_i).
  Matrix6d quad = Matrix6d::Zero();
  for (int i = 0; i < 6; ++i) {
    const Matrix6d EiB = E[i] * B;
    for (int j = 0; j < 6; ++j) {
      if (A(i, j) != 0) quad.noalias() += A(i, j) * (EiB * E[j].transpose());
    }
  }
  const Matrix6d A2 = expected_ad_squared(A);
  const Matrix6d B2 = expected_ad_squared(B);
  const Matrix6d C =
      0.25 * quad + (A2 * B + B * A2.transpose() + B2 * A + A * B2.transpose()) / 12.0;
  return 0.5 * (C + C.transpose());
}

PoseDistribution convolve_first_order(const Se3d& M1, const Matrix6d& Sigma1, const Se3d& M2,
                                      const Matrix6d& Sigma2) {
  validate_psd(Sigma1, "convolve_first_order (Sigma1)");
  validate_psd(Sigma2, "convolve_first_order (Sigma2)");
  const Matrix6d S = transported(M2, Sigma1) + 0.5 * (Sigma2 + Sigma2.transpose());
  return {M1 * M2, S};
}

PoseDistribution convolve_second_order(const Se3d& M1, const Matrix6d& Sigma1, const Se3d& M2,
                                       const Matrix6d& Sigma2) {
  validate_psd(Sigma1, "convolve_second_order (Sigma1)");
  validate_psd(Sigma2, "convolve_second_order (Sigma2)");
  const Matrix6d A = transported(M2, Sigma1);
  const Matrix6d B = 0.5 * (Sigma2 + Sigma2.transpose());
  return {M1 * M2, A + B + second_order_correction(A, B)};
}

Se3Gaussian convolve(const Se3Gaussian& g1, const Se3Gaussian& g2, PropagationOrder order) {
  const PoseDistribution d =
      order == PropagationOrder::kFirst
          ? convolve_first_order(g1.mean(), g1.covariance(), g2.mean(), g2.covariance())
          : convolve_second_order(g1.mean(), g1.covariance(), g2.mean(), g2.covariance());
  return Se3Gaussian(d.mean, d.covariance);
}

}  // namespace axxb::stats
