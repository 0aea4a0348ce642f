// Horaud and Dornaika 1995, "Hand-eye calibration" (docs/math.md 13 (d); Ma and Chirikjian's
// review, Section 3.3.2, Eqs. 18-20), linear form.
//
// With unit axes n_A = R_X n_B as pure quaternions, n_A q_X = q_X n_B, i.e. Q_i q_X = 0 with
// Q_i = L(n_A,i) - R(n_B,i) (lie::quaternion_left_matrix / quaternion_right_matrix, scalar
// first). f(q) = sum |Q_i q|^2 = q^T K q (Eq. 18); under |q| = 1 the minimizer is the
// eigenvector of K's smallest eigenvalue (Eqs. 19-20). The review says "smallest positive
// eigenvalue"; for exact data that eigenvalue is 0, and the paper's minimizer is the smallest
// eigenvalue, which is what we take. Motions with angle < min_rotation_angle have no usable
// axis and are skipped here. Translation: the stacked least squares of Eq. 12 (the paper's
// separate second step).
#include <Eigen/Eigenvalues>

#include "axxb/lie/quaternion.h"
#include "common.h"

namespace axxb::solvers {

using lie::Se3d;
using lie::So3d;

Result<HandEyeSolution> detail::horaud_dornaika_body(const std::vector<Se3d>& A,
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
    const Eigen::Matrix4d Q = lie::quaternion_left_matrix(na) - lie::quaternion_right_matrix(nb);
    K.noalias() += Q.transpose() * Q;
  }
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix4d> es(K);
  const Eigen::Vector4d ev = es.eigenvalues();
  if (!(ev(1) > 1e-12 * ev(3))) {
    return Error{ErrorCode::kDegenerateMotion,
                 "horaud-dornaika: the two smallest eigenvalues of K are both ~0 (" +
                     std::to_string(ev(0)) + ", " + std::to_string(ev(1)) +
                     "): the rotation axes do not determine q_X"};
  }
  const Eigen::Vector4d q = es.eigenvectors().col(0);
  const So3d R_X = So3d::from_quaternion(Eigen::Quaterniond(q(0), q(1), q(2), q(3)).normalized());
  Result<HandEyeSolution> out =
      detail::finish_with_translation("horaud-dornaika", R_X, A, B, options);
  if (out) {
    out->diagnostics["k_eigenvalue_0"] = ev(0);
    out->diagnostics["k_eigenvalue_1"] = ev(1);
    detail::note_skipped(skipped, A.size(), options.degeneracy.min_rotation_angle, &*out);
  }
  return out;
}

}  // namespace axxb::solvers
