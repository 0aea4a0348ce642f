// axxb/lie/dual_quaternion.h: unit dual quaternions q + eps q' for rigid motions
// (docs/math.md 13 (f); Ma and Chirikjian's review, Section 3.4, Eqs. 21-24; Daniilidis 1999).
#pragma once

#include <cmath>
#include <sstream>

#include "axxb/lie/quaternion.h"
#include "axxb/lie/se3.h"

namespace axxb::lie {

/// Unit dual quaternion q + eps q' with eps^2 = 0 (Eq. 23). For H = [R t; 0 1]:
/// q = quaternion(R) and q' = (1/2) t q, t taken as the pure quaternion (0, t). Then
/// |q| = 1 and q . q' = 0 (Eq. 24), and the product of dual quaternions represents the product
/// of motions, so A X = X B becomes a = q_X b conj(q_X) (Eq. 21). q and -q (both parts
/// negated) represent the same motion.
template <typename T>
struct DualQuaternion {
  Eigen::Quaternion<T> real;  ///< q: the rotation
  Eigen::Quaternion<T> dual;  ///< q' = (1/2) t q

  static DualQuaternion from_se3(const Se3<T>& H) {
    const Eigen::Quaternion<T> q = H.so3().quaternion();
    const Vector3<T>& t = H.translation();
    Eigen::Quaternion<T> d = Eigen::Quaternion<T>(T(0), t.x(), t.y(), t.z()) * q;
    d.coeffs() *= T(0.5);
    return {q, d};
  }

  /// Back to a rigid motion: R from q, t = 2 q' conj(q). Throws InvalidArgument when a part
  /// has a NaN/inf entry, |q| is not 1 (1e-6) or q . q' is not 0 (1e-6): such a dual
  /// quaternion is not a rigid motion.
  Se3<T> to_se3() const {
    detail::require_finite(detail::values(dual.coeffs()), "dual part of the dual quaternion");
    const double cross = detail::scalar_value(real.coeffs().dot(dual.coeffs()));
    if (!(std::abs(cross) <= 1e-6)) {
      std::ostringstream msg;
      msg << "dual quaternion is not unit: q . q' = " << cross << " (must be 0 within 1e-6)";
      throw InvalidArgument(msg.str());
    }
    const So3<T> R = So3<T>::from_quaternion(real);
    const Eigen::Quaternion<T> tq = dual * real.conjugate();
    return Se3<T>(R, T(2) * tq.vec());
  }

  DualQuaternion operator*(const DualQuaternion& o) const {
    Eigen::Quaternion<T> d1 = real * o.dual, d2 = dual * o.real;
    Eigen::Quaternion<T> d;
    d.coeffs() = d1.coeffs() + d2.coeffs();
    return {real * o.real, d};
  }

  /// Quaternion conjugate of both parts: the inverse motion for a unit dual quaternion.
  DualQuaternion conjugate() const { return {real.conjugate(), dual.conjugate()}; }

  /// Screw parameters of Eq. 22: q + eps q' = (cos((theta + eps d)/2),
  /// sin((theta + eps d)/2)(l + eps m)), with angle theta in [0, pi] (sign of q chosen so that
  /// w >= 0), pitch d = l . t, axis direction l and moment m = p x l. Precondition: theta > 0
  /// (for a pure translation the axis l is t/|t| and m = 0; this is returned whenever
  /// sin(theta/2) < 1e-12, where the axis is numerically undefined; theta is exact there too).
  struct Screw {
    T theta, d;
    Vector3<T> l, m;
  };
  Screw screw() const {
    using std::atan2;
    using std::cos;
    using std::sin;
    using std::sqrt;
    Eigen::Quaternion<T> q = real, qd = dual;
    if (q.w() < T(0)) {
      q.coeffs() = -q.coeffs();
      qd.coeffs() = -qd.coeffs();
    }
    const T s = q.vec().norm();
    const Vector3<T> t = T(2) * (qd * q.conjugate()).vec();
    // theta from atan2 in both branches, so screw().theta equals So3::angle() to rounding
    // for every input (returning 0 below the cutoff was off by up to 2e-12 rad).
    const T theta = T(2) * atan2(s, q.w());
    if (s < T(1e-12)) {
      const T tn = t.norm();
      return {theta, tn, tn > T(0) ? Vector3<T>(t / tn) : Vector3<T>::UnitZ(), Vector3<T>::Zero()};
    }
    const Vector3<T> l = q.vec() / s;
    const T d = -T(2) * qd.w() / s;  // from the dual part of cos((theta + eps d)/2)
    // dual vector part: sin(theta/2) m + (d/2) cos(theta/2) l
    const Vector3<T> m = (qd.vec() - T(0.5) * d * cos(T(0.5) * theta) * l) / sin(T(0.5) * theta);
    return {theta, d, l, m};
  }
};

using DualQuaterniond = DualQuaternion<double>;

}  // namespace axxb::lie
