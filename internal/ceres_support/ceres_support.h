// Internal (build-only, never installed; Ceres stays out of public headers): what every Ceres
// user of axxb shares, header-only so that each module links it without an installed library.
//  * SE(3) as a Ceres 2.1 manifold with right perturbations X (+) xi = X exp(xi), xi = (omega, v),
//    matching axxb's convention (Ceres' own EigenQuaternionManifold perturbs on the left, which
//    would put ceres::Covariance's tangent-space result in the wrong frame);
//  * the ceres::LossFunction of an axxb::RobustLoss (axxb/lie/robust_loss.h), built here only;
//  * the solver settings and summary check of solvers' Ceres methods, and the tangent-space
//    covariance of an SE(3) block.
// Used by axxb::solvers (ml, horaud-nonlinear) and axxb::calibrate (the joint refinement); it
// depends on axxb::lie and Ceres only (target axxb_ceres_support, internal/CMakeLists.txt).
#pragma once

#include <ceres/covariance.h>
#include <ceres/loss_function.h>
#include <ceres/manifold.h>
#include <ceres/problem.h>
#include <ceres/solver.h>

#include <Eigen/Geometry>
#include <cmath>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "axxb/lie/core.h"
#include "axxb/lie/quaternion.h"
#include "axxb/lie/robust_loss.h"
#include "axxb/lie/se3.h"

