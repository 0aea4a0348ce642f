// Daniilidis 1999, "Hand-eye calibration using dual quaternions" (docs/math.md 13 (f); Ma and
// Chirikjian's review, Section 3.4, Eqs. 21-28).
//
// A X = X B is a = q_X b conj(q_X) for unit dual quaternions (Eq. 21), i.e. a q = q b for the
// real parts and a q' + a' q = q b' + q' b for the dual parts. Both need the scalar parts to
// agree (a_0 = b_0 = cos(theta/2), a'_0 = b'_0 = -(d/2) sin(theta/2)), and then the vector
// parts give 6 linear equations S_i (q; q') = 0 (Eq. 26, q in (w, x, y, z) order):
//   S_i = [a - b, hat(a + b), 0, 0; a' - b', hat(a' + b'), a - b, hat(a + b)].
// Sign alignment: q and -q are the same rotation, but Eq. 26 holds only if a and b carry the
// same sign. We take w >= 0 for both (lie::So3::quaternion), which makes a_0 = b_0 for any
// angle below pi; OpenCV 4.6 mixes signs and breaks for relative rotations beyond ~120 deg.
// Within 1e-3 of w = 0 (angles within ~0.1 deg of pi) rounding can flip one sign, so there the
// sign of b is chosen so that the dual scalar parts a'_0 and b'_0 (the pitch, also invariant)
// agree when the pitch is measurable.
// Solution (Eqs. 27-28): T stacks the S_i; its last two right singular vectors v7, v8 span the
// null space; x = l1 v7 + l2 v8 with q^T q' = 0 (a quadratic in l1/l2, two roots) and
// q^T q = 1. As in the paper, the root giving the larger |q|^2 is kept, both taken at |l| = 1.
#include <Eigen/SVD>
#include <cmath>
#include <sstream>

#include "common.h"

