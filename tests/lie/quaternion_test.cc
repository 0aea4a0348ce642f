// Tests of axxb/lie/quaternion.h, dual_quaternion.h and kronecker.h.
#include "axxb/lie/quaternion.h"

#include <gtest/gtest.h>
#include <rapidcheck/gtest.h>

#include <cmath>

#include "axxb/lie/dual_quaternion.h"
#include "axxb/lie/kronecker.h"
#include "support/generators.h"

namespace {

using axxb::kPi;
using axxb::lie::align_sign;
using axxb::lie::DualQuaterniond;
using axxb::lie::quaternion_from_xyzw;
using axxb::lie::quaternion_left_matrix;
using axxb::lie::quaternion_right_matrix;
using axxb::lie::Se3d;
using axxb::lie::So3d;
using axxb::lie::to_wxyz;
using axxb::lie::to_xyzw;
using axxb::testing::gen_angle;
using axxb::testing::gen_angle_below_pi;
using axxb::testing::gen_pose;
using axxb::testing::gen_rotation;
using axxb::testing::gen_uniform;
using axxb::testing::gen_vector3;
using Eigen::Matrix3d;
using Eigen::Quaterniond;
using Eigen::Vector3d;
using Eigen::Vector4d;

constexpr double kRoundTrip = 1e-14;

rc::Gen<Quaterniond> gen_quaternion() {
  // A unit quaternion of either sign (q and -q are one rotation).
  return rc::gen::apply(
      [](const So3d& R, bool flip) {
        Quaterniond q(R.matrix());
        q.normalize();
        if (flip) q.coeffs() = -q.coeffs();
        return q;
      },
      gen_rotation(), rc::gen::arbitrary<bool>());
}

TEST(Quaternion, HamiltonConventionAndFileOrder) {
  // Hamilton: i j = k. Eigen's constructor takes (w, x, y, z); files hold x y z w.
  const Quaterniond i(0, 1, 0, 0), j(0, 0, 1, 0);
  EXPECT_EQ(to_wxyz<double>(i * j), Vector4d(0, 0, 0, 1));
  // 90 degrees about z: x y z w = (0, 0, sin 45, cos 45).
  const So3d R = So3d::exp(Vector3d(0, 0, kPi / 2));
  const Vector4d xyzw = to_xyzw(R.quaternion());
  EXPECT_LE((xyzw - Vector4d(0, 0, std::sqrt(0.5), std::sqrt(0.5))).norm(), 1e-15);
  EXPECT_LE((to_wxyz(R.quaternion()) - Vector4d(std::sqrt(0.5), 0, 0, std::sqrt(0.5))).norm(),
            1e-15);
  // The quaternion rotates like the matrix: q p q* = R p (active rotation).
  EXPECT_LE((R.quaternion() * Vector3d(1, 0, 0) - Vector3d(0, 1, 0)).norm(), 1e-15);
  const Quaterniond back = quaternion_from_xyzw(xyzw);
  EXPECT_EQ(back.w(), xyzw(3));
  EXPECT_EQ(back.x(), xyzw(0));
}

RC_GTEST_PROP(QuaternionProperty, So3QuaternionRoundTrip, ()) {
  const So3d R = *gen_rotation();
  const Quaterniond q = R.quaternion();
  RC_ASSERT(q.w() >= 0.0);  // canonical sign
  RC_ASSERT(std::abs(q.norm() - 1) <= 1e-15);
  RC_ASSERT((So3d::from_quaternion(q).matrix() - R.matrix()).norm() <= kRoundTrip);
  RC_ASSERT((q.toRotationMatrix() - R.matrix()).norm() <= kRoundTrip);
  // Through the file order.
  const So3d back = So3d::from_quaternion(quaternion_from_xyzw(to_xyzw(q)));
  RC_ASSERT((back.matrix() - R.matrix()).norm() <= kRoundTrip);
  // The vector part is sin(theta/2) n, with theta n = log(R) (away from pi, where n flips).
  if (R.angle() < kPi - 1e-6) {
    const Vector3d w = R.log();
    RC_ASSERT((q.vec() - std::sin(w.norm() / 2) * w.normalized()).norm() <= 2e-15);
  }
}

RC_GTEST_PROP(QuaternionProperty, QuaternionSo3QuaternionUpToSign, ()) {
  const Quaterniond q = *gen_quaternion();
  const Quaterniond back = So3d::from_quaternion(q).quaternion();
  RC_ASSERT(std::min((back.coeffs() - q.coeffs()).norm(), (back.coeffs() + q.coeffs()).norm()) <=
            kRoundTrip);
}

RC_GTEST_PROP(QuaternionProperty, MultiplicationMatrices, ()) {
  const Quaterniond p = *gen_quaternion(), q = *gen_quaternion();
  const Vector4d pq = to_wxyz<double>(p * q);
  RC_ASSERT((quaternion_left_matrix(p) * to_wxyz(q) - pq).norm() <= 1e-15 * 4);
  RC_ASSERT((quaternion_right_matrix(q) * to_wxyz(p) - pq).norm() <= 1e-15 * 4);
  // For unit quaternions both are orthogonal, and L(p) R(q) = R(q) L(p) (associativity).
  const Eigen::Matrix4d L = quaternion_left_matrix(p), R = quaternion_right_matrix(q);
  RC_ASSERT((L.transpose() * L - Eigen::Matrix4d::Identity()).norm() <= 1e-14);
  RC_ASSERT((L * R - R * L).norm() <= 1e-14);
}

RC_GTEST_PROP(QuaternionProperty, AlignSign, ()) {
  const Quaterniond q = *gen_quaternion(), ref = *gen_quaternion();
  const Quaterniond a = align_sign(q, ref);
  RC_ASSERT(a.coeffs().dot(ref.coeffs()) >= 0.0);
  RC_ASSERT((a.coeffs() - q.coeffs()).norm() == 0.0 || (a.coeffs() + q.coeffs()).norm() == 0.0);
  RC_ASSERT((a.toRotationMatrix() - q.toRotationMatrix()).norm() <= 1e-15 * 8);
  RC_ASSERT(align_sign(q, q).coeffs() == q.coeffs());
}

TEST(Quaternion, AlignSignFlipsTheOpposite) {
  const Quaterniond q(0.5, 0.5, -0.5, 0.5), minus(-0.5, -0.5, 0.5, -0.5);
  EXPECT_EQ(align_sign(minus, q).coeffs(), q.coeffs());
}

RC_GTEST_PROP(DualQuaternionProperty, RoundTripAndUnitConstraints, ()) {
  const Se3d H = *gen_pose();
  const DualQuaterniond dq = DualQuaterniond::from_se3(H);
  // Eq. 24: |q| = 1 and q . q' = 0.
  RC_ASSERT(std::abs(dq.real.norm() - 1) <= 1e-15);
  RC_ASSERT(std::abs(dq.real.coeffs().dot(dq.dual.coeffs())) <= 1e-15);
  RC_ASSERT((dq.to_se3().matrix() - H.matrix()).norm() <= kRoundTrip);
  // -dq is the same motion.
  DualQuaterniond neg = dq;
  neg.real.coeffs() = -neg.real.coeffs();
  neg.dual.coeffs() = -neg.dual.coeffs();
  RC_ASSERT((neg.to_se3().matrix() - H.matrix()).norm() <= kRoundTrip);
}

RC_GTEST_PROP(DualQuaternionProperty, ProductIsProductOfMotions, ()) {
  const Se3d H1 = *gen_pose(), H2 = *gen_pose();
  const DualQuaterniond d = DualQuaterniond::from_se3(H1) * DualQuaterniond::from_se3(H2);
  RC_ASSERT((d.to_se3().matrix() - (H1 * H2).matrix()).norm() <= kRoundTrip);
}

RC_GTEST_PROP(DualQuaternionProperty, ConjugateIsInverse, ()) {
  const Se3d H = *gen_pose();
  const DualQuaterniond dq = DualQuaterniond::from_se3(H);
  RC_ASSERT((dq.conjugate().to_se3().matrix() - H.inverse().matrix()).norm() <= kRoundTrip);
  const DualQuaterniond one = dq * dq.conjugate();
  RC_ASSERT((one.real.coeffs() - Vector4d(0, 0, 0, 1)).norm() <= 1e-15 * 4);
  RC_ASSERT(one.dual.coeffs().norm() <= 1e-14);
}

RC_GTEST_PROP(DualQuaternionProperty, HandEyeEquationIsConjugation, ()) {
  // Eq. 21: A X = X B  <=>  a = x b conj(x).
  const Se3d X = *gen_pose(), B = *gen_pose();
  const Se3d A = X * B * X.inverse();
  const DualQuaterniond x = DualQuaterniond::from_se3(X);
  const DualQuaterniond a = x * DualQuaterniond::from_se3(B) * x.conjugate();
  RC_ASSERT((a.to_se3().matrix() - A.matrix()).norm() <= 1e-13);
}

RC_GTEST_PROP(DualQuaternionProperty, ScrewParameters, ()) {
  // theta = rotation angle, d = pitch n . t, and the motion is a rotation by theta about the
  // line through p = l x m with direction l, followed by d along l: t = (I - R) p + d l.
  const Se3d H = *gen_pose(gen_angle_below_pi());
  const DualQuaterniond dq = DualQuaterniond::from_se3(H);
  const DualQuaterniond::Screw s = dq.screw();
  const double theta = H.so3().angle();
  RC_ASSERT(std::abs(s.theta - theta) <= 1e-14);
  if (theta < 1e-6) return;  // axis and moment ill-conditioned; covered by a fixed test
  const Vector3d n = H.so3().log().normalized();
  RC_ASSERT((s.l - n).norm() <= 1e-13);
  RC_ASSERT(std::abs(s.d - n.dot(H.translation())) <= 1e-13);
  RC_ASSERT(std::abs(s.l.dot(s.m)) <= 1e-14 * (1 + s.m.norm()));  // Pluecker condition
  const Vector3d p = s.l.cross(s.m);
  const Vector3d t = (Matrix3d::Identity() - H.rotation()) * p + s.d * s.l;
  // m is divided by sin(theta/2): accuracy ~ eps / sin(theta/2).
  RC_ASSERT((t - H.translation()).norm() <= 1e-13 / std::sin(theta / 2));
}

TEST(DualQuaternion, ScrewOfPureTranslationAndIdentity) {
  const Se3d H(So3d(), Vector3d(0, 3, 4));
  const DualQuaterniond::Screw s = DualQuaterniond::from_se3(H).screw();
  EXPECT_EQ(s.theta, 0.0);
  EXPECT_NEAR(s.d, 5.0, 1e-15);
  EXPECT_LE((s.l - Vector3d(0, 0.6, 0.8)).norm(), 1e-15);
  EXPECT_EQ(s.m, Vector3d::Zero());
  const DualQuaterniond::Screw id = DualQuaterniond::from_se3(Se3d()).screw();
  EXPECT_EQ(id.theta, 0.0);
  EXPECT_EQ(id.d, 0.0);
}

TEST(DualQuaternion, ScrewAboutAnOffsetAxis) {
  // Half turn about the z-axis through (1, 2, 0), then 0.5 along z.
  const Vector3d p(1, 2, 0);
  const So3d R = So3d::exp(Vector3d(0, 0, 1.0));
  const Se3d H(R, (Matrix3d::Identity() - R.matrix()) * p + 0.5 * Vector3d::UnitZ());
  const DualQuaterniond::Screw s = DualQuaterniond::from_se3(H).screw();
  EXPECT_NEAR(s.theta, 1.0, 1e-15);
  EXPECT_NEAR(s.d, 0.5, 1e-15);
  EXPECT_LE((s.l - Vector3d::UnitZ()).norm(), 1e-15);
  EXPECT_LE((s.m - p.cross(Vector3d::UnitZ())).norm(), 1e-14);
}

TEST(DualQuaternion, RejectsNonUnit) {
  DualQuaterniond dq = DualQuaterniond::from_se3(Se3d(So3d(), Vector3d(1, 2, 3)));
  dq.dual.w() += 0.1;  // q . q' != 0
  try {
    (void)dq.to_se3();
    FAIL() << "no throw";
  } catch (const axxb::InvalidArgument& e) {
    EXPECT_NE(std::string(e.what()).find("not unit"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("0.1"), std::string::npos) << e.what();
  }
  DualQuaterniond nan = DualQuaterniond::from_se3(Se3d());
  nan.dual.x() = std::nan("");
  EXPECT_THROW((void)nan.to_se3(), axxb::InvalidArgument);
  DualQuaterniond scaled = DualQuaterniond::from_se3(Se3d());
  scaled.real.coeffs() *= 2;
  EXPECT_THROW((void)scaled.to_se3(), axxb::InvalidArgument);
}

RC_GTEST_PROP(KroneckerProperty, VecOfProductIsKroneckerTimesVec, ()) {
  // vec(A X B) = (B^T (x) A) vec(X), column stacking (docs/math.md 8.14), with non-square shapes.
  const int m = *rc::gen::inRange(1, 5), n = *rc::gen::inRange(1, 5), p = *rc::gen::inRange(1, 5),
            q = *rc::gen::inRange(1, 5);
  const Eigen::MatrixXd A = Eigen::MatrixXd::Random(m, n), X = Eigen::MatrixXd::Random(n, p),
                        B = Eigen::MatrixXd::Random(p, q);
  const Eigen::VectorXd lhs = axxb::lie::vec(A * X * B);
  const Eigen::VectorXd rhs = axxb::lie::kron(B.transpose(), A) * axxb::lie::vec(X);
  RC_ASSERT(lhs.size() == m * q);
  RC_ASSERT((lhs - rhs).norm() <= 1e-14);
}

TEST(Kronecker, SmallExampleAndColumnStacking) {
  Eigen::Matrix2d A;
  A << 1, 2, 3, 4;
  const Eigen::VectorXd v = axxb::lie::vec(A);
  EXPECT_EQ(v, Vector4d(1, 3, 2, 4));  // column stacking
  const Eigen::MatrixXd K = axxb::lie::kron(A, Eigen::Matrix2d::Identity());
  Eigen::Matrix4d expected;
  expected << 1, 0, 2, 0, 0, 1, 0, 2, 3, 0, 4, 0, 0, 3, 0, 4;
  EXPECT_EQ(K, expected);
}

RC_GTEST_PROP(KroneckerProperty, SystemResidualIsZeroOnExactData, ()) {
  const Se3d X = *gen_pose(), B = *gen_pose(gen_angle());
  const Se3d A = X * B * X.inverse();  // A X = X B
  const axxb::lie::KroneckerSystem<double> s = axxb::lie::kronecker_system(A, B);
  Eigen::Matrix<double, 12, 1> x;
  x << axxb::lie::vec(X.rotation()), X.translation();
  RC_ASSERT((s.C * x - s.d).norm() <= 1e-13);
  // A wrong X leaves a residual.
  const Se3d Y = X * Se3d::exp((axxb::Vector6d() << 0.1, 0, 0, 0, 0.1, 0).finished());
  Eigen::Matrix<double, 12, 1> y;
  y << axxb::lie::vec(Y.rotation()), Y.translation();
  const double r = (s.C * y - s.d).norm();
  RC_LOG() << "wrong-X residual " << r;
  // B may commute with the perturbation (e.g. B = I); only generic motions must detect it.
  if (B.so3().angle() > 0.1 && B.translation().norm() > 0.1) RC_ASSERT(r > 1e-6);
}

}  // namespace
