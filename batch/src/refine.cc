#include "refine.h"

#include <ceres/ceres.h>

#include <Eigen/Cholesky>
#include <cmath>
#include <limits>
#include <sstream>

namespace axxb::batch::detail {

namespace {

using lie::Se3;
using lie::Se3d;

constexpr int kResiduals = 6 + 21;

/// Residuals of both Batch equations at X = X0 exp(delta), whitened (see refine.h).
struct BatchCost {
  Se3d X0, M_A_inv, M_B;
  Matrix6d Sigma_A, Sigma_B;
  Vector6d mean_weight;
  Eigen::Matrix<double, 21, 1> cov_weight;

  template <typename T>
  bool operator()(const T* const delta_ptr, T* out) const {
    const Eigen::Map<const Vector6<T>> delta(delta_ptr);
    const Se3<T> X = X0.cast<T>() * Se3<T>::exp(delta);
    // Eq. 56 in its group form (continuous at mean angles of pi).
    const Vector6<T> rm = (M_A_inv.cast<T>() * X * M_B.cast<T>() * X.inverse()).log();
    for (int k = 0; k < 6; ++k) out[k] = T(mean_weight(k)) * rm(k);
    // Eq. 55 in the A frame: Sigma_A = Ad(X) Sigma_B Ad(X)^T.
    const Matrix6<T> Ad = lie::adjoint(X);
    const Matrix6<T> rc = Sigma_A.cast<T>() - Ad * Sigma_B.cast<T>() * Ad.transpose();
    int idx = 0;
    for (int i = 0; i < 6; ++i) {
      for (int j = i; j < 6; ++j, ++idx) out[6 + idx] = T(cov_weight(idx)) * rc(i, j);
    }
    return true;
  }
};

ceres::CostFunction* make_cost(const Se3d& X0, const RefineProblem& p) {
  auto* f = new BatchCost;
  f->X0 = X0;
  f->M_A_inv = p.M_A.inverse();
  f->M_B = p.M_B;
  f->Sigma_A = p.Sigma_A;
  f->Sigma_B = p.Sigma_B;
  // First-order model of what makes the two sides' statistics differ (docs/math.md 6): sensor
  // noise, per-axis variance nu (1, 1, 1, r^2, r^2, r^2) on the means, which enters covariance
  // entry (i, j) of (1/n) sum (x eta^T + eta x^T) with variance nu (S_ii N_jj + S_jj N_ii)
  // (4 nu S_ii N_ii on the diagonal); and the Wishart fluctuation w of motions in one set only,
  // variance w S_ii on the means and w (S_ii S_jj + S_ij^2) on the covariance entries. The
  // common level cancels (a-posteriori factor below); w / nu sets the balance of the two
  // equations, which unit noise alone misjudges when unmatched motions dominate.
  const double r2 = p.noise_ratio * p.noise_ratio;
  // Neither part known (no noise estimate, equal sets, unmatched_fraction 0): unit noise.
  const double nu = p.mean_noise > 0 || p.sampling > 0 ? p.mean_noise : 1.0;
  Vector6d N;
  N << 1, 1, 1, r2, r2, r2;
  N *= nu;
  const Matrix6d& S = p.Sigma_A;
  Vector6d mean_var;
  Eigen::Matrix<double, 21, 1> cov_var;
  int idx = 0;
  for (int i = 0; i < 6; ++i) {
    const double Sii = std::max(S(i, i), 0.0);
    mean_var(i) = N(i) + p.sampling * Sii;
    for (int j = i; j < 6; ++j, ++idx) {
      const double Sjj = std::max(S(j, j), 0.0);
      const double noise = i == j ? 4 * Sii * N(i) : Sii * N(j) + Sjj * N(i);
      cov_var(idx) = noise + p.sampling * (Sii * Sjj + S(i, j) * S(i, j));
    }
  }
  // A floor on each variance keeps the weights finite for tiny or degenerate spreads.
  const double floor = 1e-12 * std::max(mean_var.maxCoeff(), cov_var.maxCoeff()) +
                       std::numeric_limits<double>::min();
  f->mean_weight = (mean_var.array() + floor).rsqrt();
  f->cov_weight = (p.covariance_weight / (cov_var.array() + floor)).sqrt();
  return new ceres::AutoDiffCostFunction<BatchCost, kResiduals, 6>(f);
}

}  // namespace

Result<RefineResult> refine(const Se3d& X0, const RefineProblem& p) {
  Vector6d delta = Vector6d::Zero();
  ceres::Problem problem;
  problem.AddResidualBlock(make_cost(X0, p), nullptr, delta.data());
  ceres::Solver::Options opts;
  opts.linear_solver_type = ceres::DENSE_QR;
  opts.max_num_iterations = p.max_iterations;
  opts.function_tolerance = 1e-14;
  opts.gradient_tolerance = 1e-16;
  opts.parameter_tolerance = 1e-14;
  opts.logging_type = ceres::SILENT;
  opts.minimizer_progress_to_stdout = false;
  ceres::Solver::Summary summary;
  ceres::Solve(opts, &problem, &summary);
  if (!summary.IsSolutionUsable() || !delta.allFinite()) {
    return Error{ErrorCode::kSolverFailure, "refinement of X failed (Ceres): " + summary.message};
  }
  RefineResult out;
  out.X = X0 * Se3d::exp(delta);
  out.iterations = static_cast<int>(summary.iterations.size());

  // Covariance at the solution in the right perturbation X exp(d): re-linearise at d = 0.
  std::unique_ptr<ceres::CostFunction> cost(make_cost(out.X, p));
  const Vector6d zero = Vector6d::Zero();
  const double* params[] = {zero.data()};
  Eigen::Matrix<double, kResiduals, 1> res;
  Eigen::Matrix<double, kResiduals, 6, Eigen::RowMajor> J;
  double* jac[] = {J.data()};
  if (!cost->Evaluate(params, res.data(), jac) || !J.allFinite()) {
    return Error{ErrorCode::kSolverFailure, "refinement: Jacobian evaluation failed"};
  }
  const Matrix6d H = J.transpose() * J;
  Eigen::LDLT<Matrix6d> ldlt(H);
  if (ldlt.info() != Eigen::Success || !(ldlt.vectorD().minCoeff() > 1e-14 * H.trace())) {
    std::ostringstream msg;
    msg << "refinement: the Batch equations do not determine X locally (singular normal "
           "matrix, smallest pivot "
        << ldlt.vectorD().minCoeff() << ")";
    return Error{ErrorCode::kDegenerateMotion, msg.str()};
  }
  const double s0 = res.squaredNorm() / (kResiduals - 6);
  out.covariance = s0 * ldlt.solve(Matrix6d::Identity());
  out.covariance = (0.5 * (out.covariance + out.covariance.transpose())).eval();
  return out;
}

}  // namespace axxb::batch::detail
