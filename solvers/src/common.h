// Internal helpers shared by the solvers (not installed).
#pragma once

#include <functional>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "axxb/solvers/solvers.h"
#include "axxb/solvers/verdict.h"

namespace ceres {
class LossFunction;
}

namespace axxb::solvers::detail {

/// Throws InvalidArgument when A and B differ in length (a caller bug, every build type).
void require_same_size(const std::vector<lie::Se3d>& A, const std::vector<lie::Se3d>& B,
                       const char* method);

/// Rotation axis and angle of R from its quaternion log (accurate at 0 and near pi); the axis
/// is (0, 0, 1) for the identity.
struct AxisAngle {
  Eigen::Vector3d axis;
  double angle;
};
AxisAngle axis_angle(const lie::So3d& R);

/// The decision of check_motions from its accumulated statistics: sum_alpha_alpha =
/// sum_i alpha_i alpha_i^T, max_angle = max_i |alpha_i|, rotating = #{|alpha_i| >=
/// min_rotation_angle}, n motions (n >= 2). Lets a method fuse the check into its own loop.
[[nodiscard]] Result<MotionCheck> check_statistics(const Eigen::Matrix3d& sum_alpha_alpha,
                                                   double max_angle, int rotating, std::size_t n,
                                                   const SolveOptions& options);

/// Park-Martin's rotation from its sums (Eq. 11): the degeneracy check on S = sum alpha
/// alpha^T, then R_X = SO(3) projection of M^T, M = sum beta alpha^T, refused when M has rank
/// < 2. Returns R_X and sigma_3 / sigma_1 of M. Shared by the motion and the all-pairs paths.
[[nodiscard]] Result<std::pair<lie::So3d, double>> park_martin_rotation(
    const Eigen::Matrix3d& S, const Eigen::Matrix3d& M, double max_angle, int rotating,
    std::size_t n, const SolveOptions& options);

/// Solves N t = r, the normal equations of the stacked (I - R_A) t_X = t_A - R_X t_B
/// (N = sum (I - R_A)^T (I - R_A)). kDegenerateMotion when N is rank deficient (smallest
/// eigenvalue below translation_rank_tolerance times the largest), naming the direction.
[[nodiscard]] Result<Eigen::Vector3d> solve_translation_normal_equations(
    const Eigen::Matrix3d& N, const Eigen::Vector3d& r, const SolveOptions& options);

/// Fills "rotation_residual_rms" and "translation_residual_rms" (see solvers.h).
void add_residual_diagnostics(const std::vector<lie::Se3d>& A, const std::vector<lie::Se3d>& B,
                              HandEyeSolution* out);

/// Common tail of the two-step methods: t_X from Eq. 12 given R_X, then the residuals.
[[nodiscard]] Result<HandEyeSolution> finish_with_translation(const std::string& method,
                                                              const lie::So3d& R_X,
                                                              const std::vector<lie::Se3d>& A,
                                                              const std::vector<lie::Se3d>& B,
                                                              const SolveOptions& options);

/// The closed-form estimate that seeds the Ceres method `method` (options.iterative.seed_method;
/// messages are prefixed with to_string(method)). Throws InvalidArgument when seed_method is a
/// Ceres method (kMl, kHoraudNonlinear).
[[nodiscard]] Result<HandEyeSolution> seed_solution(Method method, const std::vector<lie::Se3d>& A,
                                                    const std::vector<lie::Se3d>& B,
                                                    const SolveOptions& options);

/// ml options: sigmas >= 0 and finite (0 = estimate), loss_scale > 0 with a robust loss, a
/// closed-form seed_method. Throws InvalidArgument.
void check_ml_options(const SolveOptions& options);

/// Whether ml estimates its sigmas (either one not given).
inline bool estimates_sigmas(const SolveOptions& o) {
  return !(o.ml.sigma_rotation > 0) || !(o.ml.sigma_translation > 0);
}

/// Whether the noise at the answer changed sigma_t / sigma_r by more than kSigmaRatioResolve
/// from the (sr, st) the answer was whitened with (then ml re-solves once).
bool weighting_moved(double sr, double st, const ResidualCovariance& now);

/// ml's weighting, for the motion and the pose model alike (SolveOptions::sigma_rotation): the
/// given sigmas, or (estimates_sigmas) those of the seed's residuals and then of the answer's,
/// re-solving once when weighting_moved. solve(sr, st, cov) runs one Ceres solve of the
/// caller's model in place from its current estimate (its covariance into *cov when cov is not
/// null: only with given sigmas, the estimated ones being a first-pass guess); noise_at(X) is
/// the residual noise at X and current() the estimate solved so far. *sr, *st: the sigmas of
/// the last solve. Returns the first solve's error.
std::optional<Error> weighted_solve(
    const SolveOptions& options, const lie::Se3d& seed,
    const std::function<ResidualCovariance(const lie::Se3d&)>& noise_at,
    const std::function<std::optional<Error>(double, double, HandEyeSolution*)>& solve,
    const std::function<lie::Se3d()>& current, double* sr, double* st, HandEyeSolution* out);

// --- The methods' own math. run_method (registry.cc) runs the shared preamble first: A and B
// paired one to one (InvalidArgument), the method's option checks (InvalidArgument), then
// check_motions (the refusals of solvers.h, prefixed with the method's name), so that each
// body starts at its own equations. ---

using MethodBody = Result<HandEyeSolution> (*)(const std::vector<lie::Se3d>&,
                                               const std::vector<lie::Se3d>&, const SolveOptions&);
Result<HandEyeSolution> shiu_ahmad_body(const std::vector<lie::Se3d>& A,
                                        const std::vector<lie::Se3d>& B, const SolveOptions& o);
/// Fuses the degeneracy check into its own accumulation (check_statistics): park-martin is
/// the O(n) method of large logs, where a second pass over the motions would cost 2x.
Result<HandEyeSolution> park_martin_body(const std::vector<lie::Se3d>& A,
                                         const std::vector<lie::Se3d>& B, const SolveOptions& o);
Result<HandEyeSolution> chou_kamel_body(const std::vector<lie::Se3d>& A,
                                        const std::vector<lie::Se3d>& B, const SolveOptions& o);
Result<HandEyeSolution> horaud_dornaika_body(const std::vector<lie::Se3d>& A,
                                             const std::vector<lie::Se3d>& B,
                                             const SolveOptions& o);
Result<HandEyeSolution> tsai_lenz_body(const std::vector<lie::Se3d>& A,
                                       const std::vector<lie::Se3d>& B, const SolveOptions& o);
Result<HandEyeSolution> daniilidis_body(const std::vector<lie::Se3d>& A,
                                        const std::vector<lie::Se3d>& B, const SolveOptions& o);
Result<HandEyeSolution> andreff_body(const std::vector<lie::Se3d>& A,
                                     const std::vector<lie::Se3d>& B, const SolveOptions& o);
Result<HandEyeSolution> horaud_nonlinear_body(const std::vector<lie::Se3d>& A,
                                              const std::vector<lie::Se3d>& B,
                                              const SolveOptions& o);
Result<HandEyeSolution> heller_global_body(const std::vector<lie::Se3d>& A,
                                           const std::vector<lie::Se3d>& B, const SolveOptions& o);
Result<HandEyeSolution> zhao_linf_body(const std::vector<lie::Se3d>& A,
                                       const std::vector<lie::Se3d>& B, const SolveOptions& o);
Result<HandEyeSolution> ml_body(const std::vector<lie::Se3d>& A, const std::vector<lie::Se3d>& B,
                                const SolveOptions& o);
Result<HandEyeSolution> gradient_body(const std::vector<lie::Se3d>& A,
                                      const std::vector<lie::Se3d>& B, const SolveOptions& o);

/// andreff's refusal of check_motions' error: "andreff: <error>. Observability: <summary>"
/// (the analysis says which parts of X the motions leave free); with_context for n < 2.
Error andreff_refusal(const Error& check, const std::vector<lie::Se3d>& A,
                      const std::vector<lie::Se3d>& B, const SolveOptions& options);

/// horaud-nonlinear's lambdas >= 0 and not both 0. Throws InvalidArgument.
void check_horaud_nonlinear_options(const SolveOptions& options);

/// The method with the shared preamble (above), then its body: what solve() and the
/// per-method functions of solvers.h run.
[[nodiscard]] Result<HandEyeSolution> run_method(Method method, const std::vector<lie::Se3d>& A,
                                                 const std::vector<lie::Se3d>& B,
                                                 const SolveOptions& options);

/// The method alone: no residual covariance, no verdict (what solve() adds). For the
/// seeds of the iterative methods and solve_poses, which judge the answer themselves.
[[nodiscard]] Result<HandEyeSolution> solve_method(Method method, const std::vector<lie::Se3d>& A,
                                                   const std::vector<lie::Se3d>& B,
                                                   const SolveOptions& options);

/// solve_poses without the covariance and the verdict (poses.cc), as solve_method.
[[nodiscard]] Result<HandEyeSolution> solve_poses_method(Method method,
                                                         const std::vector<lie::Se3d>& P,
                                                         const std::vector<lie::Se3d>& Q,
                                                         PairMode mode,
                                                         const SolveOptions& options);

/// Records the residual noise in s's diagnostics ("estimated_sigma_rotation",
/// "estimated_sigma_translation", "covariance_model") and, unless the method gave one, its
/// covariance (verdict.cc).
void attach_noise(const ResidualCovariance& c, HandEyeSolution* s);

/// s when its verdict passed or options.force, else the verdict's refusal (kNotDetermined).
[[nodiscard]] Result<HandEyeSolution> judged(HandEyeSolution s, const SolveOptions& options);

/// Adds a note "skipped k of n motions with rotation angle < min_rotation_angle" when k > 0.
void note_skipped(int skipped, std::size_t n, double min_angle, HandEyeSolution* out);

}  // namespace axxb::solvers::detail
