// Tests of the SO(3) and SE(3) left/right Jacobians and their inverses: central differences on
// the manifold (support/numdiff.h), long-double series references, inverse * Jacobian = I, and
// the scale-free Taylor-ratio check of STYLE.md.
#include <gtest/gtest.h>
#include <rapidcheck/gtest.h>

#include <cmath>

#include "axxb/lie/se3.h"
#include "support/generators.h"
#include "support/numdiff.h"
#include "support/reference.h"

namespace {

using axxb::kPi;
using axxb::Matrix6d;
using axxb::Vector6d;
using axxb::lie::ad;
using axxb::lie::hat;
using axxb::lie::left_jacobian;
using axxb::lie::left_jacobian_inverse;
using axxb::lie::right_jacobian;
using axxb::lie::right_jacobian_inverse;
using axxb::lie::se3_left_jacobian;
using axxb::lie::se3_left_jacobian_inverse;
using axxb::lie::se3_right_jacobian;
using axxb::lie::se3_right_jacobian_inverse;
using axxb::lie::Se3d;
using axxb::lie::So3d;
using axxb::testing::gen_angle;
using axxb::testing::gen_angle_below_pi;
using axxb::testing::gen_rotation_vector;
using axxb::testing::gen_small_angle;
using axxb::testing::gen_tangent;
using axxb::testing::gen_uniform;
using axxb::testing::gen_unit_vector;
using axxb::testing::gen_vector3;
using axxb::testing::gen_vector6;
using axxb::testing::scaled_max_error;
using Eigen::Matrix3d;
using Eigen::Vector3d;

// Central differences with h = 1e-6: truncation and rounding both ~1e-10 (support/numdiff.h).
constexpr double kNumDiff = 1e-8;
// Analytic identities (inverse * Jacobian = I) hold to rounding.
constexpr double kIdentity = 1e-13;

// Rotation vectors for the Jacobian checks: ordinary and near-pi angles, the small-angle band
// around the series switch (theta^2 = 2e-2), and exactly pi.
rc::Gen<Vector3d> gen_jacobian_point() {
  return rc::gen::weightedOneOf<Vector3d>(
      {{2, gen_rotation_vector(gen_angle())}, {1, gen_rotation_vector(gen_small_angle())}});
}
rc::Gen<Vector6d> gen_jacobian_tangent() {
  return rc::gen::weightedOneOf<Vector6d>(
      {{2, gen_tangent(gen_angle())}, {1, gen_tangent(gen_small_angle())}});
}

RC_GTEST_PROP(So3Jacobian, RightMatchesCentralDifferences, ()) {
  // exp(w + d) = exp(w) exp(J_r(w) d + O(d^2)).
  const Vector3d w = *gen_jacobian_point();
  const Eigen::Matrix3d numeric =
      axxb::testing::so3_right_derivative<3>([](const Vector3d& x) { return So3d::exp(x); }, w);
  RC_LOG() << "w " << w.transpose();
  RC_ASSERT(scaled_max_error(right_jacobian(w), numeric) <= kNumDiff);
}

RC_GTEST_PROP(So3Jacobian, LeftMatchesCentralDifferences, ()) {
  // exp(w + d) = exp(J_l(w) d + O(d^2)) exp(w).
  const Vector3d w = *gen_jacobian_point();
  const Eigen::Matrix3d numeric =
      axxb::testing::so3_left_derivative<3>([](const Vector3d& x) { return So3d::exp(x); }, w);
  RC_ASSERT(scaled_max_error(left_jacobian(w), numeric) <= kNumDiff);
}

RC_GTEST_PROP(So3Jacobian, SmallAnglesMatchCentralDifferences, ()) {
  const Vector3d w = *gen_rotation_vector(gen_small_angle());
  const Eigen::Matrix3d right =
      axxb::testing::so3_right_derivative<3>([](const Vector3d& x) { return So3d::exp(x); }, w);
  const Eigen::Matrix3d left =
      axxb::testing::so3_left_derivative<3>([](const Vector3d& x) { return So3d::exp(x); }, w);
  RC_ASSERT(scaled_max_error(right_jacobian(w), right) <= kNumDiff);
  RC_ASSERT(scaled_max_error(left_jacobian(w), left) <= kNumDiff);
}

RC_GTEST_PROP(So3Jacobian, InverseTimesJacobianIsIdentity, ()) {
  const Vector3d w = *gen_jacobian_point();  // |w| <= pi: J_l is invertible below 2 pi
  RC_ASSERT((left_jacobian_inverse(w) * left_jacobian(w) - Matrix3d::Identity()).norm() <=
            kIdentity);
  RC_ASSERT((right_jacobian_inverse(w) * right_jacobian(w) - Matrix3d::Identity()).norm() <=
            kIdentity);
  // J_l(w) = R J_r(w) and J_l(w) = J_r(w)^T.
  RC_ASSERT((left_jacobian(w) - So3d::exp(w).matrix() * right_jacobian(w)).norm() <= kIdentity);
  RC_ASSERT((left_jacobian(w) - right_jacobian(w).transpose()).norm() <= 1e-15);
}

RC_GTEST_PROP(So3Jacobian, InverseIsTheDerivativeOfLog, ()) {
  // d/dd log(R exp(d)) = J_r^-1(log R), d/dd log(exp(d) R) = J_l^-1(log R). Angles kept 1e-4
  // below pi so the +-h perturbations do not cross the cut locus of log.
  const Vector3d w = *gen_rotation_vector(
      rc::gen::weightedOneOf<double>({{2, gen_uniform(1e-9, kPi - 1e-4)}, {1, gen_small_angle()}}));
  const So3d R = So3d::exp(w);
  const Matrix3d right =
      axxb::testing::so3_input_right_derivative<3>([](const So3d& S) { return S.log(); }, R);
  RC_ASSERT(scaled_max_error(right_jacobian_inverse(w), right) <= 1e-7);
  const Matrix3d left = axxb::testing::central_difference<3, 3>(
      [&](const Vector3d& d) { return Vector3d((So3d::exp(d) * R).log()); },
      Vector3d::Zero().eval());
  RC_ASSERT(scaled_max_error(left_jacobian_inverse(w), left) <= 1e-7);
}

RC_GTEST_PROP(So3Jacobian, LeftMatchesLongDoubleSeries, ()) {
  const Vector3d w = *gen_jacobian_point();
  const axxb::testing::MatrixL<3> ref =
      axxb::testing::phi1_reference<3>(hat(w).cast<long double>().eval());
  RC_ASSERT((left_jacobian(w) - ref.cast<double>()).norm() <= 1e-15);
  const axxb::testing::MatrixL<3> ref_inv = ref.inverse();
  RC_ASSERT((left_jacobian_inverse(w) - ref_inv.cast<double>()).norm() <= 2e-15);
}

// err(s) = |log(exp(w)^-1 exp(w + s u)) - J s u| must fall ~100x when s falls 10x (second
// order). A wrong Jacobian leaves a first-order error, which falls only ~10x.
template <typename Jacobian>
double so3_taylor_ratio(const Vector3d& w, const Vector3d& u, const Jacobian& J) {
  const auto err = [&](double s) {
    return (axxb::testing::right_minus(So3d::exp(w + s * u), So3d::exp(w)) - J * (s * u)).norm();
  };
  return err(1e-3) / err(1e-4);
}

RC_GTEST_PROP(So3Jacobian, TaylorRemainderIsSecondOrder, ()) {
  const Vector3d w = *gen_rotation_vector(gen_uniform(0.05, kPi - 0.05));
  const Vector3d u = *gen_unit_vector();
  // The second-order remainder is (1/2) d^2/ds^2 of the curve; it vanishes for u parallel to w.
  if (std::abs(u.dot(w.normalized())) > 0.99) return;
  const double ratio = so3_taylor_ratio(w, u, right_jacobian(w));
  RC_LOG() << "ratio " << ratio;
  RC_ASSERT(ratio >= 70.0);
  RC_ASSERT(ratio <= 140.0);
}

TEST(So3Jacobian, TaylorCheckRejectsAWrongJacobian) {
  const Vector3d w(0.7, -0.4, 1.3), u = Vector3d(0.3, 0.9, -0.2).normalized();
  EXPECT_GT(so3_taylor_ratio(w, u, right_jacobian(w)), 70.0);
  EXPECT_LT(so3_taylor_ratio(w, u, left_jacobian(w)), 20.0);  // wrong side
}

TEST(So3Jacobian, IdentityAtZeroAndFiniteAtPi) {
  EXPECT_EQ(left_jacobian(Vector3d::Zero().eval()), Matrix3d::Identity());
  EXPECT_EQ(left_jacobian_inverse(Vector3d::Zero().eval()), Matrix3d::Identity());
  // d = 1/pi^2 at theta = pi (docs/math.md 1): J_l^-1(pi n) = I - W/2 + W^2 / pi^2.
  const Vector3d n = Vector3d(1, 2, -2).normalized();
  const Matrix3d W = hat(Vector3d(kPi * n));
  const Matrix3d expected = Matrix3d::Identity() - 0.5 * W + W * W / (kPi * kPi);
  EXPECT_LE((left_jacobian_inverse(Vector3d(kPi * n)) - expected).norm(), 1e-15);
}

TEST(So3Jacobian, BothBranchesAccurateAtTheSeriesSwitch) {
  // Just below theta^2 = kSeriesThetaSq the series is used, just above the closed form: both
  // must match the long-double reference (the worst case of each branch is at the switch).
  const double s = std::sqrt(axxb::lie::detail::kSeriesThetaSq);
  const Vector3d n = Vector3d(0.6, -0.64, 0.48);
  for (double f : {1 - 1e-12, 1 + 1e-12}) {
    const Vector3d w = (s * f) * n;
    const axxb::testing::MatrixL<3> ref =
        axxb::testing::phi1_reference<3>(hat(w).cast<long double>().eval());
    const axxb::testing::MatrixL<3> ref_inv = ref.inverse();
    EXPECT_LE((left_jacobian(w) - ref.cast<double>()).norm(), 1e-15) << f;
    EXPECT_LE((left_jacobian_inverse(w) - ref_inv.cast<double>()).norm(), 1e-15) << f;
  }
}

RC_GTEST_PROP(Se3Jacobian, RightMatchesCentralDifferences, ()) {
  const Vector6d xi = *gen_jacobian_tangent();
  const Matrix6d numeric =
      axxb::testing::se3_right_derivative<6>([](const Vector6d& x) { return Se3d::exp(x); }, xi);
  RC_LOG() << "xi " << xi.transpose();
  RC_ASSERT(scaled_max_error(se3_right_jacobian(xi), numeric) <= kNumDiff);
}

RC_GTEST_PROP(Se3Jacobian, LeftMatchesCentralDifferences, ()) {
  const Vector6d xi = *gen_jacobian_tangent();
  const Matrix6d numeric =
      axxb::testing::se3_left_derivative<6>([](const Vector6d& x) { return Se3d::exp(x); }, xi);
  RC_ASSERT(scaled_max_error(se3_left_jacobian(xi), numeric) <= kNumDiff);
}

RC_GTEST_PROP(Se3Jacobian, SmallAnglesMatchCentralDifferences, ()) {
  const Vector6d xi = *gen_tangent(gen_small_angle());
  const Matrix6d right =
      axxb::testing::se3_right_derivative<6>([](const Vector6d& x) { return Se3d::exp(x); }, xi);
  const Matrix6d left =
      axxb::testing::se3_left_derivative<6>([](const Vector6d& x) { return Se3d::exp(x); }, xi);
  RC_ASSERT(scaled_max_error(se3_right_jacobian(xi), right) <= kNumDiff);
  RC_ASSERT(scaled_max_error(se3_left_jacobian(xi), left) <= kNumDiff);
}

RC_GTEST_PROP(Se3Jacobian, InverseTimesJacobianIsIdentity, ()) {
  const Vector6d xi = *gen_jacobian_tangent();
  RC_ASSERT((se3_left_jacobian_inverse(xi) * se3_left_jacobian(xi) - Matrix6d::Identity()).norm() <=
            kIdentity);
  RC_ASSERT(
      (se3_right_jacobian_inverse(xi) * se3_right_jacobian(xi) - Matrix6d::Identity()).norm() <=
      kIdentity);
  // J_l(xi) = Ad(exp(xi)) J_r(xi).
  RC_ASSERT(
      (se3_left_jacobian(xi) - axxb::lie::adjoint(Se3d::exp(xi)) * se3_right_jacobian(xi)).norm() <=
      kIdentity);
}

RC_GTEST_PROP(Se3Jacobian, InverseIsTheDerivativeOfLog, ()) {
  const Vector6d xi = *gen_tangent(
      rc::gen::weightedOneOf<double>({{2, gen_uniform(1e-9, kPi - 1e-4)}, {1, gen_small_angle()}}));
  const Se3d H = Se3d::exp(xi);
  const Matrix6d right =
      axxb::testing::se3_input_right_derivative<6>([](const Se3d& G) { return G.log(); }, H);
  RC_ASSERT(scaled_max_error(se3_right_jacobian_inverse(xi), right) <= 1e-7);
}

RC_GTEST_PROP(Se3Jacobian, LeftMatchesLongDoubleSeries, ()) {
  // J_l(xi) = sum_k ad(xi)^k / (k+1)! in the (omega, v) order.
  const Vector6d xi = *gen_jacobian_tangent();
  const axxb::testing::MatrixL<6> ref =
      axxb::testing::phi1_reference<6>(ad(xi).cast<long double>().eval());
  // |v| <= 2 sqrt(3), so |J_l| ~ 5: a 3e-14 bound is ~30 eps |J_l|.
  RC_ASSERT((se3_left_jacobian(xi) - ref.cast<double>()).norm() <= 3e-14);
  const axxb::testing::MatrixL<6> ref_inv = ref.inverse();
  RC_ASSERT((se3_left_jacobian_inverse(xi) - ref_inv.cast<double>()).norm() <= 3e-14);
}

template <typename Jacobian>
double se3_taylor_ratio(const Vector6d& xi, const Vector6d& u, const Jacobian& J) {
  const auto err = [&](double s) {
    return (axxb::testing::right_minus(Se3d::exp(xi + s * u), Se3d::exp(xi)) - J * (s * u)).norm();
  };
  return err(1e-3) / err(1e-4);
}

RC_GTEST_PROP(Se3Jacobian, TaylorRemainderIsSecondOrder, ()) {
  const Vector6d xi = *gen_tangent(gen_uniform(0.05, kPi - 0.05));
  Vector6d u = *gen_vector6(1.0);
  if (u.norm() < 0.1) return;
  u.normalize();
  // Skip directions nearly parallel to xi, where the second-order remainder vanishes.
  if (std::abs(u.dot(xi.normalized())) > 0.99) return;
  const double ratio = se3_taylor_ratio(xi, u, se3_right_jacobian(xi));
  RC_LOG() << "ratio " << ratio;
  RC_ASSERT(ratio >= 70.0);
  RC_ASSERT(ratio <= 140.0);
}

TEST(Se3Jacobian, TaylorCheckRejectsAWrongJacobian) {
  const Vector6d xi = (Vector6d() << 0.7, -0.4, 1.3, 0.5, 0.2, -1.0).finished();
  const Vector6d u = (Vector6d() << 0.1, 0.3, -0.2, 0.6, -0.4, 0.5).finished().normalized();
  EXPECT_GT(se3_taylor_ratio(xi, u, se3_right_jacobian(xi)), 70.0);
  EXPECT_LT(se3_taylor_ratio(xi, u, se3_left_jacobian(xi)), 20.0);
}

TEST(Se3Jacobian, BlockStructureAndZero) {
  EXPECT_EQ(se3_left_jacobian(Vector6d::Zero().eval()), Matrix6d::Identity());
  const Vector6d xi = (Vector6d() << 0.3, -0.2, 0.9, 1.0, 2.0, -0.5).finished();
  const Matrix6d J = se3_left_jacobian(xi);
  // [J 0; Q J] in the (omega, v) order.
  EXPECT_EQ(Matrix3d(J.topRightCorner<3, 3>()), Matrix3d::Zero());
  EXPECT_EQ(Matrix3d(J.topLeftCorner<3, 3>()), left_jacobian(Vector3d(xi.head<3>())));
  EXPECT_EQ(Matrix3d(J.bottomRightCorner<3, 3>()), left_jacobian(Vector3d(xi.head<3>())));
  // Pure translation: J = I exactly off the Q block, Q = hat(v)/2.
  Vector6d tr = Vector6d::Zero();
  tr.tail<3>() = Vector3d(1, -2, 3);
  const Matrix6d Jt = se3_left_jacobian(tr);
  EXPECT_LE((Matrix3d(Jt.bottomLeftCorner<3, 3>()) - 0.5 * hat(Vector3d(1, -2, 3))).norm(), 1e-16);
}

TEST(Se3Jacobian, BothBranchesAccurateAtTheSeriesSwitch) {
  const double s = std::sqrt(axxb::lie::detail::kSeriesThetaSq);
  const Vector3d n(0.6, -0.64, 0.48), v(0.7, 1.5, -2.0);
  for (double f : {1 - 1e-12, 1 + 1e-12}) {
    Vector6d xi;
    xi << (s * f) * n, v;
    const axxb::testing::MatrixL<6> ref =
        axxb::testing::phi1_reference<6>(ad(xi).cast<long double>().eval());
    const axxb::testing::MatrixL<6> ref_inv = ref.inverse();
    // Above the switch the closed-form c2 = (th^2 + 2 cos th - 2)/(2 th^4) cancels: its error
    // ~ eps/th^4 enters Q times |W|^2 |V|, about 5 eps |v| / th^2 = 1.4e-13 for |v| = 2.6
    // (measured 2.4e-14; docs/numerics.md).
    EXPECT_LE((se3_left_jacobian(xi) - ref.cast<double>()).norm(), 1e-13) << f;
    EXPECT_LE((se3_left_jacobian_inverse(xi) - ref_inv.cast<double>()).norm(), 1e-13) << f;
  }
}

}  // namespace
