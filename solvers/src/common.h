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

/// The closed-form estimate that seeds the Ceres methods (options.seed_method). Throws
/// InvalidArgument when seed_method names a Ceres method or an unknown method.
[[nodiscard]] Result<HandEyeSolution> seed_solution(const char* method,
                                                    const std::vector<lie::Se3d>& A,
                                                    const std::vector<lie::Se3d>& B,
                                                    const SolveOptions& options);

/// ml options: sigmas >= 0 and finite (0 = estimate), loss_scale > 0 with a robust loss, a
/// closed-form seed_method. Throws InvalidArgument.
void check_ml_options(const SolveOptions& options);

/// Whether ml estimates its sigmas (either one not given).
inline bool estimates_sigmas(const SolveOptions& o) {
  return !(o.sigma_rotation > 0) || !(o.sigma_translation > 0);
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

/// The named method alone: no residual covariance, no verdict (what solve() adds). For the
/// seeds of the iterative methods and solve_poses, which judge the answer themselves.
[[nodiscard]] Result<HandEyeSolution> solve_method(const std::string& method,
                                                   const std::vector<lie::Se3d>& A,
                                                   const std::vector<lie::Se3d>& B,
                                                   const SolveOptions& options);

/// solve_poses without the covariance and the verdict (poses.cc), as solve_method.
[[nodiscard]] Result<HandEyeSolution> solve_poses_method(const std::string& method,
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

namespace axxb::solvers {

// --- The global methods of Ma and Chirikjian's review, Sections 3.6.2-3.6.3, reached through
// solve() (registry.cc). Both run check_motions first, measure translations in units of the RMS
// motion translation L (csdp_problem.h: global_length_scale) and solve with CSDP (serialized: CSDP
// is not re-entrant). ---

/// Heller, Henrion and Pajdla 2014 (docs/math.md 13 (i); Ma and Chirikjian's review, Section 3.6.2,
/// Eqs. 35-36): the global minimizer of (1/n) sum_i |R_A R_X - R_X R_B|_F^2 + |R_A t_X + t_A - R_X
/// t_B - t_X|^2 / L^2 over SE(3) (Eq. 35's |A X - X B|_F^2 with translations in units of L),
/// without initial guess: t_X eliminated in closed form, then the order-1 (Shor) SDP relaxation in
/// Y ~ (vec R, 1)(vec R, 1)^T with R^T R = I, R R^T = I and right-handedness, solved by CSDP; R_X
/// from Y's leading eigenvector (SO(3) projection, then Newton on the same cost), t_X from Eq. 12.
/// Diagnostics: "cost", "sdp_primal_objective", "sdp_dual_objective" (a lower bound on the global
/// minimum), "sdp_relative_gap", "eigenvalue_1", "eigenvalue_2", "rank_ratio" (lambda_2 /
/// lambda_1), "relaxation_tight" (rank_ratio <= 1e-5; always 1 in a returned solution),
/// "optimality_gap_bound" (cost - lower bound), "length_scale", "newton_iterations",
/// "newton_rotation_change" (rad). Relaxation not tight: refused, kAmbiguous when the rounded X
/// attains the lower bound (several global minimizers), kSolverFailure otherwise.
[[nodiscard]] Result<HandEyeSolution> heller_global(const std::vector<lie::Se3d>& A,
                                                    const std::vector<lie::Se3d>& B,
                                                    const SolveOptions& options = {});

/// Zhao 2011 (docs/math.md 13 (j); Ma and Chirikjian's review, Section 3.6.3, Eq. 40): min delta
/// s.t. |C_i x - d_i| <= delta, x = (vec R_X, t_X), with C_i, d_i of Eq. 29 (lie::kronecker_system,
/// translations / L), as an SOCP (one 13x13 arrow LMI per pair) solved by CSDP; R_X = SO(3)
/// projection of vec R (Eq. 32), then t_X re-solved by the same L-infinity criterion for that R_X.
/// The scale of vec R is fixed only by the translation rows: refused (kDegenerateMotion) when the
/// SOCP shrinks |vec R| / sqrt(3) below 0.5. Diagnostics: "delta" (optimum of Eq. 40, a lower bound
/// on the max residual of any X), "delta_final" (max residual at the returned X), "duality_gap",
/// "translation_duality_gap", "primal_objective", "dual_objective", "rotation_scale",
/// "length_scale".
[[nodiscard]] Result<HandEyeSolution> zhao_linf(const std::vector<lie::Se3d>& A,
                                                const std::vector<lie::Se3d>& B,
                                                const SolveOptions& options = {});

}  // namespace axxb::solvers
