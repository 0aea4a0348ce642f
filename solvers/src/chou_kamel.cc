// Chou and Kamel 1991, "Finding the position and orientation of a sensor on a robot manipulator
// using quaternions" (docs/math.md 13 (c); Ma and Chirikjian's review, Section 3.3.1, Eqs. 13-17).
//
// Rotation. q_A q_X = q_X q_B (Eq. 13) is E q_X = 0 with E = L(q_A) - R(q_B) (Eq. 15). Since
// q_A and q_B share the scalar cos(theta/2), E = sin(theta/2) E_0 with E_0 = L(n_A) - R(n_B)
// for the pure axis quaternions. E_0 has rank 2 (its singular values are 0, 0, 2, 2), so
// q_X = V_2 y_2 lies in the span of its last two right singular vectors (Eq. 16). For two
// pairs the paper intersects the two planes; for n pairs we take the unit q closest to every
// plane, the smallest eigenvector of sum_i (I - V_2,i V_2,i^T) (the paper leaves n > 2 open;
// note E_0^T E_0 = 4 (I - V_2 V_2^T), so this rotation coincides with horaud-dornaika's).
//
// Translation. Eq. 17 as printed in the review is garbled; its content (Chou and Kamel's
// derivation) is that each pair fixes t_X up to a line along n_A: (I - R_A) t_X = t_A - R_X t_B
// has the solutions t_p + z n_A with t_p = (1/2)(I - n n^T + cot(theta/2) hat(n))(t_A - R_X t_B),
// the pseudo-inverse of I - R_A applied to the right side. Two pairs with non-parallel axes
// meet in one point; for n pairs t_X is the least-squares point closest to all the lines,
// (sum_i P_i)^-1 sum_i t_p,i with P_i = I - n_i n_i^T.
#include <Eigen/Eigenvalues>
#include <Eigen/SVD>
#include <cmath>
#include <sstream>

#include "axxb/lie/quaternion.h"
#include "common.h"

namespace axxb::solvers {

using lie::Se3d;
using lie::So3d;

Result<HandEyeSolution> detail::chou_kamel_body(const std::vector<Se3d>& A,
                                                const std::vector<Se3d>& B,
                                                const SolveOptions& options) {
  Eigen::Matrix4d K = Eigen::Matrix4d::Zero();
  int skipped = 0;
  for (std::size_t i = 0; i < A.size(); ++i) {
    const detail::AxisAngle a = detail::axis_angle(A[i].so3());
    const detail::AxisAngle b = detail::axis_angle(B[i].so3());
    if (a.angle < options.degeneracy.min_rotation_angle) {
      ++skipped;
      continue;
    }
    const Eigen::Quaterniond na(0, a.axis.x(), a.axis.y(), a.axis.z());
    const Eigen::Quaterniond nb(0, b.axis.x(), b.axis.y(), b.axis.z());
    const Eigen::Matrix4d E0 = lie::quaternion_left_matrix(na) - lie::quaternion_right_matrix(nb);
    Eigen::JacobiSVD<Eigen::Matrix4d> svd(E0, Eigen::ComputeFullV);
    const Eigen::Matrix<double, 4, 2> V2 = svd.matrixV().rightCols<2>();
    K.noalias() += Eigen::Matrix4d::Identity() - V2 * V2.transpose();
  }
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix4d> es(K);
  const Eigen::Vector4d ev = es.eigenvalues();
  if (!(ev(1) > 1e-12 * ev(3))) {
    return Error{ErrorCode::kDegenerateMotion,
                 "chou-kamel: the null planes of E_0 do not meet in a single line (eigenvalues " +
                     std::to_string(ev(0)) + ", " + std::to_string(ev(1)) +
                     "): q_X is not determined"};
  }
  const Eigen::Vector4d q = es.eigenvectors().col(0);
  const So3d R_X = So3d::from_quaternion(Eigen::Quaterniond(q(0), q(1), q(2), q(3)).normalized());

  // Translation: closest point to the lines t_p,i + z n_A,i.
  Eigen::Matrix3d N = Eigen::Matrix3d::Zero();
  Eigen::Vector3d r = Eigen::Vector3d::Zero();
  for (std::size_t i = 0; i < A.size(); ++i) {
    const detail::AxisAngle a = detail::axis_angle(A[i].so3());
    if (a.angle < options.degeneracy.min_rotation_angle) continue;
    const Eigen::Matrix3d P = Eigen::Matrix3d::Identity() - a.axis * a.axis.transpose();
    const double cot_half = std::cos(0.5 * a.angle) / std::sin(0.5 * a.angle);
    const Eigen::Vector3d d = A[i].translation() - R_X * B[i].translation();
    N += P;
    r.noalias() += 0.5 * (P + cot_half * lie::hat<double>(a.axis)) * d;
  }
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> et(N);
  const Eigen::Vector3d evt = et.eigenvalues();
  if (!(evt(0) > options.degeneracy.translation_rank_tolerance * evt(2))) {
    const Eigen::Vector3d dir = et.eigenvectors().col(0);
    std::ostringstream msg;
    msg << "chou-kamel: the solution lines of Eq. 17 are parallel: t_X along (" << dir(0) << ", "
        << dir(1) << ", " << dir(2) << ") in the hand frame is unobservable";
    return Error{ErrorCode::kDegenerateMotion, msg.str()};
  }
  HandEyeSolution out;
  out.X = Se3d(R_X, et.eigenvectors() * (et.eigenvectors().transpose() * r).cwiseQuotient(evt));
  out.method = "chou-kamel";
  detail::add_residual_diagnostics(A, B, &out);
  out.diagnostics["k_eigenvalue_0"] = ev(0);
  out.diagnostics["k_eigenvalue_1"] = ev(1);
  detail::note_skipped(skipped, A.size(), options.degeneracy.min_rotation_angle, &out);
  return out;
}

}  // namespace axxb::solvers
