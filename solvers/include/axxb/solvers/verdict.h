// axxb/solvers/verdict.h: the residual-noise covariance every solver's answer gets, and the
// verdict solve() and solve_poses() hold it to (axxb/lie/verdict.h; docs/trust.md, "The checks
// of axxb solve"; docs/math.md 15).
//
// Covariance from the noise the residuals show (docs/math.md 15). Motion model (solve()):
// r_i(X) = log^v(B_i^-1 X^-1 A_i X), whose Jacobian for X exp(xi) is
//   J_i = J_r^-1(r_i) (I - Ad(C_i^-1)),  C_i = X^-1 A_i X,
// Pose model (solve_poses()): r_k = log^v(Q_k^-1 W P_k X) with Jacobians J_r^-1(r_k) for X and
// J_r^-1(r_k) Ad((P_k X)^-1) for W exp(zeta), W = T_world_base refined at fixed X by Gauss-Newton.
// sigma_r^2 = sum |r_rot|^2 / (3 n) * 6 n / (6 n - p), likewise sigma_t (p = 6 parameters, 12
// with W); Sigma_X = (sum J^T D J)^-1 (X block of it, W marginalized), D = diag(sigma_r^-2 I3,
// sigma_t^-2 I3). The formula holds for any estimate X near the optimum (closed-form methods
// included: the Gauss-Newton covariance of the ml residual at their answer); it is the
// Cramer-Rao bound of ml when the noise is Gaussian and isotropic per block.
//
// Checks of solve() / solve_poses() (SolveVerdictOptions gives every limit and why):
//  * excitation, rotation_axes: the hand's RMS rotation angle and the RMS rotation about its
//    second principal axis, against the rotation noise of a motion;
//  * identifiability_rotation / identifiability_translation: the largest 1-sigma of X's
//    rotation (deg) and translation from the covariance above, naming the direction and the
//    motion that would fix it;
//  * fit_rotation / fit_translation: residual RMS against the motion itself;
//  * units: the screw slides of paired hand and eye motions (equal under A X = X B for every X);
//  * conventions (solve_poses only): the logs as given against an inverted log
//    (axxb/solvers/pose_translation_check.h).
// Exact data (residuals at rounding level) have noise ~0: every noise-relative limit then falls
// to min_rotation_angle, so minimal and stop-and-go exact sets pass.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "axxb/lie/se3.h"
#include "axxb/lie/verdict.h"
#include "axxb/solvers/solvers.h"

namespace axxb::solvers {

/// The noise the residuals show and the covariance of X in it (docs/math.md 15).
struct ResidualCovariance {
  double sigma_rotation = 0;     ///< rad per component (dof-corrected; the given one if any)
  double sigma_translation = 0;  ///< input units per component
  bool pose_model = false;       ///< pose model (W marginalized) rather than motion model
  std::size_t residuals = 0;     ///< residual components, 6 per motion (or pose)
  /// Covariance of xi in X_true = X exp(xi), (omega, v); empty when the information matrix is
  /// singular (some direction of X not determined at all) or there are too few residuals.
  std::optional<Matrix6d> covariance;
};

/// Residual sigmas below these carry no noise (exact data up to rounding): they are raised to
/// them so that the whitening stays finite. Translation relative to the data's length scale.
inline constexpr double kMinResidualSigmaRotation = 1e-12;             ///< rad
inline constexpr double kMinResidualSigmaTranslationRelative = 1e-12;  ///< x RMS |t|
/// The ml methods re-solve with the sigmas of their answer when sigma_t / sigma_r moved by more
/// than this factor from the seed's (the weighting then changed enough to move X).
inline constexpr double kSigmaRatioResolve = 1.1;

/// Motion model at X: Jacobians J_i above, sigmas estimated unless given (> 0). Precondition:
/// A.size() == B.size(). No covariance with fewer than 2 motions (6 n - 6 <= 0 dof).
ResidualCovariance motion_residual_covariance(const std::vector<lie::Se3d>& A,
                                              const std::vector<lie::Se3d>& B, const lie::Se3d& X,
                                              double sigma_rotation = 0,
                                              double sigma_translation = 0);

/// Pose model at X (W refined at fixed X, then marginalized). Precondition: P.size() ==
/// Q.size(). No covariance with fewer than 3 poses.
ResidualCovariance pose_residual_covariance(const std::vector<lie::Se3d>& P,
                                            const std::vector<lie::Se3d>& Q, const lie::Se3d& X,
                                            double sigma_rotation = 0,
                                            double sigma_translation = 0);

/// The "units" check: the screw slides d = t . n of paired motions (n the unit rotation axis) are
/// equal under A X = X B whatever X is (docs/math.md 7), so their least-squares ratio, eye over
/// hand, is the ratio of the two logs' length units (mm against m: 1000); ok within
/// [1 / max_ratio, max_ratio]. Motions rotating less than 0.05 rad have no usable axis and are
/// left out; when the slides of the two logs correlate below 0.5 they are mostly noise and the
/// check is inconclusive (ok, value 1). The advice names the likely mix-up ("hand in mm, eye in
/// m?"); callers append the option that converts it. Pairs A[k], B[k] up to the shorter set.
Check units_check(const std::vector<lie::Se3d>& A, const std::vector<lie::Se3d>& B,
                  double max_ratio);

/// The checks of solve() on motions A, B for the answer s (whose covariance, if any, is that of
/// the noise: motion_residual_covariance). noise: the residual covariance's sigmas (per
/// component of a motion). See the file comment; never fails, never throws on sizes it was
/// solved with.
Verdict solve_verdict(const std::vector<lie::Se3d>& A, const std::vector<lie::Se3d>& B,
                      const HandEyeSolution& s, const ResidualCovariance& noise,
                      const SolveOptions& options = {});

/// The checks of solve_poses() on paired poses: solve_verdict's on a bounded set of pose pairs
/// (every pair (i < j) up to kVerdictMaxPairs, else every pair of an evenly thinned subset: the
/// checks are about the data, not about the pairs the method used), with the motion noise
/// sqrt(2) x the per-pose noise, then "conventions".
inline constexpr std::size_t kVerdictMaxPairs = 20000;
Verdict solve_poses_verdict(const std::vector<lie::Se3d>& P, const std::vector<lie::Se3d>& Q,
                            const HandEyeSolution& s, const ResidualCovariance& noise,
                            const SolveOptions& options = {});

}  // namespace axxb::solvers
