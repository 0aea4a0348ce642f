// axxb/io/rigid.h: the one check of a rigid motion given as numbers (a 4x4 matrix, or a
// translation and a quaternion), shared by the pose-file reader and every other front end (the
// Python module), so that a pose is accepted, repaired or refused the same way wherever it
// comes from.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <string_view>

#include "axxb/io/pose_io.h"
#include "axxb/lie/se3.h"

namespace axxb::io {

/// The largest magnitude of a number of a pose. Inverting a pose (-R^T t) or forming a motion
/// P_i^-1 P_j sums products of entries, which overflow to inf near the double range; no pose
/// log needs more than 1e150 (stamps in nanoseconds are ~1e18), and below it every such sum
/// and |t|^2 stays finite.
inline constexpr double kMaxPoseMagnitude = 1e150;

/// A rigid motion from a 4x4 homogeneous matrix (for 3x4 rows, pass a bottom row 0 0 0 1).
/// Accepted when every entry is finite with |x| <= kMaxPoseMagnitude, the bottom row is
/// (0 0 0 1) to within reject_tolerance, det R > 0 and |R^T R - I|_F <= reject_tolerance; the
/// rotation is then projected onto SO(3) (its orthogonal polar factor, the nearest rotation),
/// so a matrix printed with 6 significant digits is repaired. *deviation (when given) receives
/// |R^T R - I|_F. Otherwise throws InvalidArgument "WHERE: reason" (the reason alone when
/// `where` is empty). Allocates nothing when the matrix is accepted.
lie::Se3d rigid_from_matrix(const Eigen::Matrix4d& M, std::string_view where,
                            double reject_tolerance = ReadOptions{}.matrix_reject_tolerance,
                            double* deviation = nullptr);

/// A rigid motion from a translation and a quaternion (Hamilton). Accepted when every number
/// is finite with |x| <= kMaxPoseMagnitude, q is not zero and | |q| - 1 | < reject_tolerance;
/// q is then normalized and *deviation (when given) receives | |q| - 1 |. Otherwise throws
/// InvalidArgument "WHERE: reason" (the reason alone when `where` is empty).
lie::Se3d rigid_from_quaternion(const Eigen::Vector3d& t, const Eigen::Quaterniond& q,
                                std::string_view where,
                                double reject_tolerance = ReadOptions{}.quaternion_reject_tolerance,
                                double* deviation = nullptr);

}  // namespace axxb::io
