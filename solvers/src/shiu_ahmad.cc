// Shiu and Ahmad 1989, "Calibration of wrist-mounted robotic sensors by solving homogeneous
// transform equations of the form AX = XB" (review 3.1, Eqs. 5-9).
//
// Each pair confines R_X to a one-parameter family (Eq. 5):
//   R_X = Rot(n_A, beta) R_p = K0 + cos(beta) Kc + sin(beta) Ks,
// with R_p the rotation about n_B x n_A by atan2(|n_B x n_A|, n_B . n_A) that takes n_B to n_A,
// K0 = n_A n_A^T R_p, Kc = (I - n_A n_A^T) R_p, Ks = hat(n_A) R_p. Equating the instances of
// pairs r and i gives 9 linear equations in Y = (cos b_r, sin b_r, cos b_i, sin b_i) (Eq. 8:
// the paper's C Y = D, C 9x4). With exactly two motions this is the paper's system.
//
// More motions (the review notes the method "is specifically designed" for two): we do not
// pick two motions. We take as reference r the motion with the largest sin(theta) (its axis is
// best conditioned) and solve all n-1 systems "r versus i" jointly in least squares. The
// unknowns (cos b_i, sin b_i) of each i enter only their own 9 equations, and
// [vec Kc_i, vec Ks_i] has orthogonal columns of norm sqrt(2), so they are eliminated exactly
// (projector (1/2) C_i C_i^T), leaving 2x2 normal equations for (cos b_r, sin b_r): O(n).
// R_X is then the SO(3) projection of the mean of the n rotations Rot(n_A,i, b_i) R_p,i with
// b_i = atan2(sin, cos), so every motion contributes. t_X from Eq. 9 (stacked least squares).
#include <Eigen/Eigenvalues>
#include <cmath>
#include <sstream>

#include "common.h"

namespace axxb::solvers {

using lie::Se3d;
using lie::So3d;

namespace {

// The rotation about u x v taking unit u to unit v. For v = -u exactly any half-turn about an
// axis perpendicular to u does (MATH.md 4, Eq. 59 remark).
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

Result<HandEyeSolution> shiu_ahmad(const std::vector<Se3d>& A, const std::vector<Se3d>& B,
                                   const SolveOptions& options) {
  detail::require_same_size(A, B, "shiu-ahmad");
  Result<MotionCheck> check = check_motions(A, B, options);
  if (!check) return Error{check.error().code, "shiu-ahmad: " + check.error().message};
  std::vector<Family> fam;
  std::vector<std::size_t> index;  // fam[k] comes from motion index[k]
  fam.reserve(A.size());
  index.reserve(A.size());
  int skipped = 0;
  std::size_t ref = 0;
  double best = -1;
  for (std::size_t i = 0; i < A.size(); ++i) {
    const detail::AxisAngle a = detail::axis_angle(A[i].so3());
    const detail::AxisAngle b = detail::axis_angle(B[i].so3());
    if (a.angle < options.min_rotation_angle) {
      ++skipped;
      continue;
    }
    if (std::sin(a.angle) > best) {
      best = std::sin(a.angle);
      ref = fam.size();
    }
    fam.push_back(family(a.axis, b.axis));
    index.push_back(i);
  }
  if (fam.size() < 2) {
    return Error{ErrorCode::kDegenerateMotion,
                 "shiu-ahmad: fewer than 2 motions rotate by at least min_rotation_angle; the "
                 "rotation of X about the remaining axis is unobservable"};
  }
  // sum_i |C_r y_r - C_i y_i - D_i|^2 with D_i = vec(K0_i - K0_r); eliminating y_i leaves
  // (I - Pi_i)(C_r y_r - D_i), Pi_i = (1/2) C_i C_i^T.
  const Eigen::Matrix<double, 9, 2> Cr = columns(fam[ref]);
  Eigen::Matrix2d N = Eigen::Matrix2d::Zero();
  Eigen::Vector2d rhs = Eigen::Vector2d::Zero();
  for (std::size_t i = 0; i < fam.size(); ++i) {
    if (i == ref) continue;
    const Eigen::Matrix<double, 9, 2> Ci = columns(fam[i]);
    const Eigen::Matrix3d Dm = fam[i].K0 - fam[ref].K0;
    const Eigen::Matrix<double, 9, 1> D = Eigen::Map<const Eigen::Matrix<double, 9, 1>>(Dm.data());
    const Eigen::Matrix<double, 9, 2> Pc = Cr - 0.5 * Ci * (Ci.transpose() * Cr);
    const Eigen::Matrix<double, 9, 1> Pd = D - 0.5 * Ci * (Ci.transpose() * D);
    N.noalias() += Pc.transpose() * Pc;
    rhs.noalias() += Pc.transpose() * Pd;
  }
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> es(N);
  const Eigen::Vector2d ev = es.eigenvalues();
  if (!(ev(0) > 1e-12 * ev(1))) {
    std::ostringstream msg;
    msg << "shiu-ahmad: the system C Y = D of Eq. 8 is rank deficient (eigenvalues " << ev(0)
        << ", " << ev(1) << "): beta is not determined (parallel axes)";
    return Error{ErrorCode::kDegenerateMotion, msg.str()};
  }
  const Eigen::Vector2d yr =
      es.eigenvectors() * (es.eigenvectors().transpose() * rhs).cwiseQuotient(ev);
  const Eigen::Matrix3d Rr = fam[ref].K0 + yr(0) * fam[ref].Kc + yr(1) * fam[ref].Ks;
  const Eigen::Matrix<double, 9, 1> vr = Eigen::Map<const Eigen::Matrix<double, 9, 1>>(Rr.data());
  Eigen::Matrix3d sum = Eigen::Matrix3d::Zero();
  for (std::size_t i = 0; i < fam.size(); ++i) {
    Eigen::Vector2d y;
    if (i == ref) {
      y = yr;
    } else {
      const Eigen::Matrix3d K0 = fam[i].K0;
      const Eigen::Matrix<double, 9, 1> v0 =
          Eigen::Map<const Eigen::Matrix<double, 9, 1>>(K0.data());
      y = 0.5 * columns(fam[i]).transpose() * (vr - v0);
    }
    const double beta = std::atan2(y(1), y(0));
    sum += fam[i].K0 + std::cos(beta) * fam[i].Kc + std::sin(beta) * fam[i].Ks;
  }
  Result<HandEyeSolution> out =
      detail::finish_with_translation("shiu-ahmad", So3d::project(sum), A, B, options);
  if (out) {
    out->diagnostics["beta_condition"] = ev(1) / ev(0);
    out->diagnostics["reference_motion"] = static_cast<double>(index[ref]);
    out->notes.push_back(fam.size() == 2
                             ? "two motions: the paper's 9x4 system C Y = D (Eq. 8)"
                             : "n > 2 motions: least squares over all n-1 systems against the "
                               "reference motion (largest sin(theta)), R_X from the mean of the "
                               "per-motion solutions");
    detail::note_skipped(skipped, A.size(), options.min_rotation_angle, &*out);
  }
  return out;
}

}  // namespace axxb::solvers
