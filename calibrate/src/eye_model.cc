// The residual model of calibrate's joint refinement (eye_model.h).
#include "eye_model.h"

#include <ceres/jet.h>

namespace axxb::calibrate::detail {

HandModel::HandModel(const PoseStream& s) : stream(&s), segment_log(s.size() - 1) {
  for (std::size_t k = 0; k + 1 < s.size(); ++k) {
    segment_log[k] = (s.pose[k].inverse() * s.pose[k + 1]).log();
  }
}

Se3d HandModel::at(double time, double* u_out, std::size_t* k_out) const {
  const std::size_t k = invariants::segment_index(*stream, time);
  const double u = (time - stream->t[k]) / (stream->t[k + 1] - stream->t[k]);
  if (u_out) *u_out = u;
  if (k_out) *k_out = k;
  return stream->pose[k] * Se3d::exp(segment_log[k] * u);
}

Vector6d eye_residual(const HandModel& hand, const Se3d& Q_inv, double s, const NoiseModel& noise,
                      const Vector6d& velocity, const Se3d& X, const Se3d& W, double tau,
                      Eigen::Matrix<double, 6, 13>* J) {
  double u = 0;
  std::size_t k = 0;
  const Se3d P = hand.at(s + tau, &u, &k);
  const Se3d E = Q_inv * W * P * X;
  const Eigen::Vector3d phi = E.so3().log();
  Vector6d e;
  e << phi, E.translation();
  if (!J) return noise.whiten(u, velocity, e);

  // One Jet<7> pass through the (cheap) whitening gives M = dr/de (6x6) and dr/du together.
  using Jet = ceres::Jet<double, 7>;
  Vector6<Jet> ej;
  for (int i = 0; i < 6; ++i) ej(i) = Jet(e(i), i);
  const Vector6<Jet> z = noise.whiten(Jet(u, 6), velocity, ej);
  Vector6d r;
  Eigen::Matrix<double, 6, 6> M;
  Vector6d dr_du;
  for (int i = 0; i < 6; ++i) {
    r(i) = z(i).a;
    M.row(i) = z(i).v.head<6>().transpose();
    dr_du(i) = z(i).v(6);
  }
  Eigen::Matrix<double, 6, 6> D = Eigen::Matrix<double, 6, 6>::Zero();
  D.topLeftCorner<3, 3>() = lie::right_jacobian_inverse<double>(phi);
  D.bottomRightCorner<3, 3>() = E.rotation();
  const Eigen::Matrix<double, 6, 6> MD = M * D;
  const double dt = hand.stream->t[k + 1] - hand.stream->t[k];
  J->leftCols<6>() = MD;
  J->middleCols<6>(6) = MD * lie::adjoint((P * X).inverse());
  J->col(12) = MD * (lie::adjoint(X.inverse()) * hand.segment_log[k]) / dt + dr_du / dt;
  return r;
}

bool EyeCost::Evaluate(double const* const* parameters, double* residuals,
                       double** jacobians) const {
  const Se3d X = from_parameters(parameters[0]);
  const Se3d W = from_parameters(parameters[1]);
  const double tau = parameters[2][0];
  Eigen::Map<Vector6d> r(residuals);
  if (!jacobians) {
    r = eye_residual(*hand_, Q_inv_, s_, noise_, velocity_, X, W, tau);
    return true;
  }
  Eigen::Matrix<double, 6, 13> J;
  r = eye_residual(*hand_, Q_inv_, s_, noise_, velocity_, X, W, tau, &J);
  const Se3RightManifold manifold;
  Eigen::Matrix<double, 6, 7, Eigen::RowMajor> minus;
  for (int b = 0; b < 2; ++b) {
    if (!jacobians[b]) continue;
    manifold.MinusJacobian(parameters[b], minus.data());
    Eigen::Map<Eigen::Matrix<double, 6, 7, Eigen::RowMajor>> Jb(jacobians[b]);
    Jb = J.middleCols<6>(6 * b) * minus;
  }
  if (jacobians[2]) {
    Eigen::Map<Vector6d> Jt(jacobians[2]);
    Jt = J.col(12);
  }
  return true;
}

}  // namespace axxb::calibrate::detail
