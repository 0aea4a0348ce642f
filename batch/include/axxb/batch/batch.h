// axxb/batch/batch.h: the Batch method for AX = XB WITHOUT correspondence (Ackerman and
// Chirikjian; Ma and Chirikjian's review, Section 3.8), as corrected and verified in docs/math.md
// sections 2-4 and 6.
//
// Given two UNORDERED sets of relative motions {A_i} (hand, T_h1_h2) and {B_j} (eye, T_c1_c2)
// whose sizes may differ, with B_j = X^-1 A_i X for some unknown pairing, the group means and
// covariances (stats::mean_and_covariance, right perturbations, xi = (omega, v)) obey exactly
//   M_A = X M_B X^-1                                   (the review's Eq. 54; docs/math.md 3)
//   log^v(M_A) = Ad(X) log^v(M_B)                      (Eq. 56, the "mean equation")
//   Sigma_B = Ad(X^-1) Sigma_A Ad(X^-1)^T               (Eq. 55, the "covariance equation")
// and X = T_hand_eye is recovered from them. Units: radians and the caller's length unit.
#pragma once

#include <array>
#include <cstddef>
#include <optional>
#include <string>
#include <vector>

#include "axxb/lie/core.h"
#include "axxb/lie/se3.h"
#include "axxb/lie/verdict.h"
#include "axxb/stats/mean.h"

