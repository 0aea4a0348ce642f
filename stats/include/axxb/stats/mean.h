// axxb/stats/mean.h: group mean and covariance of a set of rigid motions (docs/math.md 2; Ma and
// Chirikjian's review, Eqs. 50-51, algorithm MEAN of docs/math.md section 2).
#pragma once

#include <string>
#include <vector>

#include "axxb/lie/se3.h"

namespace axxb::stats {

struct MeanOptions {
  /// Stop when the rotation update |delta| < tolerance (rad).
  double tolerance = 1e-12;
  /// Fail with kNotConverged after this many iterations, unless |delta| < accept_tolerance.
  int max_iterations = 100;
  /// An unconverged iteration whose last step is below this is returned with converged = false.
  double accept_tolerance = 1e-8;
  /// Smooth angle weights (docs/math.md 2): w = 1 up to residual angle weight_start, a raised
  /// cosine down to 0 at weight_end. Best under noise for widely spread data (residual angles near
  /// pi).
  bool smooth_weights = false;
  double weight_start = 0.6 * kPi;
  double weight_end = 0.85 * kPi;
  /// Spread gate: when the residual angles do not all lie in the ball of radius pi/2 that
  /// guarantees a unique mean (Karcher), the smallest singular value of the weighted mean of the
  /// rotation matrices (1 for identical rotations, 0 for uniform ones) must exceed
  /// max(min_concentration, 2 / sqrt(n_eff)), else the data are refused as too spread.
  double min_concentration = 0.2;
};

struct MeanResult {
  lie::Se3d mean;          ///< M, the solution of sum_i w_i log^v(M^-1 H_i) = 0
  Matrix6d covariance;     ///< sum_i w_i x_i x_i^T / sum_i w_i, x_i = log^v(M^-1 H_i), (omega, v)
  int iterations = 0;      ///< fixed-point iterations on the rotation
  bool converged = false;  ///< last |delta| < tolerance
  double last_step = 0;    ///< |delta| of the last iteration (rad)
  double max_residual_angle = 0;  ///< max_i |omega_i| (rad), among samples with weight > 0
  double concentration = 0;       ///< smallest singular value of the weighted mean rotation matrix
  bool unique = false;            ///< every residual angle < pi/2: the mean is provably unique
  double effective_count = 0;     ///< (sum w)^2 / sum w^2
  std::vector<std::string> warnings;  ///< e.g. residual angles near pi (cut locus, docs/math.md 6)
};

/// Group mean and covariance (docs/math.md 2, Ma and Chirikjian's review, Eqs. 50-51), right
/// perturbations:
///  1. R0 = polar(sum_i w_i R_i) (SVD, conjugation-equivariant start);
///  2. R <- R exp(sum_i w_i log(R^T R_i) / sum_i w_i) until the step is below tolerance;
///  3. t_M = R (sum_i w_i J_l^-1(w_i))^-1 sum_i w_i J_l^-1(w_i) R^T t_i in closed form,
///     w_i = log^v(R^T R_i) (unique whenever every residual angle < pi);
///  4. Sigma = sum_i w_i x_i x_i^T / sum_i w_i, x_i = (w_i, J_l^-1(w_i) R^T (t_i - t_M)).
/// The result is exactly equivariant: for H_i' = G^-1 H_i G, M' = G^-1 M G and
/// Sigma' = Ad(G^-1) Sigma Ad(G^-1)^T (docs/math.md 3).
/// weights: empty (all 1) or one non-negative finite weight per pose, not all zero.
/// Throws InvalidArgument on an empty set, a weight count mismatch or a bad weight.
/// Returns kTooSpread (spread gate above, or a rank < 2 rotation sum), kNotConverged (kTooSpread
/// instead when the unconverged data also fail the spread gate, e.g. uniform rotations with
/// smooth weights).
[[nodiscard]] Result<MeanResult> mean_and_covariance(const std::vector<lie::Se3d>& poses,
                                                     const MeanOptions& options = {},
                                                     const std::vector<double>& weights = {});

/// The raised-cosine weight of docs/math.md 2 for a residual angle theta.
double smooth_angle_weight(double theta, double start, double end);

}  // namespace axxb::stats
