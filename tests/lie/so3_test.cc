// Tests of axxb/lie/so3.h: hat/vee, exp/log near 0 and pi, angle, projection, interpolation.
#include "axxb/lie/so3.h"

#include <gtest/gtest.h>
#include <rapidcheck/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <unsupported/Eigen/MatrixFunctions>

#include "support/generators.h"
#include "support/reference.h"

namespace {

using axxb::kPi;
using axxb::lie::hat;
using axxb::lie::So3d;
using axxb::lie::vee;
using axxb::testing::gen_angle;
using axxb::testing::gen_angle_below_pi;
using axxb::testing::gen_rotation;
using axxb::testing::gen_rotation_vector;
using axxb::testing::gen_uniform;
using axxb::testing::gen_unit_vector;
using axxb::testing::gen_vector3;
using Eigen::Matrix3d;
using Eigen::Vector3d;

// Rounding-level tolerances: a few hundred eps covers the 3x3 products (STYLE.md measured
// <= 1.5e-15 for these round trips; docs/numerics.md lists what these tests measured).
constexpr double kRoundTrip = 1e-14;
// Against Eigen's double MatrixExponential (Pade 13 with scaling; itself accurate to ~1e-15).
constexpr double kVsEigenExpm = 1e-14;

TEST(So3, HatIsCrossProduct) {
  const Vector3d a(0.3, -1.2, 2.5), b(-0.7, 0.4, 1.1);
  EXPECT_LE((hat(a) * b - a.cross(b)).norm(), 1e-15);
  EXPECT_EQ(vee(hat(a)), a);
  EXPECT_EQ(Matrix3d(hat(a) + hat(a).transpose()), Matrix3d::Zero());
}

RC_GTEST_PROP(So3Property, HatVeeRoundTripAndCross, ()) {
  const Vector3d a = *gen_vector3(10.0), b = *gen_vector3(10.0);
  RC_ASSERT(vee(hat(a)) == a);
  RC_ASSERT((hat(a) * b - a.cross(b)).norm() <= 1e-13);
  RC_ASSERT((hat(a) + hat(a).transpose()).norm() == 0.0);
  // vee_of_skew_part ignores the symmetric part.
  const Matrix3d S = b * b.transpose();
  RC_ASSERT((axxb::lie::vee_of_skew_part<double>(hat(a) + S) - a).norm() <= 1e-13);
}

RC_GTEST_PROP(So3Property, ExpOfLogIsIdentity, ()) {
  // Angles log-uniform on [1e-12, pi - 1e-12], near pi, and exactly pi (support/generators.h).
  const So3d R = *gen_rotation();
  const Vector3d w = R.log();
  RC_LOG() << "angle " << R.angle() << " log " << w.transpose();
  RC_ASSERT(w.norm() <= kPi * (1 + 1e-15));
  RC_ASSERT((So3d::exp(w).matrix() - R.matrix()).norm() <= kRoundTrip);
}

RC_GTEST_PROP(So3Property, LogOfExpIsIdentityBelowPi, ()) {
  const Vector3d w = *gen_rotation_vector(gen_angle_below_pi());
  const Vector3d back = So3d::exp(w).log();
  RC_LOG() << "w " << w.transpose() << " back " << back.transpose();
  // Relative for tiny angles (first-order terms are exact), absolute ~eps*pi near pi.
  RC_ASSERT((back - w).norm() <= 4e-16 * w.norm() + 2e-15);
}

RC_GTEST_PROP(So3Property, AngleMatchesNormOfLog, ()) {
  const So3d R = *gen_rotation();
  const double angle = R.angle();
  RC_ASSERT(angle >= 0.0);
  RC_ASSERT(angle <= kPi);
  RC_ASSERT(std::abs(angle - R.log().norm()) <= 4e-16 * angle + 2e-15);
}

RC_GTEST_PROP(So3Property, AngleOfExpIsTheta, ()) {
  const double theta = *gen_angle();
  const Vector3d n = *gen_unit_vector();
  RC_ASSERT(std::abs(So3d::exp(theta * n).angle() - theta) <= 4e-16 * theta + 2e-15);
}

RC_GTEST_PROP(So3Property, ExpMatchesEigenMatrixExponential, ()) {
  // Includes |w| up to 3 pi: exp is defined (and periodic) beyond the principal range.
  const Vector3d w = *rc::gen::weightedOneOf<Vector3d>(
      {{3, gen_rotation_vector()}, {1, gen_rotation_vector(gen_uniform(kPi, 3 * kPi))}});
  const Matrix3d expected = hat(w).exp();
  RC_ASSERT((So3d::exp(w).matrix() - expected).norm() <= kVsEigenExpm);
}

RC_GTEST_PROP(So3Property, ExpMatchesLongDoubleReference, ()) {
  const Vector3d w = *gen_rotation_vector();
  const axxb::testing::MatrixL<3> ref =
      axxb::testing::expm_reference<3>(hat(w).cast<long double>().eval());
  RC_ASSERT((So3d::exp(w).matrix() - ref.cast<double>()).norm() <= 2e-15);
}

RC_GTEST_PROP(So3Property, ExpIsARotation, ()) {
  const Vector3d w = *gen_rotation_vector(gen_uniform(0.0, 20.0));
  const Matrix3d R = So3d::exp(w).matrix();
  RC_ASSERT((R.transpose() * R - Matrix3d::Identity()).norm() <= 1e-14);
  RC_ASSERT(std::abs(R.determinant() - 1) <= 1e-14);
}

RC_GTEST_PROP(So3Property, ExpOfParallelVectorsAdds, ()) {
  const Vector3d n = *gen_unit_vector();
  const double a = *gen_uniform(-2.0, 2.0), b = *gen_uniform(-2.0, 2.0);
  RC_ASSERT(
      ((So3d::exp(a * n) * So3d::exp(b * n)).matrix() - So3d::exp((a + b) * n).matrix()).norm() <=
      1e-14);
  RC_ASSERT((So3d::exp(-a * n).matrix() - So3d::exp(a * n).matrix().transpose()).norm() <= 1e-15);
}

RC_GTEST_PROP(So3Property, GroupAxioms, ()) {
  const So3d R1 = *gen_rotation(), R2 = *gen_rotation(), R3 = *gen_rotation();
  const Vector3d p = *gen_vector3(3.0);
  RC_ASSERT(((R1 * R1.inverse()).matrix() - Matrix3d::Identity()).norm() <= 4e-15);
  RC_ASSERT((((R1 * R2) * R3).matrix() - (R1 * (R2 * R3)).matrix()).norm() <= 1e-14);
  RC_ASSERT(((R1 * R2).inverse().matrix() - (R2.inverse() * R1.inverse()).matrix()).norm() <=
            4e-15);
  RC_ASSERT(((R1 * R2) * p - R1 * (R2 * p)).norm() <= 1e-14);
}

RC_GTEST_PROP(So3Property, LogOfInverseIsMinusLogBelowPi, ()) {
  const So3d R = *gen_rotation(gen_angle_below_pi());
  if (R.angle() > kPi - 1e-9) return;  // at pi +-pi n are both valid; -log may pick either
  RC_ASSERT((R.inverse().log() + R.log()).norm() <= 4e-15);
}

TEST(So3, ExpAndLogAtZero) {
  EXPECT_EQ(So3d::exp(Vector3d::Zero()).matrix(), Matrix3d::Identity());
  EXPECT_EQ(So3d().log(), Vector3d::Zero());
  EXPECT_EQ(So3d().angle(), 0.0);
  // The tiny branch: first-order terms exact in double.
  const Vector3d w(1e-13, -2e-13, 3e-13);
  EXPECT_LE((So3d::exp(w).log() - w).norm(), 1e-28);
  EXPECT_LE(std::abs(So3d::exp(w).angle() - w.norm()), 1e-28);
}

TEST(So3, LogAt180DegreesAboutEachAxis) {
  for (int i = 0; i < 3; ++i) {
    Matrix3d D = -Matrix3d::Identity();
    D(i, i) = 1;  // diag(1,-1,-1), diag(-1,1,-1), diag(-1,-1,1)
    const So3d R = So3d::from_matrix(D);
    const Vector3d w = R.log();
    EXPECT_NEAR(std::abs(w(i)), kPi, 1e-15) << "axis " << i;
    EXPECT_LE((w - w(i) * Vector3d::Unit(i)).norm(), 1e-15) << "axis " << i;
    EXPECT_NEAR(R.angle(), kPi, 1e-15);
    EXPECT_LE((So3d::exp(w).matrix() - D).norm(), 1e-15);
    // exp(pi e_i) is diag with +1 at i, to rounding.
    EXPECT_LE((So3d::exp(kPi * Vector3d::Unit(i)).matrix() - D).norm(), 1e-15);
  }
}

TEST(So3, LogAt180DegreesAboutDiagonalAxes) {
  // R = 2 n n^T - I is the rotation by pi about n.
  for (const Vector3d& a : {Vector3d(1, 1, 0), Vector3d(1, -1, 0), Vector3d(0, 1, -1),
                            Vector3d(1, 1, 1), Vector3d(-1, 2, 3)}) {
    const Vector3d n = a.normalized();
    const Matrix3d M = 2 * n * n.transpose() - Matrix3d::Identity();
    const So3d R = So3d::from_matrix(M);
    const Vector3d w = R.log();
    EXPECT_NEAR(w.norm(), kPi, 4e-15);
    EXPECT_NEAR(std::abs(w.normalized().dot(n)), 1.0, 1e-15);
    EXPECT_LE((So3d::exp(w).matrix() - R.matrix()).norm(), 4e-15);
  }
}

TEST(So3, LogNearPiKeepsTheAxisAndSign) {
  const Vector3d n = Vector3d(-0.3, 0.8, -0.52).normalized();
  for (double delta : {1e-12, 1e-10, 1e-8, 1e-6, 1e-3}) {
    const Vector3d w = (kPi - delta) * n;
    const Vector3d back = So3d::exp(w).log();
    EXPECT_LE((back - w).norm(), 2e-15) << "delta " << delta;
  }
}

TEST(So3, LogBeyondPiWrapsToThePrincipalBranch) {
  // exp((pi + d) n) = exp((pi - d)(-n)).
  const Vector3d n = Vector3d(0.2, -0.4, 0.9).normalized();
  for (double d : {1e-9, 1e-4, 0.5}) {
    EXPECT_LE((So3d::exp((kPi + d) * n).log() - (kPi - d) * (-n)).norm(), 4e-15) << d;
  }
  EXPECT_LE((So3d::exp(2 * kPi * n).log()).norm(), 4e-15);
}

RC_GTEST_PROP(So3Property, ProjectRecoversTheNearestRotation, ()) {
  const So3d R = *gen_rotation();
  // Exact rotation: unchanged. A positive multiple: the same rotation.
  RC_ASSERT((So3d::project(R.matrix()).matrix() - R.matrix()).norm() <= 1e-14);
  const double s = *gen_uniform(0.1, 10.0);
  RC_ASSERT((So3d::project(s * R.matrix()).matrix() - R.matrix()).norm() <= 1e-14);
  // Symmetric perturbation R (I + eps S): the polar factor is R.
  const Vector3d d = *gen_vector3(1e-3);
  const Matrix3d S = d * d.transpose() + Matrix3d::Identity() * d.norm();
  RC_ASSERT((So3d::project(R.matrix() * (Matrix3d::Identity() + S)).matrix() - R.matrix()).norm() <=
            1e-14);
  // A reflected matrix still projects onto SO(3).
  const Matrix3d P = So3d::project(-R.matrix()).matrix();
  RC_ASSERT(std::abs(P.determinant() - 1) <= 1e-14);
}

TEST(So3, ProjectRefusesRankDeficientMatrices) {
  Matrix3d M = Matrix3d::Zero();
  M(0, 0) = 1;  // rank 1: the nearest rotation is not unique
  EXPECT_THROW(So3d::project(M), axxb::InvalidArgument);
  EXPECT_THROW(So3d::project(Matrix3d::Zero()), axxb::InvalidArgument);
  M(1, 1) = 1;  // rank 2: unique (det fix picks diag(1, 1, 1))
  EXPECT_LE((So3d::project(M).matrix() - Matrix3d::Identity()).norm(), 1e-15);
}

RC_GTEST_PROP(So3Property, InterpolationFollowsTheGeodesic, ()) {
  const So3d R0 = *gen_rotation(), R1 = *gen_rotation(gen_angle_below_pi());
  const So3d D = R0.inverse() * R1;
  if (D.angle() > kPi - 1e-6) return;  // the geodesic is not unique at pi
  const double u = *gen_uniform(0.0, 1.0);
  const So3d Ru = axxb::lie::interpolate(R0, R1, u);
  RC_ASSERT((axxb::lie::interpolate(R0, R1, 0.0).matrix() - R0.matrix()).norm() <= 1e-15);
  RC_ASSERT((axxb::lie::interpolate(R0, R1, 1.0).matrix() - R1.matrix()).norm() <= 1e-13);
  // Distance from R0 grows linearly in u.
  RC_ASSERT(std::abs((R0.inverse() * Ru).angle() - u * D.angle()) <= 1e-13);
}

TEST(So3, CastRoundTrip) {
  const So3d R = So3d::exp(Vector3d(0.3, -0.2, 1.1));
  const axxb::lie::So3<long double> Rl = R.cast<long double>();
  EXPECT_EQ(Rl.cast<double>().matrix(), R.matrix());
}

}  // namespace
