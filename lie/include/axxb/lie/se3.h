// axxb/lie/se3.h: the rigid-motion group SE(3).
//
// Tangent vectors are xi = (omega, v), rotation first. hat6(xi) = [hat(omega) v; 0 0].
// Perturbations are on the right: H (+) xi = H exp(hat6(xi)), and log^v(M^-1 H) is the
// deviation of H from M (the convention of Ma and Chirikjian's review, Eq. 50). Ad(H) = [R 0;
// hat(t) R R]. References: docs/math.md section 1 (the review's Eq. 53, corrected), Sola et al.
// 2018, Barfoot 2017 (SE(3) Jacobian Q block, permuted to the (omega, v) order).
#pragma once

#include "axxb/lie/so3.h"

namespace axxb::lie {

/// hat6(omega, v) = [hat(omega) v; 0 0] (4x4).
template <typename T>
Matrix4<T> hat6(const Vector6<T>& xi) {
  Matrix4<T> X = Matrix4<T>::Zero();
  X.template topLeftCorner<3, 3>() = hat<T>(xi.template head<3>());
  X.template topRightCorner<3, 1>() = xi.template tail<3>();
  return X;
}

/// Inverse of hat6 (reads the lower triangle of the rotation block).
template <typename T>
Vector6<T> vee6(const Matrix4<T>& X) {
  Vector6<T> xi;
  xi << vee<T>(X.template topLeftCorner<3, 3>()), X.template topRightCorner<3, 1>();
  return xi;
}

/// A rigid motion T_a_b = [R t; 0 1]: maps coordinates in frame b into frame a.
template <typename T>
class Se3 {
 public:
  Se3() : t_(Vector3<T>::Zero()) {}
  Se3(const So3<T>& R, const Vector3<T>& t) : R_(R), t_(t) {}

  /// exp(hat6(omega, v)) = [exp(omega) J_l(omega) v; 0 1]. [Sola Eq. 172; docs/math.md 1]
  static Se3 exp(const Vector6<T>& xi) {
    const Vector3<T> w = xi.template head<3>();
    return Se3(So3<T>::exp(w), left_jacobian<T>(w) * xi.template tail<3>());
  }

  /// From a 4x4 homogeneous matrix: the rotation block as So3::from_matrix (throws
  /// InvalidArgument on NaN, non-orthonormal, det <= 0), and the bottom row must be
  /// (0 0 0 1) to within tolerance.
  static Se3 from_matrix(const Matrix4<T>& M, double tolerance = 1e-6) {
    detail::require_finite(detail::values(M), "pose matrix");
    const double row = detail::scalar_value(
        (M.template bottomRows<1>() - Eigen::Matrix<T, 1, 4>(T(0), T(0), T(0), T(1))).norm());
    if (row > tolerance) {
      std::ostringstream msg;
      msg << "pose matrix is not rigid: bottom row differs from (0 0 0 1) by " << row;
      throw InvalidArgument(msg.str());
    }
    return Se3(So3<T>::from_matrix(M.template topLeftCorner<3, 3>(), tolerance),
               M.template topRightCorner<3, 1>());
  }

  const So3<T>& so3() const { return R_; }
  const Matrix3<T>& rotation() const { return R_.matrix(); }
  const Vector3<T>& translation() const { return t_; }

  Matrix4<T> matrix() const {
    Matrix4<T> M = Matrix4<T>::Identity();
    M.template topLeftCorner<3, 3>() = R_.matrix();
    M.template topRightCorner<3, 1>() = t_;
    return M;
  }

  /// log^v(H) = (omega, J_l^-1(omega) t), omega = log(R). Principal branch: angle in [0, pi].
  /// [Sola Eq. 173; docs/math.md 1]
  Vector6<T> log() const {
    const Vector3<T> w = R_.log();
    Vector6<T> xi;
    xi << w, left_jacobian_inverse<T>(w) * t_;
    return xi;
  }

  Se3 inverse() const {
    const So3<T> Ri = R_.inverse();
    return Se3(Ri, -(Ri * t_));
  }
  Se3 operator*(const Se3& o) const { return Se3(R_ * o.R_, R_ * o.t_ + t_); }
  Vector3<T> operator*(const Vector3<T>& p) const { return R_ * p + t_; }

  template <typename U>
  Se3<U> cast() const {
    return Se3<U>(R_.template cast<U>(), t_.template cast<U>());
  }

