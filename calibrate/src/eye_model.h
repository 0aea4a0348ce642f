// The residual model of calibrate's joint refinement (calibrate.cc): the SE(3) parameter block,
// the interpolated hand stream, the noise model and the eye-sample cost with its analytic
// Jacobian. Internal (not installed); in its own unit so that tests/calibrate/eye_model_test.cc
// can check the Jacobian against central differences.
#pragma once

#include <ceres/sized_cost_function.h>

#include <cmath>
#include <cstddef>
#include <utility>
#include <vector>

#include "axxb/invariants/stream.h"
#include "axxb/lie/se3.h"
#include "ceres_support.h"  // internal/ceres_support (axxb_ceres_support)

namespace axxb::calibrate::detail {

using invariants::PoseStream;
using lie::Se3d;

// SE(3) parameter blocks: the shared manifold (7 doubles, quaternion x, y, z, w then t; right
// perturbation X exp(delta), delta = (omega, v)), so that GetCovarianceBlockInTangentSpace
// returns the covariance of delta in axxb's convention. Ceres 2.1's EigenQuaternionManifold
// perturbs on the left, which would put the covariance in the wrong frame.
using ceres_support::from_parameters;
using ceres_support::Se3RightManifold;
using ceres_support::to_parameters;

// The hand stream with each segment's log^v(H_k^-1 H_{k+1}) precomputed: the same
// piecewise-geodesic interpolation as invariants::interpolate.
struct HandModel {
  const PoseStream* stream = nullptr;
  std::vector<Vector6d> segment_log;

  explicit HandModel(const PoseStream& s);

  // P(time) = H_k exp(u log^v(H_k^-1 H_{k+1})), k = invariants::segment_index(time), with the
  // fraction u = (time - t_k) / (t_{k+1} - t_k) in *u and k in *k when given.
  Se3d at(double time, double* u = nullptr, std::size_t* k = nullptr) const;
};

// Per-component noise variances of the residual of one eye sample (rad^2, length unit^2): the
// eye pose's own noise plus the noise the interpolated hand pose carries. With i.i.d. pose noise
// e_i on the hand samples, P(s) = P_i exp(u log(P_i^-1 P_{i+1})) carries (1 - u) e_i + u e_{i+1}
// to first order, so
//   V(u) = v_eye + ((1 - u)^2 + u^2) v_hand,   u = the fraction of the hand segment at s + tau.
// Why it matters: with a constant weight the expected cost of a sample is
// v_eye + ((1 - u)^2 + u^2) v_hand + (model misfit)^2, which falls as u moves to 1/2, so least
// squares pulls tau towards putting the eye samples mid-segment: a bias of the order of
// mean(2u - 1) v_hand / (dt |velocity|^2), 0.1-0.3 ms at 1 mrad / 1 mm with a 100 Hz hand and a
// 30 Hz eye (measured by bench/streams_accuracy; 5x the reported std). Weighting by 1 / V(u(tau))
// makes the expected score zero at the true tau: d/dtau E[r^2 / V] = (2 E[r r'] - V') / V = 0,
// since E[r r'] = (2u - 1) v_hand / dt = V' / 2.
//
// Stamp jitter (CalibrateOptions::model_stamp_jitter). An eye pose stamped s_k = c_k + d_k
// (capture time c_k, jitter d_k ~ N(0, j_eye^2)) is Q_k = W P(s_k - d_k + tau) X, so to first
// order E_k = exp(-d_k v_k) with v_k = Ad(X^-1) xi_hand(s_k + tau) the eye's body velocity
// (xi_hand the hand's body velocity). A jittered hand stamp moves the interpolated hand pose
// along the same velocity by -((1 - u) d_i + u d_{i+1}). The per-sample covariance is then
//   S_k = diag(V(u_k)) + (j_eye^2 + ((1 - u_k)^2 + u_k^2) j_hand^2) v_k v_k^T,
// a rank-1 term along the velocity, and r_k = S_k^-1/2 E_k with the closed-form inverse square
// root of D + a v v^T: with z = D^-1/2 e, w = D^-1/2 v,
//   S^-1/2 e = z - (1 - 1 / sqrt(1 + a |w|^2)) (w.z / |w|^2) w
// (the symmetric root: (I - b w w^T / |w|^2)^2 = (I + a w w^T)^-1 for b = 1 - (1+a|w|^2)^-1/2).
// Without it the fast samples, whose residuals are dominated by jitter along the velocity, get
// the weight of the slow ones (2 ms at ~1 rad/s is 2 mrad against 1 mrad pose noise: the rotation
// error was 1.6x the oracle's in bench/streams_accuracy). j_eye, j_hand: stamp_jitter().
struct NoiseModel {
  double eye_r = 1, eye_t = 1;             // eye pose noise per component
  double hand_r = 0, hand_t = 0;           // hand pose noise per component (at a hand stamp)
  double jitter_eye = 0, jitter_hand = 0;  // stamp jitter variances (s^2)

