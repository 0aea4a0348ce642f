// axxb/lie/so3.h: the rotation group SO(3).
//
// Conventions (docs/conventions.md): hat(a) b = a x b; perturbations on the right,
// R (+) d = R exp(hat(d)); rotation vectors w = theta n with theta in [0, pi].
// Reference: Sola, Deray, Atchuthan 2018, "A micro Lie theory" (equation numbers cited below),
// and docs/math.md section 1 (switch points, measured accuracy).
#pragma once

#include <Eigen/Geometry>
#include <Eigen/SVD>
#include <cmath>
#include <sstream>
#include <type_traits>

#include "axxb/lie/core.h"

namespace axxb::lie {

/// Skew matrix: hat(a) b = a x b. [Sola Eq. 9]
template <typename T>
Matrix3<T> hat(const Vector3<T>& a) {
  Matrix3<T> W;
  W << T(0), -a.z(), a.y(), a.z(), T(0), -a.x(), -a.y(), a.x(), T(0);
  return W;
}

/// Inverse of hat, reading the lower triangle: vee(hat(a)) = a. For a matrix that is not
/// skew, use vee_of_skew_part.
template <typename T>
Vector3<T> vee(const Matrix3<T>& W) {
  return Vector3<T>(W(2, 1), W(0, 2), W(1, 0));
}

/// vee((M - M^T)/2): the axial vector of the skew-symmetric part of M.
template <typename T>
Vector3<T> vee_of_skew_part(const Matrix3<T>& M) {
  return T(0.5) * Vector3<T>(M(2, 1) - M(1, 2), M(0, 2) - M(2, 0), M(1, 0) - M(0, 1));
}

namespace detail {
// Below this theta^2, first-order terms are exact in double (theta ~ 1e-8).
inline constexpr double kTinyThetaSq = 1e-16;
// Below this theta^2 (theta ~ 0.14) the coefficients that cancel, (theta - sin)/theta^3 and
// (1 - (theta/2) cot(theta/2))/theta^2, come from series to theta^6. Worst relative error in
// tests/lie/sweep_test.cc: 2.4e-14 for the first (series side; 2.1e-14 closed form), 4.0e-14 /
// 8.9e-14 for the second; J_l and J_l^-1 themselves stay <= 6e-16 (docs/numerics.md).
inline constexpr double kSeriesThetaSq = 2e-2;

/// Coefficients of R = I + a W + b W^2 and J_l = I + b W + c W^2, W = hat(w), t2 = |w|^2.
/// b is computed as 2 sin^2(theta/2)/theta^2, which does not cancel (docs/math.md 1).
template <typename T>
struct Rodrigues {
  T a, b, c;
};

template <typename T>
Rodrigues<T> rodrigues(const T& t2) {
  using std::sin;
  using std::sqrt;
  if (t2 < T(kTinyThetaSq)) {
    return {T(1) - t2 / T(6), T(0.5) - t2 / T(24), T(1) / T(6) - t2 / T(120)};
  }
  const T t = sqrt(t2);
  const T s = sin(t);
  const T h = sin(T(0.5) * t);
  const T c = t2 < T(kSeriesThetaSq)
                  ? T(1) / T(6) - t2 / T(120) + t2 * t2 / T(5040) - t2 * t2 * t2 / T(362880)
                  : (t - s) / (t2 * t);
  return {s / t, T(2) * h * h / t2, c};
}

/// d = (1 - (theta/2) cot(theta/2)) / theta^2, the W^2 coefficient of J_l^-1. Finite at pi
/// (d = 1/pi^2); singular only at theta = 2 pi, outside the principal range.
template <typename T>
T jacobian_inverse_coefficient(const T& t2) {
  using std::cos;
  using std::sin;
  using std::sqrt;
  if (t2 < T(kSeriesThetaSq)) {
    return T(1) / T(12) + t2 / T(720) + t2 * t2 / T(30240) + t2 * t2 * t2 / T(1209600);
  }
  const T t = sqrt(t2);
  const T half = T(0.5) * t;
  return (T(1) - half * cos(half) / sin(half)) / t2;
}

/// The double value of a scalar: the scalar itself for arithmetic types, and the value part
/// (member `a`, recursively) for ceres::Jet, found without including Ceres. The input checks
/// below need it: Jet has no conversion to double, so static_cast<double> does not compile.
template <typename T>
double scalar_value(const T& x) {
  if constexpr (std::is_arithmetic_v<T>) {
    return static_cast<double>(x);
  } else {
    return scalar_value(x.a);
  }
}

/// The matrix of scalar_value of each entry.
template <typename Derived>
Eigen::MatrixXd values(const Eigen::MatrixBase<Derived>& M) {
  using S = typename Derived::Scalar;
  return M.unaryExpr([](const S& x) { return scalar_value(x); });
}

inline void require_finite(const Eigen::Ref<const Eigen::MatrixXd>& M, const char* what) {
  if (!M.allFinite()) throw InvalidArgument(std::string(what) + " has a NaN or infinite entry");
}
}  // namespace detail

/// A rotation matrix, always orthonormal with det +1 (the constructors guarantee it).
template <typename T>
class So3 {
 public:
  /// The identity rotation.
  So3() : R_(Matrix3<T>::Identity()) {}

