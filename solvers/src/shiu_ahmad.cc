// Shiu and Ahmad 1989, "Calibration of wrist-mounted robotic sensors by solving homogeneous
// transform equations of the form AX = XB" (docs/math.md 13 (a); Ma and Chirikjian's review,
// Section 3.1, Eqs. 5-9).
//
// Each pair confines R_X to a one-parameter family (Eq. 5):
//   R_X = Rot(n_A, beta) R_p = K0 + cos(beta) Kc + sin(beta) Ks,
// with R_p the rotation about n_B x n_A by atan2(|n_B x n_A|, n_B . n_A) that takes n_B to n_A,
// K0 = n_A n_A^T R_p, Kc = (I - n_A n_A^T) R_p, Ks = hat(n_A) R_p. Equating the instances of
// pairs r and i gives 9 linear equations in Y = (cos b_r, sin b_r, cos b_i, sin b_i) (Eq. 8:
// the paper's C Y = D, C 9x4). With exactly two motions this is the paper's system.
//
// More motions (the review notes the method "is specifically designed" for two). Pairing every
// motion against one reference makes the reference's axis noise an error of the answer, so we
// treat all motions alike: R_X is the common point of the n families, in the same linear least
// squares as Eq. 8 but with R_bar = vec(R_X) as an unknown beside each (cos b_i, sin b_i),
//   min sum_i w_i |K0_i + cos b_i Kc_i + sin b_i Ks_i - R_bar|_F^2   (unit-norm of (c, s) relaxed,
// as the paper relaxes it). The columns vec Kc_i, vec Ks_i and vec K0_i are mutually orthogonal
// and |Kc_i| = |Ks_i| = sqrt(2), so (c_i, s_i) = (1/2) [Kc_i Ks_i]^T R_bar is eliminated exactly
// and leaves the 9x9 normal equations
//   sum_i w_i (I - Pi_i) R_bar = sum_i w_i vec K0_i,   Pi_i = (1/2)(vec Kc vec Kc^T + vec Ks vec
//   Ks^T)
// (O(n), no reference motion). For two motions with w_1 = w_2 the minimizing (c, s) are those of
// the paper's Eq. 8 (the cost is w_1 w_2 / (w_1 + w_2) |M_1 - M_2|^2). Exact data satisfy every
// equation at R_bar = R_X, so the result is exact for any weights. R_X = SO(3) projection of R_bar.
// Weights w_i = |P_A,i|^2 = 2 (1 - cos theta_i): a rotation perturbed by delta has its axis
// perturbed by about |delta| / (2 sin(theta/2)), so this is the inverse variance of the axis
// (axxb's choice; the paper has no weights). Without them the noisy axes of small motions
// dominate: at N = 100 the unweighted reference form was 1.8-2.1x Park-Martin's rotation error.
// t_X from Eq. 9 (stacked least squares).
#include <Eigen/Eigenvalues>
#include <cmath>
#include <sstream>

#include "common.h"

namespace axxb::solvers {

using lie::Se3d;
using lie::So3d;

namespace {

// The rotation about u x v taking unit u to unit v. For v = -u exactly any half-turn about an
// axis perpendicular to u does (docs/math.md 4, Eq. 59 remark).
So3d rotation_taking(const Eigen::Vector3d& u, const Eigen::Vector3d& v) {
  const Eigen::Vector3d c = u.cross(v);
  const double s = c.norm();
  const double angle = std::atan2(s, u.dot(v));
  if (s > 0) return So3d::exp(angle * c / s);
  if (u.dot(v) > 0) return So3d();
  Eigen::Vector3d perp = u.unitOrthogonal();
  return So3d::exp(kPi * perp);
}

struct Family {
  Eigen::Matrix3d K0, Kc, Ks;
  Eigen::Vector3d n;
};

Family family(const Eigen::Vector3d& na, const Eigen::Vector3d& nb) {
  const Eigen::Matrix3d Rp = rotation_taking(nb, na).matrix();
  const Eigen::Matrix3d nn = na * na.transpose();
  return {nn * Rp, (Eigen::Matrix3d::Identity() - nn) * Rp, lie::hat<double>(na) * Rp, na};
}

Eigen::Matrix<double, 9, 2> columns(const Family& f) {
  Eigen::Matrix<double, 9, 2> C;
  C.col(0) = Eigen::Map<const Eigen::Matrix<double, 9, 1>>(f.Kc.data());
  C.col(1) = Eigen::Map<const Eigen::Matrix<double, 9, 1>>(f.Ks.data());
  return C;
}

}  // namespace

Result<HandEyeSolution> detail::shiu_ahmad_body(const std::vector<Se3d>& A,
                                                const std::vector<Se3d>& B,
                                                const SolveOptions& options) {
  using Vec9 = Eigen::Matrix<double, 9, 1>;
  using Mat9 = Eigen::Matrix<double, 9, 9>;
  Mat9 N = Mat9::Zero();
  Vec9 rhs = Vec9::Zero();
  double total_weight = 0;
  int used = 0, skipped = 0;
  for (std::size_t i = 0; i < A.size(); ++i) {
    const detail::AxisAngle a = detail::axis_angle(A[i].so3());
    const detail::AxisAngle b = detail::axis_angle(B[i].so3());
    if (a.angle < options.degeneracy.min_rotation_angle) {
      ++skipped;
      continue;
    }
    const Family f = family(a.axis, b.axis);
    const double w = 2 * (1 - std::cos(a.angle));
    const Eigen::Matrix<double, 9, 2> C = columns(f);
    N.noalias() -= (0.5 * w) * (C * C.transpose());
    rhs.noalias() += w * Eigen::Map<const Vec9>(f.K0.data());
    total_weight += w;
    ++used;
  }
  if (used < 2) {
    return Error{ErrorCode::kDegenerateMotion,
                 "shiu-ahmad: fewer than 2 motions rotate by at least min_rotation_angle; the "
                 "rotation of X about the remaining axis is unobservable"};
  }
  N.diagonal().array() += total_weight;
  Eigen::SelfAdjointEigenSolver<Mat9> es(N);
  const Vec9 ev = es.eigenvalues();
  if (!(ev(0) > 1e-12 * ev(8))) {
    std::ostringstream msg;
    msg << "shiu-ahmad: the joint system of Eq. 8 is rank deficient (eigenvalues " << ev(0) << ", "
        << ev(8) << "): beta is not determined (parallel axes)";
    return Error{ErrorCode::kDegenerateMotion, msg.str()};
  }
  const Vec9 r_bar = es.eigenvectors() * (es.eigenvectors().transpose() * rhs).cwiseQuotient(ev);
  const Eigen::Matrix3d R_bar = Eigen::Map<const Eigen::Matrix3d>(r_bar.data());
  Result<HandEyeSolution> out =
      detail::finish_with_translation("shiu-ahmad", So3d::project(R_bar), A, B, options);
  if (out) {
    out->diagnostics["beta_condition"] = ev(8) / ev(0);
    out->notes.push_back(used == 2 ? "two motions: the least squares of the paper's 9x4 system "
                                     "C Y = D (Eq. 8)"
                                   : "n > 2 motions: joint least squares of Eq. 8 with a common "
                                     "R_X (no reference motion), weights 2 (1 - cos theta)");
    detail::note_skipped(skipped, A.size(), options.degeneracy.min_rotation_angle, &*out);
  }
  return out;
}

}  // namespace axxb::solvers
