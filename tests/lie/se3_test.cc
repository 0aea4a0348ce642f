// Tests of axxb/lie/se3.h: hat6/vee6, exp/log, Ad and ad, group operations, interpolation.
#include "axxb/lie/se3.h"

#include <gtest/gtest.h>
#include <rapidcheck/gtest.h>

#include <cmath>
#include <unsupported/Eigen/MatrixFunctions>

#include "support/generators.h"
#include "support/reference.h"

namespace {

using axxb::kPi;
using axxb::Matrix6d;
using axxb::Vector6d;
using axxb::lie::ad;
using axxb::lie::adjoint;
using axxb::lie::hat6;
using axxb::lie::Se3d;
using axxb::lie::So3d;
using axxb::lie::vee6;
using axxb::testing::gen_angle;
using axxb::testing::gen_angle_below_pi;
using axxb::testing::gen_pose;
using axxb::testing::gen_tangent;
using axxb::testing::gen_uniform;
using axxb::testing::gen_vector3;
using axxb::testing::gen_vector6;
using Eigen::Matrix3d;
using Eigen::Matrix4d;
using Eigen::Vector3d;

// |t| <= 2 sqrt(3) in the generators, so products of poses carry ~10 eps per unit of |t|.
constexpr double kRoundTrip = 1e-13;

RC_GTEST_PROP(Se3Property, Hat6Vee6RoundTrip, ()) {
  const Vector6d xi = *gen_vector6(5.0);
  const Matrix4d X = hat6(xi);
  RC_ASSERT(vee6(X) == xi);
  RC_ASSERT(X.row(3).norm() == 0.0);
  // hat6(xi) acts on homogeneous points as omega x p + v (no action on directions' w = 0).
  const Vector3d p = *gen_vector3(2.0);
  const Eigen::Vector4d ph(p.x(), p.y(), p.z(), 1.0);
  RC_ASSERT(((X * ph).head<3>() - (xi.head<3>().cross(p) + xi.tail<3>())).norm() <= 1e-13);
}

RC_GTEST_PROP(Se3Property, LogOfExpIsIdentityBelowPi, ()) {
  const Vector6d xi = *gen_tangent();
  const Vector6d back = Se3d::exp(xi).log();
  RC_LOG() << "xi " << xi.transpose() << " back " << back.transpose();
  // Near pi, J_l^-1 amplifies the rounding of t by up to |J_l^-1| ~ pi/2 (|v| up to 3.5).
  RC_ASSERT((back - xi).norm() <= 2e-14);
}

RC_GTEST_PROP(Se3Property, ExpOfLogIsIdentity, ()) {
  const Se3d H = *gen_pose();  // rotation angles up to and including pi
  const Vector6d xi = H.log();
  RC_ASSERT(xi.head<3>().norm() <= kPi * (1 + 1e-15));
  RC_ASSERT((Se3d::exp(xi).matrix() - H.matrix()).norm() <= kRoundTrip);
}

RC_GTEST_PROP(Se3Property, ExpMatchesEigenMatrixExponential, ()) {
  const Vector6d xi = *gen_tangent(gen_angle());
  const Matrix4d expected = hat6(xi).exp();
  RC_ASSERT((Se3d::exp(xi).matrix() - expected).norm() <= kRoundTrip);
}

RC_GTEST_PROP(Se3Property, ExpMatchesLongDoubleReference, ()) {
  const Vector6d xi = *gen_tangent(gen_angle());
  const axxb::testing::MatrixL<4> ref =
      axxb::testing::expm_reference<4>(hat6(xi).cast<long double>().eval());
  RC_ASSERT((Se3d::exp(xi).matrix() - ref.cast<double>()).norm() <= 1e-14);
}

RC_GTEST_PROP(Se3Property, GroupAxiomsAndAction, ()) {
  const Se3d H1 = *gen_pose(), H2 = *gen_pose(), H3 = *gen_pose();
  const Vector3d p = *gen_vector3(3.0);
  RC_ASSERT(((H1 * H1.inverse()).matrix() - Matrix4d::Identity()).norm() <= kRoundTrip);
  RC_ASSERT(((H1.inverse() * H1).matrix() - Matrix4d::Identity()).norm() <= kRoundTrip);
  RC_ASSERT((((H1 * H2) * H3).matrix() - (H1 * (H2 * H3)).matrix()).norm() <= kRoundTrip);
  RC_ASSERT(((H1 * H2).matrix() - H1.matrix() * H2.matrix()).norm() <= kRoundTrip);
  RC_ASSERT(((H1 * H2) * p - H1 * (H2 * p)).norm() <= kRoundTrip);
  RC_ASSERT((H1.inverse().matrix() - H1.matrix().inverse()).norm() <= kRoundTrip);
}

RC_GTEST_PROP(Se3Property, AdjointIsConjugation, ()) {
  // Ad(H) xi = vee6(H hat6(xi) H^-1) (docs/math.md 1; Ma and Chirikjian's review, Eq. 53
  // corrected).
  const Se3d H = *gen_pose();
  const Vector6d xi = *gen_vector6(2.0);
  const Vector6d expected = vee6<double>(H.matrix() * hat6(xi) * H.inverse().matrix());
  RC_ASSERT((adjoint(H) * xi - expected).norm() <= kRoundTrip);
}

RC_GTEST_PROP(Se3Property, AdjointIsAHomomorphism, ()) {
  const Se3d H1 = *gen_pose(), H2 = *gen_pose();
  RC_ASSERT((adjoint(H1 * H2) - adjoint(H1) * adjoint(H2)).norm() <= kRoundTrip);
  RC_ASSERT((adjoint(Se3d()) - Matrix6d::Identity()).norm() == 0.0);
}

RC_GTEST_PROP(Se3Property, AdjointOfInverseIsInverseOfAdjoint, ()) {
  const Se3d H = *gen_pose();
  RC_ASSERT((adjoint(H.inverse()) - adjoint(H).inverse()).norm() <= kRoundTrip);
  RC_ASSERT((adjoint(H.inverse()) * adjoint(H) - Matrix6d::Identity()).norm() <= kRoundTrip);
}

RC_GTEST_PROP(Se3Property, AdjointOfExpIsExpOfSmallAd, ()) {
  // Ad(exp x) = expm(ad x) (docs/math.md 1), against Eigen's 6x6 MatrixExponential.
  const Vector6d x = *gen_tangent(gen_angle());
  const Matrix6d expected = ad(x).exp();
  RC_ASSERT((adjoint(Se3d::exp(x)) - expected).norm() <= 1e-13);
}

RC_GTEST_PROP(Se3Property, SmallAdIsTheCommutator, ()) {
  const Vector6d x = *gen_vector6(3.0), y = *gen_vector6(3.0);
  const Matrix4d X = hat6(x), Y = hat6(y);
  RC_ASSERT((ad(x) * y - vee6<double>(X * Y - Y * X)).norm() <= 1e-13);
  RC_ASSERT((ad(x) * x).norm() <= 1e-14);  // [x, x] = 0
}

RC_GTEST_PROP(Se3Property, ExpCommutesWithConjugation, ()) {
  // exp(Ad(H) xi) = H exp(xi) H^-1, and log(H Y H^-1) = Ad(H) log(Y) below pi (docs/math.md 3).
  const Se3d H = *gen_pose();
  const Vector6d xi = *gen_tangent(gen_uniform(0.0, 3.0));
  const Se3d Y = Se3d::exp(xi);
  const Se3d conj = H * Y * H.inverse();
  RC_ASSERT((Se3d::exp(adjoint(H) * xi).matrix() - conj.matrix()).norm() <= kRoundTrip);
  RC_ASSERT((conj.log() - adjoint(H) * xi).norm() <= 1e-12);
}

TEST(Se3, LogAtPiWithTranslation) {
  for (int i = 0; i < 3; ++i) {
    Matrix4d M = Matrix4d::Identity();
    M.topLeftCorner<3, 3>() = -Matrix3d::Identity();
    M(i, i) = 1;
    M.topRightCorner<3, 1>() = Vector3d(0.5, -1.5, 2.0);
    const Se3d H = Se3d::from_matrix(M);
    const Vector6d xi = H.log();
    EXPECT_NEAR(xi.head<3>().norm(), kPi, 1e-15);
    EXPECT_LE((Se3d::exp(xi).matrix() - M).norm(), 1e-14) << "axis " << i;
    // The pitch n.v = n.t is invariant and exact here: the translation along the axis.
    EXPECT_NEAR(xi.head<3>().normalized().dot(xi.tail<3>()),
                xi.head<3>().normalized().dot(M.topRightCorner<3, 1>()), 1e-14);
  }
}

TEST(Se3, PureTranslationAndIdentity) {
  Vector6d xi;
  xi << 0, 0, 0, 1.5, -2, 0.25;
  const Se3d H = Se3d::exp(xi);
  EXPECT_EQ(H.rotation(), Matrix3d::Identity());
  EXPECT_EQ(H.translation(), Vector3d(1.5, -2, 0.25));
  EXPECT_EQ(H.log(), xi);
  EXPECT_EQ(Se3d().matrix(), Matrix4d::Identity());
  EXPECT_EQ(Se3d().log(), Vector6d::Zero());
}

TEST(Se3, ScrewMotionAboutAnOffsetAxis) {
  // Rotation by a about z through the point (1, 0, 0), with pitch translation h along z:
  // t = (I - R) p + h e_z, and log gives (a e_z, v) with v = -omega x p + h e_z.
  const double a = 0.9, h = 0.3;
  const Vector3d p(1, 0, 0);
  const So3d R = So3d::exp(a * Vector3d::UnitZ());
  const Se3d H(R, (Matrix3d::Identity() - R.matrix()) * p + h * Vector3d::UnitZ());
  const Vector6d xi = H.log();
  EXPECT_LE((xi.head<3>() - a * Vector3d::UnitZ()).norm(), 1e-15);
  const Vector3d v_expected = -(a * Vector3d::UnitZ()).cross(p) + h * Vector3d::UnitZ();
  EXPECT_LE((xi.tail<3>() - v_expected).norm(), 1e-15);
}

TEST(Se3, FromMatrixRoundTrip) {
  const Se3d H = Se3d::exp((Vector6d() << 0.4, -1.1, 0.7, 0.2, 3.0, -1.0).finished());
  const Se3d back = Se3d::from_matrix(H.matrix());
  EXPECT_LE((back.matrix() - H.matrix()).norm(), 1e-15);
}

RC_GTEST_PROP(Se3Property, InterpolationIsAScrewAtConstantRate, ()) {
  const Se3d H0 = *gen_pose(), H1 = *gen_pose(gen_angle_below_pi());
  const Vector6d d = (H0.inverse() * H1).log();
  if (d.head<3>().norm() > kPi - 1e-6) return;  // not unique at pi
  const double u = *gen_uniform(0.0, 1.0);
  const Se3d Hu = axxb::lie::interpolate(H0, H1, u);
  RC_ASSERT((axxb::lie::interpolate(H0, H1, 0.0).matrix() - H0.matrix()).norm() <= kRoundTrip);
  RC_ASSERT((axxb::lie::interpolate(H0, H1, 1.0).matrix() - H1.matrix()).norm() <= 1e-12);
  RC_ASSERT(((H0.inverse() * Hu).log() - u * d).norm() <= 1e-12);
}

}  // namespace