namespace axxb::batch {

/// Which recovery route of docs/math.md 4 to use.
enum class BatchMethod {
  /// (c) unless its predicted rotation error exceeds switch_ratio times that of (d), i.e. when
  /// the rotation-block eigenvalues are too close for the noise (near-repeated eigenvalues).
  kAuto,
  /// Algorithm (c): eigenvectors of both rotation blocks, 4 candidates R_X = Q_A D Q_B^T
  /// (Eqs. 64-66 corrected), t_X from Eq. 63b by least squares, selection by Eq. 56.
  kEigen,
  /// Algorithm (d): the mean-equation family R(phi) = R0 exp(phi hat(n_B)) of Eqs. 56-62,
  /// phi from the covariance equation (63a), the screw slide s from Eq. 63b.
  kMeanAxis,
};

/// "auto", "eigen" or "mean_axis".
const char* to_string(BatchMethod method);

/// Frame of the translation equation (63b, docs/math.md 4 (c) step 3):
///   A frame: Sigma_A^1 hat(t_X) = R_X Sigma_B^2 R_X^T - Sigma_A^2,
///   B frame: Sigma_B^1 hat(y) = Sigma_B^2 - R_X^T Sigma_A^2 R_X, t_X = R_X y.
/// Isotropic rotational sensor noise adds s^2 I to the S1 block of its own side and biases t_X
/// by about s^2/lambda (docs/math.md 6), so S1 must come from the less noisy side.
enum class TranslationFrame {
  kAuto,  ///< the side whose (noise-corrected) S1 has the smaller trace, i.e. the less noisy
  kA,
  kB,
};

/// "auto", "A" or "B".
const char* to_string(TranslationFrame frame);

struct BatchOptions {
  BatchMethod method = BatchMethod::kAuto;
  /// Options of both group means (docs/math.md 2). mean.smooth_weights = true enables the smooth
  /// angle weights recommended for widely spread data (rotation stds above ~0.5 rad, docs/math.md
  /// 6).
  stats::MeanOptions mean{};
  /// Known sensor-noise covariances Sigma_eta (6x6, (omega, v), right perturbation: a measured
  /// motion is A exp(eta)). Subtracted from the sample covariance of the same side (docs/math.md 6:
  /// Sigma_meas ~ Sigma + Sigma_eta to first order). Must be symmetric positive semidefinite.
  std::optional<Matrix6d> noise_A;
  std::optional<Matrix6d> noise_B;
  /// When a side's noise is not given, estimate the isotropic rotational noise level from the
  /// data: the eigenvalue shift lambda_B - lambda_A (= s_B^2 - s_A^2) and the mismatch of the
  /// invariants. Only the DIFFERENCE s_B^2 - s_A^2 is identifiable from the statistics; it picks
  /// the translation frame and feeds the predicted errors. Off: nothing is estimated and the
  /// predicted errors use the known covariances only (zero if none are given).
  bool estimate_noise = true;
  TranslationFrame translation_frame = TranslationFrame::kAuto;
  /// Length scale L (length per radian) of the selection cost J = |r_w| + |r_v| / L. <= 0: from
  /// the data, L = sqrt((|v_A|^2 + tr S4_A) / (|w_A|^2 + tr S1_A)) (RMS translation over RMS
  /// rotation of the A motions about the identity).
  double length_scale = 0;
  /// Fewer motions than this on either side: kTooFewSamples.
  std::size_t min_motions = 10;
  /// Runner-up margin J_(2)/J_(1) below this: kAmbiguous (docs/math.md 4: margin >= 4.7 in every
  /// non-degenerate run, exactly 1 for symmetric data).
  double min_margin = 2.0;
  /// Relative eigen-gaps |lambda_i - lambda_j| / lambda_max of S1 below this are treated as
  /// exactly repeated (the eigenvectors are not determined even without noise).
  double min_relative_gap = 1e-6;
  /// Refuse (kDegenerateMotion) when the rotation spread about the second principal direction,
  /// sqrt(lambda_2) of either rotation covariance (rad), is below this: rotations of order
  /// 1e-7 rad make t_X depend on the rounding of the inputs (a log with such motions gave
  /// |t_X| ~ 150 m). The solvers' min_rotation_angle has the same default.
  double min_rotation_spread = 1e-6;
  /// Refuse (kNotDetermined, check predicted_rotation_error) when the 95% upper bound of the
  /// calibrated predicted rotation error of the chosen route (BatchDiagnostics::
  /// predicted_error_bound_c/d: the data-based noise estimate at 8.53x, its one-sided bound with
  /// ~3 degrees of freedom) is above this (rad). The data must show the error is below it.
  double max_predicted_error = 0.05;
  /// Fraction of motions assumed unmatched between the two sets even when they are equally
  /// large (dropped frames, tracking losses, different sampling of the two logs): each side's
  /// sample covariance then has a Wishart fluctuation of relative variance f/n that the other
  /// does not share, which moves the eigenvectors by ~ sqrt(f/n) lambda/gap whatever the sensor
  /// noise (docs/math.md 6). 0.01: one motion in a hundred. Above 0 the route's axes must also
  /// be shown to be axes of the spread (check spread_anisotropy: not within sampling of equal
  /// variances), since an unmatched motion moves the axes of a nearly isotropic sample by any
  /// angle. 0 trusts that both sets hold exactly the same motions (then a nearly isotropic
  /// spread is solved through its sampling gaps and spread_anisotropy is not required).
  double unmatched_fraction = 0.01;
  /// kAuto chooses (d) when predicted_error_c > switch_ratio * predicted_error_d.
  double switch_ratio = 2.0;
  /// (d) needs the mean screw axis: mean angle in (min_mean_angle, pi - min_mean_angle) rad.
  double min_mean_angle = 0.05;
  /// Return the best candidate even when a degeneracy test fails (the failed test is recorded
  /// in diagnostics.forced_reason). Too few motions, failed means and rotation about a single
  /// axis (t_X undetermined) are still errors.
  bool force = false;
  /// Refine X on the group with Ceres against both Batch equations, weighted by the calibrated
  /// prediction's mismatch model (docs/math.md 6, "Refinement and its covariance"), and return
  /// its covariance.
  bool refine = false;
  /// Relative weight of the covariance equation against the mean equation in the refinement.
  double refine_covariance_weight = 1.0;
  int refine_max_iterations = 50;
  /// Compute the two group means concurrently (one extra thread) when both sets have at least
  /// 20000 motions. The result is identical either way.
  bool parallel = true;
};

/// One candidate of algorithm (c) (or one of the two local optima of (d)).
struct BatchCandidate {
  lie::Se3d X;
  /// Diagonal sign matrix D of Eq. 65 (det +1); (d): (1, 1, 1) for the best, (1, 1, -1) otherwise.
  Eigen::Vector3d signs = Eigen::Vector3d::Ones();
  double cost = 0;                       ///< J = |r_w| + |r_v| / L
  double mean_residual_rotation = 0;     ///< |r_w| (rad)
  double mean_residual_translation = 0;  ///< |r_v| (length)
  double covariance_residual = 0;  ///< |Sigma_B - Ad(X^-1) Sigma_A Ad(X^-1)^T|_F / |Sigma_B|_F
};

/// Diagnostics returned with every answer (and computed before any refusal).
struct BatchDiagnostics {
  BatchMethod method_used = BatchMethod::kEigen;
  TranslationFrame translation_frame_used = TranslationFrame::kA;
  std::size_t n_A = 0, n_B = 0;
  int mean_iterations_A = 0, mean_iterations_B = 0;
  /// Eigenvalues of the (noise-corrected) rotation blocks S1, ascending (rad^2).
  Eigen::Vector3d eigenvalues_A = Eigen::Vector3d::Zero(), eigenvalues_B = Eigen::Vector3d::Zero();
  /// Relative gaps (l2 - l1, l3 - l2, l3 - l1) / l3 of each side.
  Eigen::Vector3d relative_gaps_A = Eigen::Vector3d::Zero(),
                  relative_gaps_B = Eigen::Vector3d::Zero();
  /// Invariants of the means (docs/math.md 7): angle th = |log R_M| (rad) and pitch d = (w . v)/th
  /// (length). For exact data th_A = th_B and d_A = d_B.
  double mean_angle_A = 0, mean_angle_B = 0, pitch_A = 0, pitch_B = 0;
  double length_scale = 0;  ///< L used in the selection cost (length per radian)
  /// Runner-up margin (J_(2) + f)/(J_(1) + f), f = 1e-10 x the data scale of J (so that exact
  /// symmetric data, where both costs are rounding noise, give ~1). (d): the same ratio of the
  /// covariance residuals of its two local optima.
  double candidate_margin = 0;
  std::vector<BatchCandidate> candidates;  ///< of the method used, best first
  /// Per-axis rotational noise variance of the means, s_A^2/n_A + s_B^2/n_B (rad^2), from the
  /// known noise covariances, or (estimate_noise) the data-based estimate when that is larger
  /// (it also captures mismatch the noise model lacks, e.g. motions missing from one set).
  double mean_noise_variance = 0;
  /// Relative sampling variance w of the covariances (1/n): max(|1/n_A - 1/n_B|,
  /// unmatched_fraction / min(n_A, n_B)) (docs/math.md 6).
  double sampling_variance = 0;
  /// The same with the data-based part at its one-sided 95% upper bound (kNoiseBoundFactor
  /// 8.53 = 3 / chi2_3(0.05): the estimate rests on ~3 numbers); what the refusal is held to.
  double mean_noise_variance_bound = 0;
  /// Estimated s_B^2 - s_A^2 (rad^2) from the eigenvalue shift (0 when not estimated).
  double noise_variance_difference = 0;
  /// Calibrated predicted RMS rotation errors (rad) of (c) and (d) (docs/math.md 6, "calibrated
  /// prediction"), from the mismatch of the two sides' rotation covariances: entry (i, j) in
  /// the eigenbasis of S1 of the less noisy side has variance
  ///   v_ij = nu (lambda_i + lambda_j) + w lambda_i lambda_j
  /// (nu: noise of the means, mean_noise_variance less the sampling share; w:
  /// sampling_variance, the Wishart fluctuation of unmatched motions). (c):
  ///   sqrt(sum_{i<j} sat(v_ij / (lambda_j - lambda_i)^2)),  sat(x) = x / (1 + x / (pi/4)^2)
  /// (an eigenvector angle of a 2x2 block is at most pi/4; this gives 1.1 s / (k sqrt n) for the
  /// docs/math.md 6 spectrum when w = 0). (d):
  ///   sqrt(sat(sum dG_ij^2 v_ij / (sum dG_ij^2)^2) + 2 (nu + w <lambda>) / th^2),
  ///   dG_ij = (lambda_j - lambda_i) n_k (n the mean axis in that eigenbasis).
  /// Infinite for a gap below min_relative_gap, or for (d) where it is unavailable (mean angle
  /// near 0 or pi). Observed / predicted RMS over the docs/benchmarks.md sweep: see there.
  double predicted_error_c = 0, predicted_error_d = 0;
  /// The same formulas with nu from mean_noise_variance_bound: the 95% upper bound of the
  /// prediction that the predicted_rotation_error check holds to max_predicted_error.
  double predicted_error_bound_c = 0, predicted_error_bound_d = 0;
  /// Shown anisotropy of the spread each route relies on (docs/math.md 6, "refusal rule";
  /// clean side's S1 and size n). (c): min over adjacent eigenvalue pairs of
  /// n (lambda_{i+1} - lambda_i)^2 / (4 lambda_i lambda_{i+1}) (chi2_2 for equal variances).
  /// (d): n |[S1, hat(n)]|_F^2 / (2 max(4 a^2, a b)), b = n^T S1 n, a = (tr S1 - b) / 2 (at most
  /// chi2_4 for a spread symmetric about the mean axis n). The spread_anisotropy check holds
  /// them to 9.21 and 13.28 (1% false alarm).
  double anisotropy_c = 0, anisotropy_d = 0;
  /// Rotation angle between the (c) and (d) answers when both were computed (cross-check), else
  /// a negative value.
  double cross_check_angle = -1;
  /// Residuals of both Batch equations at the returned X.
  double mean_residual_rotation = 0;     ///< |r_w| of Eq. 56 (rad)
  double mean_residual_translation = 0;  ///< |r_v| of Eq. 56 (length)
  double covariance_residual = 0;        ///< relative Frobenius residual of Eq. 55
  /// The solution was returned under options.force although this test failed.
  bool forced = false;
  std::string forced_reason;
  bool refined = false;
  int refine_iterations = 0;
  std::vector<std::string> warnings;  ///< from the means (cut locus), and the solver
};

struct BatchSolution {
  lie::Se3d X;  ///< T_hand_eye, A X = X B
  /// 6x6 covariance of X in (omega, v) for right perturbations X exp(delta); only with
  /// options.refine (first-order, a-posteriori variance factor from the refinement residual).
  std::optional<Matrix6d> covariance;
  BatchDiagnostics diagnostics;
  /// The checks of this answer (docs/trust.md, "Batch"): predicted_rotation_error,
  /// spread_anisotropy, candidate_margin, and (warning) route_cross_check when both routes
  /// ran. A failed check refuses with Verdict::refusal (kNotDetermined; kAmbiguous when only
  /// candidate_margin failed) unless options.force.
  Verdict verdict;
};

/// Solves AX = XB from UNORDERED sets (docs/math.md 4, algorithms (c) and (d)):
///  1. M_A, Sigma_A, M_B, Sigma_B by stats::mean_and_covariance (options.mean); the known noise
///     covariances are subtracted (docs/math.md 6).
///  2. (c): S1_A = Q_A Lam Q_A^T, S1_B = Q_B Lam Q_B^T (ascending, det Q = +1); for each of the
///     4 D in {diag(1,1,1), diag(-1,-1,1), diag(-1,1,-1), diag(1,-1,-1)}: R = Q_A D Q_B^T
///     (Eq. 66 corrected), t from Eq. 63b by least squares (solve_skew_equation), cost
///     J = |r_w| + |r_v| / L with r = log^v(M_A^-1 X M_B X^-1) (equal to Eq. 56's
///     log^v(M_A) - Ad(X) log^v(M_B) to first order, exactly zero in the same cases, and
///     continuous across mean angles of pi, where the algebra form jumps by 2 pi).
///     (d): R0 n_B = n_A (Eq. 59, robust at n_A = -n_B), R(phi) = R0 exp(phi hat(n_B)), phi
///     minimises |Sigma_B^1 - R^T Sigma_A^1 R|_F^2 (a degree-2 trigonometric polynomial, fitted
///     exactly), t = s n_A + c x n_A with hat(n_A) t = c = (R v_B - v_A)/th_A (Eq. 60) and s from
///     Eq. 63b by least squares.
///  3. Optional refinement (options.refine) on the group with Ceres.
/// Preconditions (throws InvalidArgument): both sets non-empty; no NaN/inf motion; finite
/// options; noise covariances symmetric PSD.
/// Returns (Error): kTooFewSamples (n < min_motions), the means' kTooSpread / kNotConverged,
/// kDegenerateMotion (no rotation, or rotation about one axis only; mean angle near 0 or pi
/// where (d) was asked for), kNotDetermined (a failed verdict check: the bound of the predicted
/// error above max_predicted_error, or the route's anisotropy not shown), kAmbiguous
/// (margin < min_margin: symmetric data), kSolverFailure (refinement). With options.force the
/// eigenvalue and ambiguity refusals return the best candidate with diagnostics.forced set. The
/// answer does not depend on the order of either set (up to rounding).
[[nodiscard]] Result<BatchSolution> solve_batch(const std::vector<lie::Se3d>& A,
                                                const std::vector<lie::Se3d>& B,
                                                const BatchOptions& options = {});

/// Least-squares solution of S hat(t) = C over its 9 equations (Eq. 63b, docs/math.md 4 (c) step
/// 3):
///   (tr(S^2) I - S^2) t = vee(S C - (S C)^T),  vee(M - M^T) = (M32 - M23, M13 - M31, M21 - M12).
/// S symmetric; the 3x3 matrix has eigenvalues lambda_j^2 + lambda_k^2, invertible unless S has
/// rank < 2. Throws InvalidArgument if the matrix is singular.
Eigen::Vector3d solve_skew_equation(const Eigen::Matrix3d& S, const Eigen::Matrix3d& C);

}  // namespace axxb::batch