  // 1 / sqrt(V(u)) for rotation and translation.
  template <typename T>
  std::pair<T, T> weights(const T& u) const {
    using std::sqrt;
    const T c = (T(1) - u) * (T(1) - u) + u * u;
    return {T(1) / sqrt(T(eye_r) + c * T(hand_r)), T(1) / sqrt(T(eye_t) + c * T(hand_t))};
  }
  // S(u, v)^-1/2 e (above); e = (omega, t) unweighted, v the eye body velocity.
  template <typename T>
  Vector6<T> whiten(const T& u, const Vector6d& v, const Vector6<T>& e) const {
    using std::sqrt;
    const auto [w_r, w_t] = weights(u);
    Vector6<T> z, w;
    for (int k = 0; k < 3; ++k) {
      z(k) = w_r * e(k);
      z(3 + k) = w_t * e(3 + k);
      w(k) = w_r * T(v(k));
      w(3 + k) = w_t * T(v(3 + k));
    }
    const T c = (T(1) - u) * (T(1) - u) + u * u;
    const T a = T(jitter_eye) + c * T(jitter_hand);
    const T n2 = w.squaredNorm();
    if (!(lie::detail::scalar_value(a) > 0) || !(lie::detail::scalar_value(n2) > 0)) return z;
    const T b = T(1) - T(1) / sqrt(T(1) + a * n2);
    return z - (b * w.dot(z) / n2) * w;
  }
  // The mean-over-u variance (u uniform: mean c = 2/3), for reporting one sigma per part.
  double total_sigma_r() const { return std::sqrt(eye_r + hand_r * 2.0 / 3.0); }
  double total_sigma_t() const { return std::sqrt(eye_t + hand_t * 2.0 / 3.0); }
};

// Whitened residual r = S^-1/2 e (NoiseModel::whiten) of one eye sample, e = (log R_E, t_E),
// E = Q^-1 W P(s + tau) X; with J, its Jacobian (6x13) in the tangent space of
// (X exp(dx), W exp(dw), tau + dt):
//   de/dx   = D,                          D = [J_r^-1(log R_E) 0; 0 R_E] (E exp(d), docs/math.md 1)
//   de/dw   = D Ad((P X)^-1),             W exp(dw) P X = W P X exp(Ad((P X)^-1) dw)
//   de/dtau = D Ad(X^-1) xi_k / dt_k,     P(t + dt) = P exp(xi_k dt / dt_k) on hand segment k
// and dr = M de + (dr/du) du with M = dr/de, du/dtau = 1 / dt_k (the weights depend on u).
// Exact on each hand segment; at a hand stamp, tau's derivative is that of segment_index's segment.
Vector6d eye_residual(const HandModel& hand, const Se3d& Q_inv, double s, const NoiseModel& noise,
                      const Vector6d& velocity, const Se3d& X, const Se3d& W, double tau,
                      Eigen::Matrix<double, 6, 13>* J = nullptr);

// The eye-sample cost on the parameter blocks (x[7], w[7], tau[1]) with the analytic Jacobian of
// eye_residual. Ceres multiplies an ambient Jacobian by the manifold's PlusJacobian; J_tangent
// times MinusJacobian (its left inverse) gives back J_tangent exactly. It replaced autodiff on
// Jet<15>, 43% of calibrate's time on 600 eye poses.
class EyeCost : public ceres::SizedCostFunction<6, 7, 7, 1> {
 public:
  EyeCost(const HandModel* hand, const Se3d& Q_inv, double s, const NoiseModel& noise,
          const Vector6d& velocity)
      : hand_(hand), Q_inv_(Q_inv), s_(s), noise_(noise), velocity_(velocity) {}
  bool Evaluate(double const* const* parameters, double* residuals,
                double** jacobians) const override;

 private:
  const HandModel* hand_;
  Se3d Q_inv_;
  double s_;
  NoiseModel noise_;
  Vector6d velocity_;  // eye body velocity (jitter term of NoiseModel::whiten), held fixed
};

}  // namespace axxb::calibrate::detail
