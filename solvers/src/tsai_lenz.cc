// Tsai and Lenz 1989, "A new technique for fully autonomous and efficient 3D robotics hand/eye
// calibration" (ref. [1] of Ma and Chirikjian's review; OpenCV's CALIB_HAND_EYE_TSAI, the default
// of calibrateHandEye).
//
// Rotation. With modified Rodrigues vectors P = 2 sin(theta/2) n (twice the quaternion's vector
// part, w >= 0), P_A = R_X P_B. For a rotation with Cayley (Gibbs) vector g = tan(phi/2) k,
// R u - u = g x (R u + u), hence hat(P_A + P_B) g = P_B - P_A: 3 equations of rank 2 per pair,
// solved in least squares over all pairs (3x3 normal equations). Tsai's paper solves for
// P'_X = g and recovers P_X = 2 g / sqrt(1 + |g|^2); we build R_X from g directly with the
// Cayley formula, which is the same rotation. theta_X = pi has no finite g, and the error of
// the least squares grows with |g| = tan(theta_X / 2) (OpenCV's TSAI, which has no remedy, is
// 5-25x less accurate than Park-Martin for X near a half-turn).
//
// Frame conditioning (axxb's addition, not in the paper): A X = X B implies A X' = X' B' for
// X' = X S, B' = S^T B S and any fixed rotation S, and P_B' = S^T P_B. When the first solve
// gives theta_X > 90 deg (|g| > 1), we solve once more with S = R_X^T from the first solve, so
// that X' is near the identity, where the Cayley parametrization is best conditioned, and
// return X' S^T. The second solve is Tsai-Lenz's least squares again, in a rotated eye frame;
// exact data stay exact (any S), and the error no longer depends on theta_X.
// Translation: the stacked (I - R_A) t_X = t_A - R_X t_B, as Tsai's second step.
#include <Eigen/Eigenvalues>
#include <algorithm>
#include <limits>
#include <sstream>

#include "common.h"

namespace axxb::solvers {

using lie::Se3d;
using lie::So3d;

Result<HandEyeSolution> detail::tsai_lenz_body(const std::vector<Se3d>& A,
                                               const std::vector<Se3d>& B,
                                               const SolveOptions& options) {
  std::vector<Eigen::Vector3d> Pa, Pb;  // modified Rodrigues vectors of the rotating motions
  Pa.reserve(A.size());
  Pb.reserve(A.size());
  int skipped = 0;
  for (std::size_t i = 0; i < A.size(); ++i) {
    const Eigen::Quaterniond qa = A[i].so3().quaternion(), qb = B[i].so3().quaternion();
    const double theta = 2 * std::atan2(qa.vec().norm(), qa.w());
    if (theta < options.degeneracy.min_rotation_angle) {
      ++skipped;
      continue;
    }
    Pa.push_back(2 * qa.vec());
    Pb.push_back(2 * qb.vec());
  }
  // One Tsai-Lenz rotation solve with the eye frame rotated by S (P_B -> S^T P_B); returns R_X'.
  double condition = 0;
  auto solve_rotation = [&](const Eigen::Matrix3d& S) -> Result<Eigen::Matrix3d> {
    Eigen::Matrix3d N = Eigen::Matrix3d::Zero();
    Eigen::Vector3d r = Eigen::Vector3d::Zero();
    for (std::size_t i = 0; i < Pa.size(); ++i) {
      const Eigen::Vector3d pb = S.transpose() * Pb[i];
      const Eigen::Matrix3d C = lie::hat<double>(Pa[i] + pb);
      N.noalias() += C.transpose() * C;
      r.noalias() += C.transpose() * (pb - Pa[i]);
    }
    Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(N);
    const Eigen::Vector3d ev = es.eigenvalues();
    if (!(ev(0) > 1e-14 * ev(2))) {
      std::ostringstream msg;
      msg << "tsai-lenz: the Rodrigues system hat(P_A + P_B) g = P_B - P_A is rank deficient "
          << "(eigenvalues " << ev(0) << " / " << ev(2)
          << "): the rotation axes are parallel (or the rotation of X is a half-turn)";
      return Error{ErrorCode::kDegenerateMotion, msg.str()};
    }
    condition = ev(2) / ev(0);
    const Eigen::Vector3d g =
        es.eigenvectors() * (es.eigenvectors().transpose() * r).cwiseQuotient(ev);
    const double gg = g.squaredNorm();
    return Eigen::Matrix3d(
        ((1 - gg) * Eigen::Matrix3d::Identity() + 2 * g * g.transpose() + 2 * lie::hat<double>(g)) /
        (1 + gg));
  };
  // Near a half-turn the first solve is unreliable: it can come out anywhere, also with a small
  // |g| (seen: 1 trial in 100 at 0.02 rad noise, rotation error 2.9 rad, as OpenCV's TSAI). So
  // the system is also solved in the eye frames rotated by the half-turns about x, y and z: for
  // any R_X one of X, X S_x, X S_y, X S_z is within 109.5 deg of the identity (|g| <= 1.42).
  // The candidate with the smallest frame-independent misfit sum |P_A - R P_B|^2 of the
  // equation Tsai's method rests on wins.
  const auto misfit = [&](const Eigen::Matrix3d& R) {
    double f = 0;
    for (std::size_t i = 0; i < Pa.size(); ++i) f += (Pa[i] - R * Pb[i]).squaredNorm();
    return f;
  };
  Eigen::Matrix3d R;
  double best = std::numeric_limits<double>::infinity(), best_condition = 0;
  Error last_error{ErrorCode::kDegenerateMotion, "tsai-lenz: no frame gave a solution"};
  for (int k = 0; k < 4; ++k) {
    Eigen::Vector3d d = Eigen::Vector3d::Ones();
    if (k > 0) {  // the half-turn about axis k - 1: diag with +1 on that axis, -1 elsewhere
      d = -d;
      d(k - 1) = 1;
    }
    const Eigen::Matrix3d S = d.asDiagonal();
    Result<Eigen::Matrix3d> r = solve_rotation(S);
    if (!r) {
      last_error = r.error();
      continue;
    }
    const Eigen::Matrix3d Rk = So3d::project(*r * S.transpose()).matrix();
    const double f = misfit(Rk);
    if (f < best) {
      best = f;
      R = Rk;
      best_condition = condition;
    }
  }
  if (!std::isfinite(best)) return last_error;
  // |g| > 1 <=> trace R < 1 <=> theta_X > 90 deg: solve once more in the frame of the winner,
  // where X' = X S is near the identity and the Cayley parametrization best conditioned.
  bool conditioned = false;
  if (R.trace() < 1) {
    const Eigen::Matrix3d S = R.transpose();
    Result<Eigen::Matrix3d> r = solve_rotation(S);
    if (r) {
      const Eigen::Matrix3d Rc = So3d::project(*r * S.transpose()).matrix();
      // Kept unless clearly worse (never seen; exact data tie at rounding level).
      if (misfit(Rc) <= 2 * best + 1e-24 * static_cast<double>(Pa.size())) {
        R = Rc;
        best_condition = condition;
        conditioned = true;
      }
    }
  }
  Result<HandEyeSolution> out =
      detail::finish_with_translation("tsai-lenz", So3d::project(R), A, B, options);
  if (out) {
    out->diagnostics["rodrigues_condition"] = best_condition;
    out->diagnostics["frame_conditioned"] = conditioned ? 1 : 0;
    detail::note_skipped(skipped, A.size(), options.degeneracy.min_rotation_angle, &*out);
  }
  return out;
}

}  // namespace axxb::solvers
