// Internal: refinement of X on the group against both Batch equations (Ceres, refine.cc).
#pragma once

#include "axxb/lie/core.h"
#include "axxb/lie/se3.h"

namespace axxb::batch::detail {

struct RefineProblem {
  lie::Se3d M_A, M_B;
  Matrix6d Sigma_A, Sigma_B;  ///< noise-corrected sample covariances
  /// Ratio of translational to rotational noise (length per radian): shapes the weights.
  double noise_ratio = 1;
  /// The mismatch model of the calibrated prediction (docs/math.md 6): per-axis rotational noise
  /// variance of the means nu (rad^2) and the relative Wishart variance w of motions present in
  /// one set only. Only their ratio shapes the weights; the level is the a-posteriori factor.
  double mean_noise = 1;
  double sampling = 0;
  double covariance_weight = 1;
  int max_iterations = 50;
};

struct RefineResult {
  lie::Se3d X;
  Matrix6d covariance;  ///< (omega, v), right perturbation
  int iterations = 0;
};

/// Minimises |W_m r_m|^2 + w |W_c r_c|^2 over X = X0 exp(delta), with
/// r_m = log^v(M_A^-1 X M_B X^-1) (Eq. 56, group form) and r_c the upper triangle of
/// Sigma_A - Ad(X) Sigma_B Ad(X)^T (Eq. 55). W_m, W_c whiten the first-order mismatch model of
/// the calibrated prediction (docs/math.md 6): sensor noise N = nu (1, 1, 1, r^2, r^2, r^2),
/// r = noise_ratio, with variance N_k on mean component k and nu (S_kk N_ll + S_ll N_kk) on
/// covariance entry (k, l); plus the Wishart fluctuation of unmatched motions, w S_kk and
/// w (S_kk S_ll + S_kl^2). Their common level is replaced by the a-posteriori variance factor,
/// so the covariance is s0^2 (J^T J)^-1, s0^2 = |r|^2 / (27 - 6). Measured (docs/benchmarks.md,
/// "refined" table, 24 cells x 100 trials): mean d2 / 6 of 1.02-1.46, 80-96 % inside the 95 %
/// ellipsoid (sensor noise alone: 1.19-1.85, 67-91 %).
[[nodiscard]] Result<RefineResult> refine(const lie::Se3d& X0, const RefineProblem& problem);

}  // namespace axxb::batch::detail
