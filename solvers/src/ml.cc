// Maximum-likelihood hand-eye refinement on SE(3) (docs/math.md 13 (k); Ma and Chirikjian's review,
// Eq. 4 with d = the whitened geodesic residual), with Ceres.
//
// Noise model: B_i = X^-1 A_i X exp(eta_i), eta_i ~ N(0, diag(sigma_r^2 I3, sigma_t^2 I3)).
// Then r_i(X) = log^v(B_i^-1 X^-1 A_i X) = -eta_i exactly at the true X, so minimizing
// sum |W r_i|^2 (W = diag(1/sigma_r, 1/sigma_t)) is maximum likelihood, and at the optimum
// (J^T J)^-1 in the tangent space of the right-perturbation manifold is the Cramer-Rao /
// Laplace covariance of xi in X_true = X exp(xi). Noise on A as well can be folded in by
// choosing the sigmas for the combined residual (to first order it adds Ad(X^-1)-rotated
// noise). The residual uses the principal log, so it is smooth while each residual angle
// stays below pi (true near the optimum for any sane data). Robust losses (Huber, Cauchy)
// act on |W r_i|^2 with scale loss_scale; the covariance is then only approximate.
#include <ceres/autodiff_cost_function.h>
#include <ceres/loss_function.h>
#include <ceres/problem.h>
#include <ceres/solver.h>

#include <cmath>

#include "ceres_support.h"
#include "common.h"

namespace axxb::solvers {

using lie::Se3d;
using lie::So3d;

namespace {

struct GeodesicResidual {
  Se3d A, B_inv;
  double wr, wt;

