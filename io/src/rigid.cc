// The shared pose check (axxb/io/rigid.h). Messages are built only on refusal, so the reader's
// per-line calls cost no allocation.
#include "axxb/io/rigid.h"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <string>

namespace axxb::io {

namespace {

std::string num(double x) {
  std::ostringstream s;
  s.precision(6);
  s << x;
  return s.str();
}

[[noreturn]] void refuse(std::string_view where, const std::string& reason) {
  if (where.empty()) throw InvalidArgument(reason);
  throw InvalidArgument(std::string(where) + ": " + reason);
}

void check_number(double x, const std::string& name, std::string_view where) {
  if (!std::isfinite(x)) refuse(where, name + " is " + num(x) + ": NaN and inf are not allowed");
  if (std::abs(x) > kMaxPoseMagnitude) {
    refuse(where,
           name + " = " + num(x) + " is too large (|x| > 1e150: poses made of it would overflow)");
  }
}

// The orthogonal polar factor of R (the nearest rotation when det R > 0, the same matrix that
// So3::project's SVD gives) by Newton's iteration R <- (R + R^-T) / 2, which converges
// quadratically: a file rounded to 6 digits (|R^T R - I| ~ 1e-6) needs 3 steps. It is ~10x
// cheaper than a 3x3 SVD, which matters for 1e6-line logs.
Eigen::Matrix3d polar_factor(Eigen::Matrix3d R) {
  for (int k = 0; k < 8; ++k) {
    if ((R.transpose() * R - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff() < 4e-16) break;
    R = 0.5 * (R + R.inverse().transpose());
  }
  return R;
}

}  // namespace

lie::Se3d rigid_from_matrix(const Eigen::Matrix4d& M, std::string_view where,
                            double reject_tolerance, double* deviation) {
  for (int r = 0; r < 4; ++r) {
    for (int c = 0; c < 4; ++c) {
      const double x = M(r, c);
      if (!std::isfinite(x) || std::abs(x) > kMaxPoseMagnitude) {
        check_number(x, "entry (" + std::to_string(r) + ", " + std::to_string(c) + ")", where);
      }
    }
  }
  const double bottom =
      std::max({std::abs(M(3, 0)), std::abs(M(3, 1)), std::abs(M(3, 2)), std::abs(M(3, 3) - 1)});
  if (bottom > reject_tolerance) {
    refuse(where, "not a rigid motion: bottom row (" + num(M(3, 0)) + " " + num(M(3, 1)) + " " +
                      num(M(3, 2)) + " " + num(M(3, 3)) + ") is not (0 0 0 1)");
  }
  const Eigen::Matrix3d R = M.topLeftCorner<3, 3>();
  const double dev = (R.transpose() * R - Eigen::Matrix3d::Identity()).norm();
  if (!(R.determinant() > 0) || !(dev <= reject_tolerance)) {
    // So3::from_matrix gives the message (det <= 0, or |R^T R - I|_F above the tolerance).
    try {
      lie::So3d::from_matrix(R, reject_tolerance);
    } catch (const InvalidArgument& e) {
      refuse(where, e.what());
    }
    refuse(where, "rotation matrix is not a rotation");  // unreachable in practice
  }
  if (deviation != nullptr) *deviation = dev;
  return lie::Se3d(lie::So3d::unchecked(polar_factor(R)), M.topRightCorner<3, 1>());
}

lie::Se3d rigid_from_quaternion(const Eigen::Vector3d& t, const Eigen::Quaterniond& q,
                                std::string_view where, double reject_tolerance,
                                double* deviation) {
  static const char* const kNames[7] = {"tx", "ty", "tz", "qx", "qy", "qz", "qw"};
  const double v[7] = {t.x(), t.y(), t.z(), q.x(), q.y(), q.z(), q.w()};
  for (int k = 0; k < 7; ++k) {
    if (!std::isfinite(v[k]) || std::abs(v[k]) > kMaxPoseMagnitude) {
      check_number(v[k], kNames[k], where);
    }
  }
  const double n = q.norm();
  if (n == 0) refuse(where, "zero quaternion (qx qy qz qw all 0)");
  const double dev = std::abs(n - 1);
  if (dev >= reject_tolerance) {
    refuse(where, "quaternion norm " + num(n) + " is off 1 by " + num(100 * dev) + "% (at least " +
                      num(100 * reject_tolerance) +
                      "%): not a unit quaternion (columns must be tx ty tz qx qy qz qw)");
  }
  if (deviation != nullptr) *deviation = dev;
  const Eigen::Quaterniond u(q.coeffs() / n);
  // Every entry is finite and u is unit, so the checks of So3::from_quaternion hold already;
  // skipping its heap-allocating re-check halves the time of a large log.
  return lie::Se3d(lie::So3d::unchecked(u.toRotationMatrix()), t);
}

}  // namespace axxb::io
