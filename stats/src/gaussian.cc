#include "axxb/stats/gaussian.h"

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <Eigen/LU>
#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>
#include <vector>

namespace axxb::stats {

using lie::Se3d;
using lie::So3d;

double so3_jacobian_determinant(double theta) {
  // (sin h / h)^2 with h = theta/2 does not cancel; the series only avoids 0/0 at theta = 0
  // (its truncation error theta^6/15120 is below 1e-27 for theta < 1e-4).
  if (theta < 1e-4) return 1.0 - theta * theta / 12.0 + theta * theta * theta * theta / 360.0;
  const double h = 0.5 * theta;
  const double s = std::sin(h) / h;
  return s * s;
}

void validate_covariance(const Eigen::Ref<const Eigen::MatrixXd>& Sigma, const char* what) {
  const std::string name(what);
  if (Sigma.rows() != Sigma.cols() || Sigma.rows() == 0) {
    throw InvalidArgument(name + ": covariance must be a non-empty square matrix");
  }
  if (!Sigma.allFinite()) throw InvalidArgument(name + ": covariance has a NaN or infinite entry");
  const double scale = Sigma.cwiseAbs().maxCoeff();
  const double asym = (Sigma - Sigma.transpose()).cwiseAbs().maxCoeff();
  if (asym > 1e-10 * scale) {
    std::ostringstream msg;
    msg << name << ": covariance is not symmetric: max |Sigma - Sigma^T| = " << asym
        << " (largest entry " << scale << ")";
    throw InvalidArgument(msg.str());
  }
  const Eigen::MatrixXd S = 0.5 * (Sigma + Sigma.transpose());
  const double min_eig = Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(S, Eigen::EigenvaluesOnly)
                             .eigenvalues()
                             .minCoeff();
  const Eigen::LLT<Eigen::MatrixXd> llt(S);
  if (!(min_eig > 0) || llt.info() != Eigen::Success) {
    std::ostringstream msg;
    msg << name << ": covariance is not positive definite: smallest eigenvalue " << min_eig;
    throw InvalidArgument(msg.str());
  }
}

namespace {

constexpr double kLog2Pi = 1.8378770664093454836;  // log(2 pi)

// log(sum_i exp(a_i)), stable for terms of very different size and for -inf terms.
double log_sum_exp(const std::vector<double>& a) {
  const double top = *std::max_element(a.begin(), a.end());
  if (!std::isfinite(top)) return top;
  double s = 0;
  for (double x : a) s += std::exp(x - top);
  return top + std::log(s);
}

// Cholesky factor, inverse and log normalizer (N/2) log(2 pi) + (1/2) log|Sigma| shared by
// both groups. The caller has validated Sigma.
template <int N>
void factor(const Eigen::Matrix<double, N, N>& Sigma, Eigen::Matrix<double, N, N>* L,
            Eigen::Matrix<double, N, N>* Sigma_inv, double* log_norm) {
  const Eigen::LLT<Eigen::Matrix<double, N, N>> llt(Sigma);
  *L = llt.matrixL();
  *Sigma_inv = llt.solve(Eigen::Matrix<double, N, N>::Identity());
  *Sigma_inv = (0.5 * (*Sigma_inv + Sigma_inv->transpose())).eval();
  *log_norm = 0.5 * N * kLog2Pi + L->diagonal().array().log().sum();
}

// -F/2 with F = |L^-1 x|^2 (triangular solve: more accurate than x^T Sigma^-1 x).
template <int N>
double half_mahalanobis(const Eigen::Matrix<double, N, N>& L,
                        const Eigen::Matrix<double, N, 1>& x) {
  const Eigen::Matrix<double, N, 1> y = L.template triangularView<Eigen::Lower>().solve(x);
  return 0.5 * y.squaredNorm();
}

void check_wraps(int wraps) {
  if (wraps < 0) throw InvalidArgument("exact density: wraps must be >= 0");
}

}  // namespace

// ---------------------------------------------------------------------------------------------
// So3Gaussian

So3Gaussian::So3Gaussian(const So3d& mean, const Eigen::Matrix3d& covariance) : mean_(mean) {
  validate_covariance(covariance, "So3Gaussian");
  Sigma_ = 0.5 * (covariance + covariance.transpose());
  factor<3>(Sigma_, &L_, &Sigma_inv_, &log_norm_);
}

Eigen::Vector3d So3Gaussian::deviation(const So3d& R) const { return (mean_.inverse() * R).log(); }

double So3Gaussian::mahalanobis_squared(const So3d& R) const {
  return 2.0 * half_mahalanobis<3>(L_, deviation(R));
}

double So3Gaussian::tangent_log_density(const Eigen::Vector3d& x) const {
  return -half_mahalanobis<3>(L_, x) - log_norm_;
}

double So3Gaussian::log_density(const So3d& R) const { return tangent_log_density(deviation(R)); }

double So3Gaussian::density(const So3d& R) const { return std::exp(log_density(R)); }

double So3Gaussian::exact_log_density(const So3d& R, int wraps) const {
  check_wraps(wraps);
  const Eigen::Vector3d w = deviation(R);
  const double theta = w.norm();
  const Eigen::Vector3d n = theta > 0 ? Eigen::Vector3d(w / theta) : Eigen::Vector3d::UnitX();
  // The m-th preimage is (theta + 2 pi m) n; its Jacobian determinant is
  // (2 sin(theta/2) / (theta + 2 pi m))^2 because sin^2 has period pi in the half angle.
  const double s2 = 2.0 * std::sin(0.5 * theta);
  std::vector<double> terms;
  for (int m = -wraps; m <= wraps; ++m) {
    const double tm = theta + 2.0 * kPi * m;
    const double j = m == 0 ? so3_jacobian_determinant(theta) : (s2 / tm) * (s2 / tm);
    if (!(j > 0)) return std::numeric_limits<double>::infinity();
    terms.push_back(tangent_log_density(tm * n) - std::log(j));
  }
  return log_sum_exp(terms);
}

double So3Gaussian::exact_density(const So3d& R, int wraps) const {
  return std::exp(exact_log_density(R, wraps));
}

double So3Gaussian::review_normalization_estimate() const { return 1.0 - Sigma_.trace() / 12.0; }

// ---------------------------------------------------------------------------------------------
// Se3Gaussian

Se3Gaussian::Se3Gaussian(const Se3d& mean, const Matrix6d& covariance) : mean_(mean) {
  validate_covariance(covariance, "Se3Gaussian");
  Sigma_ = 0.5 * (covariance + covariance.transpose());
  factor<6>(Sigma_, &L_, &Sigma_inv_, &log_norm_);
}

Vector6d Se3Gaussian::deviation(const Se3d& H) const { return (mean_.inverse() * H).log(); }

double Se3Gaussian::mahalanobis_squared(const Se3d& H) const {
  return 2.0 * half_mahalanobis<6>(L_, deviation(H));
}

double Se3Gaussian::tangent_log_density(const Vector6d& x) const {
  return -half_mahalanobis<6>(L_, x) - log_norm_;
}

double Se3Gaussian::log_density(const Se3d& H) const { return tangent_log_density(deviation(H)); }

double Se3Gaussian::density(const Se3d& H) const { return std::exp(log_density(H)); }

double Se3Gaussian::exact_log_density(const Se3d& H, int wraps) const {
  check_wraps(wraps);
  const Se3d D = mean_.inverse() * H;
  const Eigen::Vector3d w = D.so3().log();
  const double theta = w.norm();
  const Eigen::Vector3d n = theta > 0 ? Eigen::Vector3d(w / theta) : Eigen::Vector3d::UnitX();
  const double s2 = 2.0 * std::sin(0.5 * theta);
  std::vector<double> terms;
  for (int m = -wraps; m <= wraps; ++m) {
    const double tm = theta + 2.0 * kPi * m;
    const double j = m == 0 ? so3_jacobian_determinant(theta) : (s2 / tm) * (s2 / tm);
    if (!(j > 0)) return std::numeric_limits<double>::infinity();
    const Eigen::Vector3d wm = tm * n;
    // exp(omega_m, v_m) has translation J_l(omega_m) v_m; J_l(omega_m) is invertible because
    // its determinant j > 0. The principal preimage uses the accurate closed-form inverse.
    const Eigen::Vector3d vm =
        m == 0
            ? Eigen::Vector3d(lie::left_jacobian_inverse<double>(w) * D.translation())
            : Eigen::Vector3d(lie::left_jacobian<double>(wm).partialPivLu().solve(D.translation()));
    Vector6d x;
    x << wm, vm;
    // |det J_r| on SE(3) is j^2 (block triangular [J 0; Q J]).
    terms.push_back(tangent_log_density(x) - 2.0 * std::log(j));
  }
  return log_sum_exp(terms);
}

double Se3Gaussian::exact_density(const Se3d& H, int wraps) const {
  return std::exp(exact_log_density(H, wraps));
}

double Se3Gaussian::review_normalization_estimate() const {
  return 1.0 - Sigma_.topLeftCorner<3, 3>().trace() / 6.0;
}

So3Gaussian Se3Gaussian::rotation_marginal() const {
  return So3Gaussian(mean_.so3(), Sigma_.topLeftCorner<3, 3>());
}

}  // namespace axxb::stats
