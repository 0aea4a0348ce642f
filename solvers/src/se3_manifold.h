// Internal (not installed; Ceres stays out of public headers): SE(3) as a Ceres 2.1 manifold
// with right perturbations X (+) xi = X exp(xi), xi = (omega, v), matching axxb's convention.
#pragma once

#include <ceres/loss_function.h>
#include <ceres/manifold.h>
#include <ceres/problem.h>
#include <ceres/solver.h>

#include <optional>
#include <string>
#include <vector>

#include "axxb/lie/core.h"
#include "axxb/lie/robust_loss.h"
#include "axxb/lie/se3.h"

namespace axxb::solvers::detail {

/// Ambient layout: 7 doubles, the unit quaternion in Eigen order (x, y, z, w), then t.
class Se3RightManifold final : public ceres::Manifold {
 public:
  int AmbientSize() const override { return 7; }
  int TangentSize() const override { return 6; }
  bool Plus(const double* x, const double* delta, double* x_plus_delta) const override;
  bool PlusJacobian(const double* x, double* jacobian) const override;
  bool Minus(const double* y, const double* x, double* y_minus_x) const override;
  bool MinusJacobian(const double* x, double* jacobian) const override;
};

/// Pose <-> parameter block.
void to_parameters(const lie::Se3d& X, double* x);
lie::Se3d from_parameters(const double* x);

/// Maps a Ceres summary to an Error when the solve did not converge (nullopt-like: ok() means
/// converged). kNotConverged for NO_CONVERGENCE, kSolverFailure for FAILURE.
Result<bool> check_summary(const ceres::Solver::Summary& summary, const std::string& method);

/// Covariance (6x6, in the tangent space of the manifold above) of the parameter block x of a
/// solved problem, by ceres::Covariance with DENSE_SVD (exact at this size, and it reports rank
/// deficiency). Unscaled: the residuals must be whitened. nullopt, with the note "covariance not
/// available: <rank_deficient_what> is rank deficient", when it is; with robust (a robust loss
/// was used) the note that the covariance is approximate.
std::optional<Matrix6d> tangent_covariance(ceres::Problem* problem, const double* x, bool robust,
                                           const std::string& rank_deficient_what,
                                           std::vector<std::string>* notes);

/// The Ceres loss of `loss` (axxb/lie/robust_loss.h) at scale `scale` (whitened residual norm,
/// > 0): nullptr for kNone (plain least squares), else a new ceres::HuberLoss or
/// ceres::CauchyLoss. The problem it is given to owns it (one object may serve many blocks).
ceres::LossFunction* ceres_loss(RobustLoss loss, double scale);

/// Solver options shared by the Ceres methods: dense QR, silent, tight tolerances.
ceres::Solver::Options solver_options(int max_iterations);

}  // namespace axxb::solvers::detail
