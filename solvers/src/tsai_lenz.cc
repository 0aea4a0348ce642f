// Tsai and Lenz 1989, "A new technique for fully autonomous and efficient 3D robotics hand/eye
// calibration" (review ref. [1]; OpenCV's CALIB_HAND_EYE_TSAI, the default of calibrateHandEye).
//
// Rotation. With modified Rodrigues vectors P = 2 sin(theta/2) n (twice the quaternion's vector
// part, w >= 0), P_A = R_X P_B. For a rotation with Cayley (Gibbs) vector g = tan(phi/2) k,
// R u - u = g x (R u + u), hence hat(P_A + P_B) g = P_B - P_A: 3 equations of rank 2 per pair,
// solved in least squares over all pairs (3x3 normal equations). Tsai's paper solves for
// P'_X = g and recovers P_X = 2 g / sqrt(1 + |g|^2); we build R_X from g directly with the
// Cayley formula, which is the same rotation. theta_X = pi has no finite g: the method loses
// accuracy as the true rotation of X approaches pi (a property of the parametrization).
// Translation: the stacked (I - R_A) t_X = t_A - R_X t_B, as Tsai's second step.
#include <Eigen/Eigenvalues>
#include <algorithm>
#include <sstream>

#include "common.h"

namespace axxb::solvers {

using lie::Se3d;
using lie::So3d;

Result<HandEyeSolution> tsai_lenz(const std::vector<Se3d>& A, const std::vector<Se3d>& B,
                                  const SolveOptions& options) {
  detail::require_same_size(A, B, "tsai-lenz");
  Result<MotionCheck> check = check_motions(A, B, options);
  if (!check) return Error{check.error().code, "tsai-lenz: " + check.error().message};
  Eigen::Matrix3d N = Eigen::Matrix3d::Zero();
  Eigen::Vector3d r = Eigen::Vector3d::Zero();
  int skipped = 0;
  for (std::size_t i = 0; i < A.size(); ++i) {
    const Eigen::Quaterniond qa = A[i].so3().quaternion(), qb = B[i].so3().quaternion();
    const double theta = 2 * std::atan2(qa.vec().norm(), qa.w());
    if (theta < options.min_rotation_angle) {
      ++skipped;
      continue;
    }
    const Eigen::Vector3d Pa = 2 * qa.vec(), Pb = 2 * qb.vec();
    const Eigen::Matrix3d C = lie::hat<double>(Pa + Pb);
    N.noalias() += C.transpose() * C;
    r.noalias() += C.transpose() * (Pb - Pa);
  }
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(N);
  const Eigen::Vector3d ev = es.eigenvalues();
  if (!(ev(0) > 1e-14 * ev(2))) {
    std::ostringstream msg;
    msg << "tsai-lenz: the Rodrigues system hat(P_A + P_B) g = P_B - P_A is rank deficient "
        << "(eigenvalues " << ev(0) << " / " << ev(2)
        << "): the rotation of X is near pi (no finite Cayley vector) or the axes are parallel";
    return Error{ErrorCode::kDegenerateMotion, msg.str()};
  }
  const Eigen::Vector3d g =
      es.eigenvectors() * (es.eigenvectors().transpose() * r).cwiseQuotient(ev);
  const double gg = g.squaredNorm();
  const Eigen::Matrix3d R =
      ((1 - gg) * Eigen::Matrix3d::Identity() + 2 * g * g.transpose() + 2 * lie::hat<double>(g)) /
      (1 + gg);
  Result<HandEyeSolution> out =
      detail::finish_with_translation("tsai-lenz", So3d::project(R), A, B, options);
  if (out) {
    out->diagnostics["rodrigues_condition"] = ev(2) / ev(0);
    detail::note_skipped(skipped, A.size(), options.min_rotation_angle, &*out);
  }
  return out;
}

}  // namespace axxb::solvers
