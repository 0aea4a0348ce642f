// Tests of axxb/lie/metrics.h (Ma and Chirikjian's review, Section 4.2.1, Eqs. 67-73; Eq. 69
// corrected per docs/math.md 8.16): each metric against its closed form in the error angle theta.
#include "axxb/lie/metrics.h"

#include <gtest/gtest.h>
#include <rapidcheck/gtest.h>

#include <cmath>
#include <vector>

#include "support/generators.h"

namespace {

using axxb::kPi;
using axxb::lie::So3d;
using axxb::testing::gen_angle;
using axxb::testing::gen_rotation;
using axxb::testing::gen_unit_vector;
using axxb::testing::gen_vector3;
using Eigen::Vector3d;

RC_GTEST_PROP(MetricsProperty, RotationMetricsMatchTheirClosedForms, ()) {
  // R_est = R_true exp(theta n): every metric is a function of theta alone.
  const So3d R_true = *gen_rotation();
  const double theta = *gen_angle();
  const Vector3d n = *gen_unit_vector();
  const So3d R_est = R_true * So3d::exp(theta * n);
  RC_LOG() << "theta " << theta;
  // Eq. 70: the angle itself.
  RC_ASSERT(std::abs(axxb::lie::rotation_error(R_true, R_est) - theta) <= 4e-15);
  // Eq. 67 and corrected Eq. 69: 2 sqrt(2) sin(theta/2).
  const double chord = 2 * std::sqrt(2.0) * std::sin(theta / 2);
  RC_ASSERT(std::abs(axxb::lie::rotation_error_matrix(R_true, R_est) - chord) <= 1e-14);
  RC_ASSERT(std::abs(axxb::lie::rotation_error_relative(R_true, R_est) - chord) <= 1e-14);
  // Eq. 68 with the sign chosen: 2 sin(theta/4) (docs/math.md 8.17).
  RC_ASSERT(std::abs(axxb::lie::rotation_error_quaternion(R_true, R_est) -
                     2 * std::sin(theta / 4)) <= 1e-14);
}

RC_GTEST_PROP(MetricsProperty, RotationMetricsAreSymmetricAndInvariant, ()) {
  const So3d R1 = *gen_rotation(), R2 = *gen_rotation(), G = *gen_rotation();
  const double e = axxb::lie::rotation_error(R1, R2);
  RC_ASSERT(std::abs(axxb::lie::rotation_error(R2, R1) - e) <= 4e-15);
  // Bi-invariant: left and right multiplication by G leave it unchanged.
  RC_ASSERT(std::abs(axxb::lie::rotation_error(G * R1, G * R2) - e) <= 1e-14);
  RC_ASSERT(std::abs(axxb::lie::rotation_error(R1 * G, R2 * G) - e) <= 1e-14);
  RC_ASSERT(axxb::lie::rotation_error(R1, R1) <= 4e-15);
}

TEST(Metrics, Eq69AsPrintedIsConstantTheCorrectedFormIsNot) {
  // docs/math.md 8.16: |R_true^T R_est|_F = sqrt(3) for every pair; the corrected metric is not.
  const So3d R1 = So3d::exp(Vector3d(0.1, 0.2, 0.3)), R2 = So3d::exp(Vector3d(-1.0, 0.5, 2.0));
  EXPECT_NEAR((R1.matrix().transpose() * R2.matrix()).norm(), std::sqrt(3.0), 1e-15);
  EXPECT_GT(axxb::lie::rotation_error_relative(R1, R2), 1.0);
  EXPECT_LE(axxb::lie::rotation_error_relative(R1, R1), 1e-15);
}

TEST(Metrics, QuaternionMetricIgnoresTheSignAtPi) {
  // Without the sign choice the metric would be 2 for one rotation given as q and -q.
  const So3d R = So3d::exp(Vector3d(0, 0, kPi));
  EXPECT_LE(axxb::lie::rotation_error_quaternion(R, R), 1e-15);
  EXPECT_NEAR(axxb::lie::rotation_error_quaternion(So3d(), R), 2 * std::sin(kPi / 4), 1e-15);
}

RC_GTEST_PROP(MetricsProperty, TranslationErrorIsRelative, ()) {
  const Vector3d t = *gen_vector3(5.0), d = *gen_vector3(1.0);
  if (t.norm() < 1e-3) return;
  RC_ASSERT(std::abs(axxb::lie::translation_error(t, t + d) - d.norm() / t.norm()) <= 1e-13);
  RC_ASSERT(axxb::lie::translation_error(t, t) == 0.0);
  // Scale-free.
  RC_ASSERT(std::abs(axxb::lie::translation_error(3 * t, 3 * (t + d)) -
                     axxb::lie::translation_error(t, t + d)) <= 1e-13);
}

TEST(Metrics, TranslationErrorRefusesZeroTruth) {
  try {
    (void)axxb::lie::translation_error(Vector3d::Zero(), Vector3d(1, 0, 0));
    FAIL() << "no throw";
  } catch (const axxb::InvalidArgument& e) {
    EXPECT_NE(std::string(e.what()).find("zero"), std::string::npos) << e.what();
  }
}

TEST(Metrics, RootMeanSquare) {
  // Eqs. 72-73: sqrt(mean(E^2)).
  EXPECT_DOUBLE_EQ(axxb::lie::rms({3.0, 4.0}), std::sqrt(12.5));
  EXPECT_DOUBLE_EQ(axxb::lie::rms({2.0}), 2.0);
  EXPECT_DOUBLE_EQ(axxb::lie::rms({1.0, -1.0, 1.0, -1.0}), 1.0);
  EXPECT_THROW((void)axxb::lie::rms({}), axxb::InvalidArgument);
}

RC_GTEST_PROP(MetricsProperty, RmsBetweenMeanAbsAndMax, ()) {
  const std::vector<double> e = *rc::gen::nonEmpty(
      rc::gen::container<std::vector<double>>(axxb::testing::gen_uniform(0.0, 1.0)));
  double sum = 0, mx = 0;
  for (double x : e) {
    sum += x;
    mx = std::max(mx, x);
  }
  const double r = axxb::lie::rms(e);
  RC_ASSERT(r >= sum / e.size() - 1e-15);
  RC_ASSERT(r <= mx + 1e-15);
}

}  // namespace