  template <typename T>
  bool operator()(const T* x, T* residual) const {
    const Eigen::Map<const Eigen::Quaternion<T>> q(x);
    const lie::Se3<T> X(lie::So3<T>::unchecked(q.normalized().toRotationMatrix()),
                        Vector3<T>(x[4], x[5], x[6]));
    const lie::Se3<T> E = B_inv.cast<T>() * X.inverse() * A.cast<T>() * X;
    const Vector6<T> r = E.log();
    for (int k = 0; k < 3; ++k) {
      residual[k] = T(wr) * r(k);
      residual[3 + k] = T(wt) * r(3 + k);
    }
    return true;
  }
};

// One Ceres solve with weights 1/sr, 1/st from x in place; the covariance into *cov when given.
Result<ceres::Solver::Summary> solve_motion_model(const std::vector<Se3d>& A,
                                                  const std::vector<Se3d>& B,
                                                  const SolveOptions& options, double sr, double st,
                                                  double* x, HandEyeSolution* cov) {
  ceres::Problem problem;
  for (std::size_t i = 0; i < A.size(); ++i) {
    auto* f = new GeodesicResidual{A[i], B[i].inverse(), 1 / sr, 1 / st};
    problem.AddResidualBlock(new ceres::AutoDiffCostFunction<GeodesicResidual, 6, 7>(f),
                             ceres_support::ceres_loss(options.ml.loss, options.ml.loss_scale), x);
  }
  problem.SetManifold(x, new ceres_support::Se3RightManifold);
  ceres::Solver::Summary summary;
  ceres::Solve(ceres_support::solver_options(options.iterative.max_iterations), &problem, &summary);
  Result<bool> ok = ceres_support::check_summary(summary, "ml");
  if (!ok) return ok.error();
  if (cov != nullptr) {
    cov->covariance =
        ceres_support::tangent_covariance(&problem, x, options.ml.loss != RobustLoss::kNone,
                                          "the information matrix J^T J", &cov->notes);
  }
  return summary;
}

}  // namespace

namespace detail {

void check_ml_options(const SolveOptions& options) {
  for (const std::optional<std::string>& bad :
       {options.ml.validate(), options.iterative.validate()}) {
    if (bad) throw InvalidArgument("ml: " + *bad);
  }
}

bool weighting_moved(double sr, double st, const ResidualCovariance& now) {
  const double ratio = (now.sigma_translation / now.sigma_rotation) / (st / sr);
  return std::abs(std::log(ratio)) > std::log(kSigmaRatioResolve);
}

std::optional<Error> weighted_solve(
    const SolveOptions& options, const Se3d& seed,
    const std::function<ResidualCovariance(const Se3d&)>& noise_at,
    const std::function<std::optional<Error>(double, double, HandEyeSolution*)>& solve,
    const std::function<Se3d()>& current, double* sr, double* st, HandEyeSolution* out) {
  const bool estimate = estimates_sigmas(options);
  const ResidualCovariance first = estimate ? noise_at(seed) : ResidualCovariance{};
  *sr = estimate ? first.sigma_rotation : options.ml.sigma_rotation;
  *st = estimate ? first.sigma_translation : options.ml.sigma_translation;
  if (auto e = solve(*sr, *st, options.compute_covariance && !estimate ? out : nullptr)) return e;
  if (!estimate) return std::nullopt;
  const ResidualCovariance now = noise_at(current());
  const bool resolve = weighting_moved(*sr, *st, now);
  *sr = now.sigma_rotation;
  *st = now.sigma_translation;
  if (!resolve) return std::nullopt;
  if (auto e = solve(*sr, *st, nullptr)) return e;
  out->notes.push_back("re-solved with the sigmas of the first answer's residuals");
  return std::nullopt;
}

}  // namespace detail

Result<HandEyeSolution> detail::ml_body(const std::vector<Se3d>& A, const std::vector<Se3d>& B,
                                        const SolveOptions& options) {
  Result<HandEyeSolution> seed = detail::seed_solution(Method::kMl, A, B, options);
  if (!seed) return seed.error();

  double x[7];
  ceres_support::to_parameters(seed->X, x);
  // Sigmas not given: the seed's residual noise, then the answer's (re-solving once when the
  // weighting moved; SolveOptions::sigma_rotation).
  const bool estimate = detail::estimates_sigmas(options);
  HandEyeSolution out;
  ceres::Solver::Summary summary;
  double sr = 0, st = 0;
  const std::optional<Error> failed = detail::weighted_solve(
      options, seed->X,
      [&](const Se3d& X) {
        return motion_residual_covariance(A, B, X, options.ml.sigma_rotation,
                                          options.ml.sigma_translation);
      },
      [&](double r, double t, HandEyeSolution* cov) -> std::optional<Error> {
        Result<ceres::Solver::Summary> s = solve_motion_model(A, B, options, r, t, x, cov);
        if (!s) return s.error();
        summary = *s;
        return std::nullopt;
      },
      [&] { return ceres_support::from_parameters(x); }, &sr, &st, &out);
  if (failed) return *failed;

  out.X = ceres_support::from_parameters(x);
  out.method = "ml";
  detail::add_residual_diagnostics(A, B, &out);
  out.diagnostics["initial_cost"] = summary.initial_cost;
  out.diagnostics["final_cost"] = summary.final_cost;
  out.diagnostics["iterations"] = static_cast<double>(summary.iterations.size());
  double wss = 0;  // sum |D r|^2 in the sigmas used (~1 per component when they fit)
  const Se3d Xf = out.X, Xfi = Xf.inverse();
  for (std::size_t i = 0; i < A.size(); ++i) {
    const Vector6d r = (B[i].inverse() * Xfi * A[i] * Xf).log();
    wss += r.head<3>().squaredNorm() / (sr * sr) + r.tail<3>().squaredNorm() / (st * st);
  }
  out.diagnostics["whitened_rms"] = std::sqrt(wss / (6.0 * static_cast<double>(A.size())));
  out.diagnostics["sigma_rotation"] = sr;
  out.diagnostics["sigma_translation"] = st;
  out.notes.push_back("seeded by " + std::string(to_string(options.iterative.seed_method)) +
                      (estimate ? "; sigmas estimated from the residuals" : ""));
  return out;
}

}  // namespace axxb::solvers