namespace axxb::solvers {

using lie::Se3d;
using lie::So3d;

namespace {

struct DualParts {
  Eigen::Quaterniond real, dual;
};

DualParts dual_quaternion(const Se3d& H) {
  const Eigen::Quaterniond q = H.so3().quaternion();  // w >= 0
  const Eigen::Vector3d& t = H.translation();
  Eigen::Quaterniond d = Eigen::Quaterniond(0, t.x(), t.y(), t.z()) * q;
  d.coeffs() *= 0.5;
  return {q, d};
}

void negate(DualParts* p) {
  p->real.coeffs() = -p->real.coeffs();
  p->dual.coeffs() = -p->dual.coeffs();
}

// Real roots (up to scale) of a l1^2 + b l1 l2 + c l2^2 = 0, as (l1, l2) pairs.
int quadratic_roots(double a, double b, double c, Eigen::Vector2d roots[2]) {
  const double scale = std::max({std::abs(a), std::abs(b), std::abs(c)});
  if (scale == 0) return 0;
  if (std::max(std::abs(a), std::abs(c)) <= 1e-14 * scale) {
    roots[0] = Eigen::Vector2d(1, 0);
    roots[1] = Eigen::Vector2d(0, 1);
    return 2;
  }
  const bool in_l1 = std::abs(a) >= std::abs(c);  // solve for the ratio with the larger leader
  const double lead = in_l1 ? a : c, trail = in_l1 ? c : a;
  const double disc = std::max(0.0, b * b - 4 * lead * trail);  // < 0 only through noise
  const double q = -0.5 * (b + std::copysign(std::sqrt(disc), b));
  const double r1 = q / lead;
  const double r2 = q != 0 ? trail / q : r1;
  roots[0] = in_l1 ? Eigen::Vector2d(r1, 1) : Eigen::Vector2d(1, r1);
  roots[1] = in_l1 ? Eigen::Vector2d(r2, 1) : Eigen::Vector2d(1, r2);
  return 2;
}

}  // namespace

Result<HandEyeSolution> detail::daniilidis_body(
    const std::vector<Se3d>& A, const std::vector<Se3d>& B,
    const SolveOptions& /*options: only the preamble reads them*/) {
  const std::size_t n = A.size();
  Eigen::MatrixXd T(6 * n, 8);
  int realigned = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const DualParts a = dual_quaternion(A[i]);
    DualParts b = dual_quaternion(B[i]);
    constexpr double kNearPi = 1e-3;
    const double pitch_scale = 1e-9 * (A[i].translation().norm() + B[i].translation().norm());
    if ((a.real.w() < kNearPi || b.real.w() < kNearPi) && std::abs(a.dual.w()) > pitch_scale &&
        a.dual.w() * b.dual.w() < 0) {
      negate(&b);
      ++realigned;
    }
    const Eigen::Vector3d av = a.real.vec(), bv = b.real.vec();
    const Eigen::Vector3d ad = a.dual.vec(), bd = b.dual.vec();
    Eigen::Matrix<double, 6, 8> S = Eigen::Matrix<double, 6, 8>::Zero();
    S.block<3, 1>(0, 0) = av - bv;
    S.block<3, 3>(0, 1) = lie::hat<double>(av + bv);
    S.block<3, 1>(3, 0) = ad - bd;
    S.block<3, 3>(3, 1) = lie::hat<double>(ad + bd);
    S.block<3, 1>(3, 4) = av - bv;
    S.block<3, 3>(3, 5) = lie::hat<double>(av + bv);
    T.block<6, 8>(6 * i, 0) = S;
  }
  Eigen::JacobiSVD<Eigen::MatrixXd> svd(T, Eigen::ComputeFullV);
  const Eigen::VectorXd sv = svd.singularValues();
  if (!(sv(5) > 1e-10 * sv(0))) {
    std::ostringstream msg;
    msg << "daniilidis: T has a null space of dimension > 2 (singular values 6 and 1: " << sv(5)
        << ", " << sv(0) << "): X is not determined by these motions";
    return Error{ErrorCode::kDegenerateMotion, msg.str()};
  }
  const Eigen::Matrix<double, 8, 1> v7 = svd.matrixV().col(6), v8 = svd.matrixV().col(7);
  const Eigen::Vector4d u1 = v7.head<4>(), w1 = v7.tail<4>();
  const Eigen::Vector4d u2 = v8.head<4>(), w2 = v8.tail<4>();
  Eigen::Vector2d roots[2];
  const int nroots = quadratic_roots(u1.dot(w1), u1.dot(w2) + u2.dot(w1), u2.dot(w2), roots);
  if (nroots == 0) {
    return Error{ErrorCode::kDegenerateMotion,
                 "daniilidis: the null space of T carries no rotation (q = 0)"};
  }
  double best_norm = -1;
  Eigen::Vector2d lambda = roots[0];
  for (int k = 0; k < nroots; ++k) {
    // Compare the roots at the same scale, |l| = 1 (v7, v8 are orthonormal, so |x| = |l|): the
    // true solution has |q|^2 / |x|^2 = 1 / (1 + |t_X|^2 / 4), the spurious root a small one.
    // quadratic_roots returns (r, 1) or (1, r), and comparing those unnormalized picked the
    // spurious root (rotation error ~pi) in 5 of 200 noisy trials of bench/solvers_vs_opencv.
    const Eigen::Vector2d l = roots[k].normalized();
    const double norm2 = (l(0) * u1 + l(1) * u2).squaredNorm();
    if (norm2 > best_norm) {
      best_norm = norm2;
      lambda = l;
    }
  }
  if (!(best_norm > 0)) {
    return Error{ErrorCode::kDegenerateMotion,
                 "daniilidis: both roots of the quadratic give q = 0"};
  }
  lambda /= std::sqrt(best_norm);
  const Eigen::Matrix<double, 8, 1> x = lambda(0) * v7 + lambda(1) * v8;
  const Eigen::Quaterniond q(x(0), x(1), x(2), x(3)), qd(x(4), x(5), x(6), x(7));
  const Eigen::Quaterniond qn = q.normalized();
  const Eigen::Vector3d t = 2 * (qd * qn.conjugate()).vec();
  HandEyeSolution out;
  out.X = Se3d(So3d::from_quaternion(qn), t);
  out.method = "daniilidis";
  detail::add_residual_diagnostics(A, B, &out);
  out.diagnostics["singular_value_6"] = sv(5);
  out.diagnostics["singular_value_7"] = sv(6);
  out.diagnostics["constraint_q_dot_qprime"] = q.coeffs().dot(qd.coeffs());
  if (realigned > 0) {
    out.notes.push_back(std::to_string(realigned) +
                        " pair(s) near 180 deg had their eye quaternion sign set from the pitch");
  }
  return out;
}

}  // namespace axxb::solvers
