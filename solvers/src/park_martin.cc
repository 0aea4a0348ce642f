// Park and Martin 1994, "Robot sensor calibration: solving AX = XB on the Euclidean group"
// (docs/math.md 13 (b); Ma and Chirikjian's review, Section 3.2, Eqs. 10-12).
//
// Rotation: for exact data alpha_i = R_X beta_i (log^v R_A = R_X log^v R_B), so
// M = sum beta alpha^T = (sum beta beta^T) R_X^T and R_X = (M^T M)^-1/2 M^T (Eq. 11). We take
// the SVD polar factor U diag(1, 1, det) V^T of M^T (lie::So3::project) instead of the inverse
// square root: it is the same matrix when M is non-singular with det M > 0, and it stays
// defined for two motions (M of rank 2, where the paper falls back on Eq. 10), so one formula
// covers the minimal and the noisy case. Rotation vectors (not unit axes) are used as in the
// paper, which weights each motion by its angle and makes small motions harmless.
//
// Speed: one pass over the motions computes both logs, the degeneracy statistics and M; a
// second pass accumulates the 3x3 translation normal equations. No per-motion heap allocation.
#include <algorithm>

#include "common.h"

namespace axxb::solvers {

using lie::Se3d;
using lie::So3d;

namespace detail {

Result<std::pair<So3d, double>> park_martin_rotation(const Eigen::Matrix3d& S,
                                                     const Eigen::Matrix3d& M, double max_angle,
                                                     int rotating, std::size_t n,
                                                     const SolveOptions& options) {
  Result<MotionCheck> check = check_statistics(S, max_angle, rotating, n, options);
  if (!check) return with_context(check.error(), "park-martin");
  // check_statistics guarantees rank >= 2 of S; M inherits it for consistent data. For
  // inconsistent data (B unrelated to A) M can still be rank < 2: refuse rather than throw.
  Eigen::JacobiSVD<Eigen::Matrix3d> svd(M);
  const Eigen::Vector3d sv = svd.singularValues();
  if (!(sv(1) > 1e-12 * sv(0))) {
    return Error{ErrorCode::kDegenerateMotion,
                 "park-martin: M = sum beta alpha^T has rank < 2 (singular values " +
                     std::to_string(sv(0)) + ", " + std::to_string(sv(1)) +
                     "): the eye rotations do not match the hand rotations"};
  }
  return std::make_pair(So3d::project(M.transpose()), sv(2) / sv(0));
}

}  // namespace detail

Result<HandEyeSolution> detail::park_martin_body(const std::vector<Se3d>& A,
                                                 const std::vector<Se3d>& B,
                                                 const SolveOptions& options) {
  Eigen::Matrix3d S = Eigen::Matrix3d::Zero(), M = Eigen::Matrix3d::Zero();
  double max_angle = 0;
  int rotating = 0;
  for (std::size_t i = 0; i < A.size(); ++i) {
    const Eigen::Vector3d alpha = A[i].so3().log();
    const Eigen::Vector3d beta = B[i].so3().log();
    const double th = alpha.norm();
    max_angle = std::max(max_angle, th);
    if (th >= options.degeneracy.min_rotation_angle) ++rotating;
    S.noalias() += alpha * alpha.transpose();
    M.noalias() += beta * alpha.transpose();
  }
  Result<std::pair<So3d, double>> rot =
      detail::park_martin_rotation(S, M, max_angle, rotating, A.size(), options);
  if (!rot) return rot.error();
  const So3d& R_X = rot->first;
  Result<HandEyeSolution> out = detail::finish_with_translation("park-martin", R_X, A, B, options);
  if (out) {
    out->diagnostics["m_singular_value_ratio"] = rot->second;
  }
  return out;
}

}  // namespace axxb::solvers
