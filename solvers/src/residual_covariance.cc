// The covariance of X from the noise the residuals show (axxb/solvers/verdict.h; docs/math.md
// 14): one Gauss-Newton information matrix for every method's answer, motion or pose model.
#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>

#include "axxb/solvers/verdict.h"
#include "common.h"

namespace axxb::solvers {

using lie::Se3d;

namespace {

// Information matrices whose smallest eigenvalue is below this fraction of the largest leave a
// direction of X undetermined to rounding (the inverse would be noise): no covariance then.
constexpr double kSingularInformation = 1e-14;
// Gauss-Newton steps refining W at fixed X (pose model): the chordal-mean start is within the
// noise of the optimum, so two steps reach it to rounding; a third costs nothing.
constexpr int kWSteps = 3;

// Per-component sigma from the summed squares of a 3-vector block over n residuals of 6 with
// p parameters: RMS per component times sqrt(n_res / (n_res - p)); raised to floor.
double block_sigma(double sum_sq, std::size_t n, int p, double floor) {
  const double n_res = 6.0 * static_cast<double>(n);
  const double s = std::sqrt(sum_sq / (3.0 * static_cast<double>(n)) * n_res / (n_res - p));
  return std::max(s, floor);
}

double rms_translation(const std::vector<Se3d>& H) {
  double s = 0;
  for (const Se3d& h : H) s += h.translation().squaredNorm();
  return H.empty() ? 1.0 : std::sqrt(s / static_cast<double>(H.size()));
}

// Inverse of a symmetric positive-definite information matrix, or nothing when singular.
template <int N>
std::optional<Eigen::Matrix<double, N, N>> inverse_information(
    const Eigen::Matrix<double, N, N>& H) {
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix<double, N, N>> es(H);
  const auto ev = es.eigenvalues();
  if (!(ev(N - 1) > 0) || !(ev(0) > kSingularInformation * ev(N - 1))) return std::nullopt;
  return Eigen::Matrix<double, N, N>(es.eigenvectors() * ev.cwiseInverse().asDiagonal() *
                                     es.eigenvectors().transpose());
}

Vector6d whitening(double sr, double st) {
  Vector6d d;
  d << Eigen::Vector3d::Constant(1 / (sr * sr)), Eigen::Vector3d::Constant(1 / (st * st));
  return d;
}

// Sums of squares of the rotation and translation blocks of residuals.
struct BlockSums {
  double rot = 0, tr = 0;
  void add(const Vector6d& r) {
    rot += r.head<3>().squaredNorm();
    tr += r.tail<3>().squaredNorm();
  }
};

}  // namespace

ResidualCovariance motion_residual_covariance(const std::vector<Se3d>& A,
                                              const std::vector<Se3d>& B, const Se3d& X,
                                              double sigma_rotation, double sigma_translation) {
  ResidualCovariance out;
  const std::size_t n = A.size();
  out.residuals = 6 * n;
  if (n < 2) return out;
  const Se3d Xi = X.inverse();
  std::vector<Vector6d> r(n);
  std::vector<Matrix6d> J(n);
  BlockSums sums;
  for (std::size_t i = 0; i < n; ++i) {
    const Se3d C = Xi * A[i] * X;
    r[i] = (B[i].inverse() * C).log();
    J[i] = lie::se3_right_jacobian_inverse<double>(r[i]) *
           (Matrix6d::Identity() - lie::adjoint(C.inverse()));
    sums.add(r[i]);
  }
  const double floor_t = kMinResidualSigmaTranslationRelative * std::max(rms_translation(A), 1.0);
  out.sigma_rotation =
      sigma_rotation > 0 ? sigma_rotation : block_sigma(sums.rot, n, 6, kMinResidualSigmaRotation);
  out.sigma_translation =
      sigma_translation > 0 ? sigma_translation : block_sigma(sums.tr, n, 6, floor_t);
  const Vector6d D = whitening(out.sigma_rotation, out.sigma_translation);
  Matrix6d H = Matrix6d::Zero();
  for (std::size_t i = 0; i < n; ++i) H.noalias() += J[i].transpose() * D.asDiagonal() * J[i];
  out.covariance = inverse_information<6>(H);
  return out;
}

namespace {

// Pose residuals r_k = log^v(Q_k^-1 W P_k X) and their Jacobians for X exp(xi) and W exp(zeta).
struct PoseTerms {
  std::vector<Vector6d> r;
  std::vector<Matrix6d> Jx, Jw;
  BlockSums sums;
};

PoseTerms pose_terms(const std::vector<Se3d>& P, const std::vector<Se3d>& Q, const Se3d& W,
                     const Se3d& X) {
  PoseTerms t;
  for (std::size_t k = 0; k < P.size(); ++k) {
    const Se3d PX = P[k] * X;
    const Vector6d r = (Q[k].inverse() * W * PX).log();
    const Matrix6d Jri = lie::se3_right_jacobian_inverse<double>(r);
    t.r.push_back(r);
    t.Jx.push_back(Jri);
    t.Jw.push_back(Jri * lie::adjoint(PX.inverse()));
    t.sums.add(r);
  }
  return t;
}

// W at fixed X: the chordal mean of Q_k X^-1 P_k^-1, then kWSteps whitened Gauss-Newton steps.
Se3d refine_w(const std::vector<Se3d>& P, const std::vector<Se3d>& Q, const Se3d& X,
              double floor_t) {
  Eigen::Matrix3d sum_R = Eigen::Matrix3d::Zero();
  Eigen::Vector3d sum_t = Eigen::Vector3d::Zero();
  for (std::size_t k = 0; k < P.size(); ++k) {
    const Se3d Wk = Q[k] * X.inverse() * P[k].inverse();
    sum_R += Wk.rotation();
    sum_t += Wk.translation();
  }
  Se3d W(lie::So3d::project(sum_R), sum_t / static_cast<double>(P.size()));
  for (int step = 0; step < kWSteps; ++step) {
    const PoseTerms t = pose_terms(P, Q, W, X);
    const double n = static_cast<double>(P.size());
    const double sr = std::max(std::sqrt(t.sums.rot / (3 * n)), kMinResidualSigmaRotation);
    const double st = std::max(std::sqrt(t.sums.tr / (3 * n)), floor_t);
    const Vector6d D = whitening(sr, st);
    Matrix6d H = Matrix6d::Zero();
    Vector6d g = Vector6d::Zero();
    for (std::size_t k = 0; k < P.size(); ++k) {
      H.noalias() += t.Jw[k].transpose() * D.asDiagonal() * t.Jw[k];
      g.noalias() += t.Jw[k].transpose() * D.asDiagonal() * t.r[k];
    }
    const Eigen::LDLT<Matrix6d> ldlt(H);
    if (ldlt.info() != Eigen::Success) break;
    const Vector6d step_w = -ldlt.solve(g);
    if (!step_w.allFinite()) break;
    W = W * Se3d::exp(step_w);
  }
  return W;
}

}  // namespace

ResidualCovariance pose_residual_covariance(const std::vector<Se3d>& P, const std::vector<Se3d>& Q,
                                            const Se3d& X, double sigma_rotation,
                                            double sigma_translation) {
  ResidualCovariance out;
  out.pose_model = true;
  const std::size_t n = P.size();
  out.residuals = 6 * n;
  if (n < 3) return out;  // 6 n - 12 <= 0 degrees of freedom
  const double floor_t = kMinResidualSigmaTranslationRelative * std::max(rms_translation(P), 1.0);
  const Se3d W = refine_w(P, Q, X, floor_t);
  const PoseTerms t = pose_terms(P, Q, W, X);
  out.sigma_rotation = sigma_rotation > 0
                           ? sigma_rotation
                           : block_sigma(t.sums.rot, n, 12, kMinResidualSigmaRotation);
  out.sigma_translation =
      sigma_translation > 0 ? sigma_translation : block_sigma(t.sums.tr, n, 12, floor_t);
  const Vector6d D = whitening(out.sigma_rotation, out.sigma_translation);
  Eigen::Matrix<double, 12, 12> H = Eigen::Matrix<double, 12, 12>::Zero();
  for (std::size_t k = 0; k < n; ++k) {
    Eigen::Matrix<double, 6, 12> J;
    J << t.Jx[k], t.Jw[k];
    H.noalias() += J.transpose() * D.asDiagonal() * J;
  }
  const auto inv = inverse_information<12>(H);
  if (inv) out.covariance = Matrix6d(inv->topLeftCorner<6, 6>());
  return out;
}

}  // namespace axxb::solvers