  /// exp(hat(w)) = I + a W + b W^2 (Rodrigues). [Sola Eq. 132]  Accurate for all |w|,
  /// including |w| = 0 and |w| >= pi.
  static So3 exp(const Vector3<T>& w) {
    const detail::Rodrigues<T> k = detail::rodrigues<T>(w.squaredNorm());
    const Matrix3<T> W = hat(w);
    return So3(Matrix3<T>::Identity() + k.a * W + k.b * W * W);
  }

  /// From a 3x3 matrix that must already be a rotation: throws InvalidArgument on NaN/inf,
  /// |R^T R - I|_F > tolerance, or det <= 0. The accepted matrix is re-projected onto SO(3)
  /// (SVD), so rounding in a file does not accumulate.
  static So3 from_matrix(const Matrix3<T>& M, double tolerance = 1e-6) {
    detail::require_finite(detail::values(M), "rotation matrix");
    const double det = detail::scalar_value(M.determinant());
    if (!(det > 0)) {
      std::ostringstream msg;
      msg << "rotation matrix has det " << det << " <= 0 (a reflection or singular matrix)";
      throw InvalidArgument(msg.str());
    }
    const double dev = detail::scalar_value((M.transpose() * M - Matrix3<T>::Identity()).norm());
    if (dev > tolerance) {
      std::ostringstream msg;
      msg << "rotation matrix is not orthonormal: |R^T R - I|_F = " << dev << " > " << tolerance;
      throw InvalidArgument(msg.str());
    }
    return project(M);
  }

  /// From a unit quaternion (Hamilton). Throws InvalidArgument on NaN/inf, a zero quaternion
  /// or |q| off 1 by more than tolerance; the accepted quaternion is normalized.
  static So3 from_quaternion(const Eigen::Quaternion<T>& q, double tolerance = 1e-6) {
    detail::require_finite(detail::values(q.coeffs()), "quaternion");
    const double n = detail::scalar_value(q.norm());
    if (n == 0) throw InvalidArgument("quaternion is zero");
    if (std::abs(n - 1) > tolerance) {
      std::ostringstream msg;
      msg << "quaternion norm " << n << " is not 1 (tolerance " << tolerance << ")";
      throw InvalidArgument(msg.str());
    }
    return So3(q.normalized().toRotationMatrix());
  }

  /// Nearest rotation in the Frobenius norm: U diag(1, 1, det(U V^T)) V^T from the SVD
  /// M = U S V^T. Throws InvalidArgument on NaN/inf or a rank < 2 matrix (no unique answer).
  static So3 project(const Matrix3<T>& M) {
    detail::require_finite(detail::values(M), "matrix to project");
    Eigen::JacobiSVD<Matrix3<T>> svd(M, Eigen::ComputeFullU | Eigen::ComputeFullV);
    const Vector3<T> s = svd.singularValues();
    if (!(s(1) > T(1e-12) * s(0))) {
      throw InvalidArgument(
          "matrix to project onto SO(3) has rank < 2: nearest rotation not unique");
    }
    Matrix3<T> D = Matrix3<T>::Identity();
    D(2, 2) = (svd.matrixU() * svd.matrixV().transpose()).determinant() < T(0) ? T(-1) : T(1);
    return So3(svd.matrixU() * D * svd.matrixV().transpose());
  }