namespace axxb::ceres_support {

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

/// Pose <-> parameter block (the layout above).
inline void to_parameters(const lie::Se3d& X, double* x);
inline lie::Se3d from_parameters(const double* x);

/// The Ceres loss of `loss` (axxb/lie/robust_loss.h) at scale `scale` (whitened residual norm,
/// > 0): nullptr for kNone (plain least squares), else a new ceres::HuberLoss or
/// ceres::CauchyLoss. The problem it is given to owns it (one object may serve many blocks).
inline ceres::LossFunction* ceres_loss(RobustLoss loss, double scale);

/// Maps a Ceres summary to an Error when the solve did not converge (ok() means converged).
/// kNotConverged for NO_CONVERGENCE, kSolverFailure for FAILURE; method prefixes the message.
inline Result<bool> check_summary(const ceres::Solver::Summary& summary, const std::string& method);

/// Covariance (6x6, in the tangent space of the manifold above) of the parameter block x of a
/// solved problem, by ceres::Covariance with DENSE_SVD (exact at this size, and it reports rank
/// deficiency). Unscaled: the residuals must be whitened. nullopt, with the note "covariance not
/// available: <rank_deficient_what> is rank deficient", when it is; with robust (a robust loss
/// was used) the note that the covariance is approximate.
inline std::optional<Matrix6d> tangent_covariance(ceres::Problem* problem, const double* x,
                                                  bool robust,
                                                  const std::string& rank_deficient_what,
                                                  std::vector<std::string>* notes);

/// Solver options of solvers' Ceres methods: dense QR (a handful of parameters), one thread (the
/// same answer on every machine), silent, tight tolerances. Throws InvalidArgument when
/// max_iterations < 1.
inline ceres::Solver::Options solver_options(int max_iterations);

namespace detail {

// exp of a rotation vector as a quaternion: (cos(th/2), sin(th/2) w/th); first order below
// th = 1e-8, where sin(th/2)/th = 1/2 to rounding.
inline Eigen::Quaterniond exp_quaternion(const Eigen::Vector3d& w) {
  const double th = w.norm();
  if (th < 1e-8) return Eigen::Quaterniond(1, 0.5 * w.x(), 0.5 * w.y(), 0.5 * w.z()).normalized();
  const Eigen::Vector3d v = std::sin(0.5 * th) / th * w;
  return Eigen::Quaterniond(std::cos(0.5 * th), v.x(), v.y(), v.z());
}

// Position in Eigen's (x, y, z, w) storage of entry k of a (w, x, y, z) vector.
inline constexpr int kXyzwFromWxyz[4] = {3, 0, 1, 2};

}  // namespace detail

inline void to_parameters(const lie::Se3d& X, double* x) {
  const Eigen::Quaterniond q = X.so3().quaternion();
  x[0] = q.x();
  x[1] = q.y();
  x[2] = q.z();
  x[3] = q.w();
  x[4] = X.translation().x();
  x[5] = X.translation().y();
  x[6] = X.translation().z();
}

inline lie::Se3d from_parameters(const double* x) {
  const Eigen::Quaterniond q(x[3], x[0], x[1], x[2]);
  return lie::Se3d(lie::So3d::unchecked(q.normalized().toRotationMatrix()),
                   Eigen::Vector3d(x[4], x[5], x[6]));
}

inline bool Se3RightManifold::Plus(const double* x, const double* delta, double* out) const {
  const Eigen::Quaterniond q(x[3], x[0], x[1], x[2]);
  const Eigen::Map<const Eigen::Vector3d> t(x + 4), w(delta), v(delta + 3);
  // X exp(xi) = [R dR, t + R J_l(w) v]: the quaternion is updated by product (no re-derivation
  // from a matrix), which keeps its sign continuous along the iteration.
  const Eigen::Quaterniond qn = (q * detail::exp_quaternion(w)).normalized();
  const Eigen::Vector3d tn = t + q.normalized() * (lie::left_jacobian<double>(w) * v);
  out[0] = qn.x();
  out[1] = qn.y();
  out[2] = qn.z();
  out[3] = qn.w();
  out[4] = tn.x();
  out[5] = tn.y();
  out[6] = tn.z();
  return true;
}

inline bool Se3RightManifold::PlusJacobian(const double* x, double* jacobian) const {
  // d(q exp(w))/dw at 0 = (1/2) L(q) [0; I3] in (w, x, y, z) rows; dt/dv = R; others 0.
  const Eigen::Quaterniond q(x[3], x[0], x[1], x[2]);
  const Eigen::Matrix4d L = lie::quaternion_left_matrix(q);
  Eigen::Map<Eigen::Matrix<double, 7, 6, Eigen::RowMajor>> J(jacobian);
  J.setZero();
  for (int r = 0; r < 4; ++r)
    J.block<1, 3>(detail::kXyzwFromWxyz[r], 0) = 0.5 * L.block<1, 3>(r, 1);
  J.block<3, 3>(4, 3) = q.normalized().toRotationMatrix();
  return true;
}

inline bool Se3RightManifold::Minus(const double* y, const double* x, double* y_minus_x) const {
  // The exact inverse of Plus on the ambient vectors, quaternion sign included (Ceres' manifold
  // invariants compare ambient vectors): the rotation vector comes from dq = conj(q_x) q_y
  // without flipping dq to w >= 0, so its angle lies in [0, 2 pi); then
  // v = J_l^-1(omega) R_x^T (t_y - t_x), J_l^-1 being finite below 2 pi.
  const Eigen::Quaterniond qx(x[3], x[0], x[1], x[2]), qy(y[3], y[0], y[1], y[2]);
  const Eigen::Quaterniond dq = qx.normalized().conjugate() * qy.normalized();
  const double s = dq.vec().norm();
  const Eigen::Vector3d w = s < 1e-300 ? Eigen::Vector3d(2 * dq.vec())
                                       : Eigen::Vector3d(2 * std::atan2(s, dq.w()) / s * dq.vec());
  const Eigen::Vector3d dt(y[4] - x[4], y[5] - x[5], y[6] - x[6]);
  const Eigen::Vector3d v =
      lie::left_jacobian_inverse<double>(w) * (qx.normalized().conjugate() * dt);
  for (int k = 0; k < 3; ++k) {
    y_minus_x[k] = w(k);
    y_minus_x[3 + k] = v(k);
  }
  return true;
}

inline bool Se3RightManifold::MinusJacobian(const double* x, double* jacobian) const {
  // d log(X^-1 Y)/dY at Y = X: omega = 2 vec(conj(q_x) q_y) to first order, so
  // d omega / d q_y = 2 [rows x, y, z of L(conj(q_x))]; d v / d t_y = R^T.
  const Eigen::Quaterniond q(x[3], x[0], x[1], x[2]);
  const Eigen::Matrix4d L = lie::quaternion_left_matrix(Eigen::Quaterniond(q.conjugate()));
  Eigen::Map<Eigen::Matrix<double, 6, 7, Eigen::RowMajor>> J(jacobian);
  J.setZero();
  for (int c = 0; c < 4; ++c) J.block<3, 1>(0, detail::kXyzwFromWxyz[c]) = 2 * L.block<3, 1>(1, c);
  J.block<3, 3>(3, 4) = q.normalized().toRotationMatrix().transpose();
  return true;
}

inline ceres::LossFunction* ceres_loss(RobustLoss loss, double scale) {
  switch (loss) {
    case RobustLoss::kNone:
      return nullptr;
    case RobustLoss::kHuber:
      return new ceres::HuberLoss(scale);
    case RobustLoss::kCauchy:
      return new ceres::CauchyLoss(scale);
  }
  return nullptr;
}

inline Result<bool> check_summary(const ceres::Solver::Summary& summary,
                                  const std::string& method) {
  if (summary.termination_type == ceres::CONVERGENCE ||
      summary.termination_type == ceres::USER_SUCCESS) {
    return true;
  }
  if (summary.termination_type == ceres::NO_CONVERGENCE) {
    return Error{ErrorCode::kNotConverged,
                 method + ": Ceres did not converge in " +
                     std::to_string(summary.iterations.size()) + " iterations (cost " +
                     std::to_string(summary.initial_cost) + " -> " +
                     std::to_string(summary.final_cost) + "); raise max_iterations"};
  }
  return Error{ErrorCode::kSolverFailure, method + ": Ceres failed: " + summary.message};
}

inline std::optional<Matrix6d> tangent_covariance(ceres::Problem* problem, const double* x,
                                                  bool robust,
                                                  const std::string& rank_deficient_what,
                                                  std::vector<std::string>* notes) {
  ceres::Covariance::Options copt;
  copt.algorithm_type = ceres::DENSE_SVD;
  copt.null_space_rank = 0;
  ceres::Covariance covariance(copt);
  const std::vector<std::pair<const double*, const double*>> blocks = {{x, x}};
  if (!covariance.Compute(blocks, problem)) {
    notes->push_back("covariance not available: " + rank_deficient_what + " is rank deficient");
    return std::nullopt;
  }
  Eigen::Matrix<double, 6, 6, Eigen::RowMajor> C;
  covariance.GetCovarianceBlockInTangentSpace(x, x, C.data());
  if (robust) notes->push_back("covariance computed with a robust loss: approximate");
  return Matrix6d(C);
}

inline ceres::Solver::Options solver_options(int max_iterations) {
  if (max_iterations < 1) throw InvalidArgument("max_iterations must be >= 1");
  ceres::Solver::Options o;
  o.linear_solver_type = ceres::DENSE_QR;
  o.max_num_iterations = max_iterations;
  o.logging_type = ceres::SILENT;
  o.minimizer_progress_to_stdout = false;
  o.function_tolerance = 1e-14;
  o.gradient_tolerance = 1e-14;
  o.parameter_tolerance = 1e-14;
  o.num_threads = 1;
  return o;
}

}  // namespace axxb::ceres_support