 private:
  So3<T> R_;
  Vector3<T> t_;
};

using Se3d = Se3<double>;

/// Adjoint Ad(H) = [R 0; hat(t) R R], so that Ad(H) xi = vee6(H hat6(xi) H^-1) and
/// Ad(H1 H2) = Ad(H1) Ad(H2). (Ma and Chirikjian's review, Eq. 53 as corrected in docs/math.md 4:
/// hat(t_H), not hat(x).)
template <typename T>
Matrix6<T> adjoint(const Se3<T>& H) {
  Matrix6<T> Ad;
  const Matrix3<T>& R = H.rotation();
  Ad << R, Matrix3<T>::Zero(), hat<T>(H.translation()) * R, R;
  return Ad;
}

/// ad(xi) = [hat(omega) 0; hat(v) hat(omega)], so ad(x) y = vee6([hat6 x, hat6 y]) and
/// Ad(exp(x)) = expm(ad(x)). (docs/math.md 1)
template <typename T>
Matrix6<T> ad(const Vector6<T>& xi) {
  Matrix6<T> a;
  const Matrix3<T> W = hat<T>(xi.template head<3>());
  a << W, Matrix3<T>::Zero(), hat<T>(xi.template tail<3>()), W;
  return a;
}

namespace detail {
/// The off-diagonal block Q(omega, v) of the SE(3) left Jacobian [J 0; Q J] in the (omega, v)
/// order (Barfoot 2017 Eq. 7.86, with rho = v, phi = omega):
///   Q = 1/2 V + c1 (W V + V W + W V W) + c2 (W W V + V W W - 3 W V W)
///       + c3 (W V W W + W W V W),
/// c1 = (th - sin th)/th^3, c2 = (th^2 + 2 cos th - 2)/(2 th^4), c3 = (2 th - 3 sin th +
/// th cos th)/(2 th^5). c2 and c3 cancel badly near 0, so below kSeriesThetaSq all three come
/// from their Taylor series to th^6 (derived term by term). Measured in tests/lie/sweep_test.cc:
/// |J_l - reference|_F <= 1e-14 per unit |v|, worst just above the switch (docs/numerics.md).
template <typename T>
Matrix3<T> se3_q_block(const Vector3<T>& w, const Vector3<T>& v) {
  using std::cos;
  using std::sin;
  using std::sqrt;
  const T t2 = w.squaredNorm();
  T c1, c2, c3;
  if (t2 < T(kSeriesThetaSq)) {
    const T t4 = t2 * t2, t6 = t4 * t2;
    c1 = T(1) / T(6) - t2 / T(120) + t4 / T(5040) - t6 / T(362880);
    c2 = T(1) / T(24) - t2 / T(720) + t4 / T(40320) - t6 / T(3628800);
    c3 = T(1) / T(120) - t2 / T(2520) + t4 / T(120960) - t6 / T(9979200);
  } else {
    const T t = sqrt(t2), s = sin(t), c = cos(t);
    c1 = (t - s) / (t2 * t);
    c2 = (t2 + T(2) * c - T(2)) / (T(2) * t2 * t2);
    c3 = (T(2) * t - T(3) * s + t * c) / (T(2) * t2 * t2 * t);
  }
  const Matrix3<T> W = hat<T>(w), V = hat<T>(v);
  const Matrix3<T> WV = W * V, VW = V * W, WVW = WV * W, WW = W * W;
  return T(0.5) * V + c1 * (WV + VW + WVW) + c2 * (WW * V + VW * W - T(3) * WVW) +
         c3 * (WVW * W + W * WVW);
}
}  // namespace detail

/// Left Jacobian of SE(3): exp(xi + d) ~ exp(J_l(xi) d) exp(xi); J_l = [J 0; Q J] in the
/// (omega, v) order, J = SO(3) left Jacobian of omega. [Sola Eq. 179, permuted]
template <typename T>
Matrix6<T> se3_left_jacobian(const Vector6<T>& xi) {
  const Vector3<T> w = xi.template head<3>();
  const Matrix3<T> J = left_jacobian<T>(w);
  Matrix6<T> Jl;
  Jl << J, Matrix3<T>::Zero(), detail::se3_q_block<T>(w, xi.template tail<3>()), J;
  return Jl;
}

/// J_l^-1 = [J^-1 0; -J^-1 Q J^-1 J^-1].
template <typename T>
Matrix6<T> se3_left_jacobian_inverse(const Vector6<T>& xi) {
  const Vector3<T> w = xi.template head<3>();
  const Matrix3<T> Ji = left_jacobian_inverse<T>(w);
  Matrix6<T> Jli;
  Jli << Ji, Matrix3<T>::Zero(), -Ji * detail::se3_q_block<T>(w, xi.template tail<3>()) * Ji, Ji;
  return Jli;
}

/// Right Jacobian: exp(xi + d) ~ exp(xi) exp(J_r(xi) d); J_r(xi) = J_l(-xi). [Sola Eq. 179]
template <typename T>
Matrix6<T> se3_right_jacobian(const Vector6<T>& xi) {
  return se3_left_jacobian<T>(-xi);
}

/// J_r^-1(xi) = J_l^-1(-xi).
template <typename T>
Matrix6<T> se3_right_jacobian_inverse(const Vector6<T>& xi) {
  return se3_left_jacobian_inverse<T>(-xi);
}

/// Geodesic interpolation H0 exp(u log(H0^-1 H1)) (screw motion at constant rate), u in [0, 1].
template <typename T>
Se3<T> interpolate(const Se3<T>& H0, const Se3<T>& H1, const T& u) {
  return H0 * Se3<T>::exp(u * (H0.inverse() * H1).log());
}

}  // namespace axxb::lie
