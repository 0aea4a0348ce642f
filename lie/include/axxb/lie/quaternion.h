// axxb/lie/quaternion.h: unit quaternions (Hamilton convention) and their matrix forms.
//
// Files store quaternions as x y z w (TUM, ROS). In memory they are Eigen::Quaternion (which
// stores x y z w and constructs from (w, x, y, z)). Vectors that the solvers build stack the
// scalar first, (w, x, y, z), as Ma and Chirikjian's review does in Sections 3.3-3.4
// (docs/math.md 13 (c)-(f)).
#pragma once

#include "axxb/lie/so3.h"

namespace axxb::lie {

/// Quaternion from a file's x y z w. No normalization and no check: use So3::from_quaternion
/// (which throws InvalidArgument on zero, NaN or non-unit input) to turn it into a rotation.
template <typename T>
Eigen::Quaternion<T> quaternion_from_xyzw(const Vector4<T>& xyzw) {
  return Eigen::Quaternion<T>(xyzw(3), xyzw(0), xyzw(1), xyzw(2));
}

/// The x y z w of a quaternion, in file order.
template <typename T>
Vector4<T> to_xyzw(const Eigen::Quaternion<T>& q) {
  return Vector4<T>(q.x(), q.y(), q.z(), q.w());
}

/// (w, x, y, z) of q, the scalar-first vector the solvers use.
template <typename T>
Vector4<T> to_wxyz(const Eigen::Quaternion<T>& q) {
  return Vector4<T>(q.w(), q.x(), q.y(), q.z());
}

/// Left multiplication matrix: to_wxyz(p * q) = quaternion_left_matrix(p) to_wxyz(q).
template <typename T>
Matrix4<T> quaternion_left_matrix(const Eigen::Quaternion<T>& p) {
  Matrix4<T> L;
  L << p.w(), -p.x(), -p.y(), -p.z(),  //
      p.x(), p.w(), -p.z(), p.y(),     //
      p.y(), p.z(), p.w(), -p.x(),     //
      p.z(), -p.y(), p.x(), p.w();
  return L;
}

/// Right multiplication matrix: to_wxyz(p * q) = quaternion_right_matrix(q) to_wxyz(p).
template <typename T>
Matrix4<T> quaternion_right_matrix(const Eigen::Quaternion<T>& q) {
  Matrix4<T> R;
  R << q.w(), -q.x(), -q.y(), -q.z(),  //
      q.x(), q.w(), q.z(), -q.y(),     //
      q.y(), -q.z(), q.w(), q.x(),     //
      q.z(), q.y(), -q.x(), q.w();
  return R;
}

/// q or -q, whichever has a non-negative dot product with the reference (the same rotation).
/// Quaternion-based solvers need it: q and -q are one rotation but opposite vectors.
template <typename T>
Eigen::Quaternion<T> align_sign(const Eigen::Quaternion<T>& q, const Eigen::Quaternion<T>& ref) {
  Eigen::Quaternion<T> out = q;
  if (q.coeffs().dot(ref.coeffs()) < T(0)) out.coeffs() = -q.coeffs();
  return out;
}

}  // namespace axxb::lie