  /// Wraps a matrix the caller guarantees is a rotation (no check). For internal use on
  /// results of group operations.
  static So3 unchecked(const Matrix3<T>& R) { return So3(R); }

  const Matrix3<T>& matrix() const { return R_; }

  /// Hamilton unit quaternion with w >= 0 (Shepperd's largest-pivot method, via Eigen).
  Eigen::Quaternion<T> quaternion() const {
    Eigen::Quaternion<T> q(R_);
    q.normalize();
    if (q.w() < T(0)) q.coeffs() = -q.coeffs();
    return q;
  }

  /// log^v(R) = theta n with theta in [0, pi]. Through the quaternion: omega = 2 atan2(s, w) q/s,
  /// accurate at 0 and near pi (round trip <= 1e-15, docs/math.md 1). At exactly pi both +-pi n
  /// are valid; the one with the quaternion's sign convention is returned. [Sola Eq. 133]
  Vector3<T> log() const {
    using std::atan2;
    using std::sqrt;
    const Eigen::Quaternion<T> q = quaternion();
    const T n2 = q.vec().squaredNorm();
    const T w = q.w();
    if (n2 < T(detail::kTinyThetaSq) * w * w) return (T(2) / w) * q.vec();
    const T n = sqrt(n2);
    return (T(2) * atan2(n, w) / n) * q.vec();
  }

  /// Rotation angle in [0, pi]: atan2(|vee(R - R^T)|/2, (tr R - 1)/2) (docs/math.md 1), accurate
  /// everywhere, unlike acos((tr R - 1)/2) near 0 and pi.
  T angle() const {
    using std::atan2;
    return atan2(vee_of_skew_part(R_).norm(), T(0.5) * (R_.trace() - T(1)));
  }

  So3 inverse() const { return So3(R_.transpose()); }
  So3 operator*(const So3& other) const { return So3(R_ * other.R_); }
  Vector3<T> operator*(const Vector3<T>& p) const { return R_ * p; }

  template <typename U>
  So3<U> cast() const {
    return So3<U>::unchecked(R_.template cast<U>());
  }

 private:
  explicit So3(const Matrix3<T>& R) : R_(R) {}
  Matrix3<T> R_;
};

using So3d = So3<double>;

/// Left Jacobian of SO(3): exp(w + d) ~ exp(J_l(w) d) exp(w); J_l = I + b W + c W^2.
/// [Sola Eq. 145; docs/math.md 1]
template <typename T>
Matrix3<T> left_jacobian(const Vector3<T>& w) {
  const detail::Rodrigues<T> k = detail::rodrigues<T>(w.squaredNorm());
  const Matrix3<T> W = hat(w);
  return Matrix3<T>::Identity() + k.b * W + k.c * W * W;
}

/// J_l^-1(w) = I - W/2 + d W^2 with d = (1 - (theta/2)cot(theta/2))/theta^2. Defined for
/// theta < 2 pi. [Sola Eq. 146; docs/math.md 1]
template <typename T>
Matrix3<T> left_jacobian_inverse(const Vector3<T>& w) {
  const Matrix3<T> W = hat(w);
  return Matrix3<T>::Identity() - T(0.5) * W +
         detail::jacobian_inverse_coefficient<T>(w.squaredNorm()) * W * W;
}

/// Right Jacobian: exp(w + d) ~ exp(w) exp(J_r(w) d); J_r(w) = J_l(-w). [Sola Eq. 143]
template <typename T>
Matrix3<T> right_jacobian(const Vector3<T>& w) {
  return left_jacobian<T>(-w);
}

/// J_r^-1(w) = J_l^-1(-w). [Sola Eq. 144]
template <typename T>
Matrix3<T> right_jacobian_inverse(const Vector3<T>& w) {
  return left_jacobian_inverse<T>(-w);
}

/// Geodesic interpolation R0 exp(u log(R0^T R1)), u in [0, 1] (extrapolates outside). At
/// angle(R0^T R1) = pi the geodesic is not unique; one of the two is returned.
template <typename T>
So3<T> interpolate(const So3<T>& R0, const So3<T>& R1, const T& u) {
  return R0 * So3<T>::exp(u * (R0.inverse() * R1).log());
}

}  // namespace axxb::lie
