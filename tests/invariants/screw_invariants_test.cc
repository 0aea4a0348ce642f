// Tests of the screw invariants (screw_invariants.h, docs/math.md 7).
#include "axxb/invariants/screw_invariants.h"

#include <gtest/gtest.h>
#include <rapidcheck/gtest.h>

#include <cmath>

#include "invariants/gen.h"

namespace axxb::invariants {
namespace {

// Tolerances for the conjugation checks below, against docs/math.md 7's measured maxima
// (1.3e-15 for theta, 7e-15 for w . v, 1.8e-9 for d at theta = 1e-7): the products X^-1 A X are
// formed in double, so a few ulp of the magnitudes involved (|t| up to ~5 m here).
constexpr double kThetaTol = 4e-15;
constexpr double kThetaSlideTol = 5e-14;  // rad m, |t_B| ~ 5
// d = w . t / |w| loses ~1e-16 |t| / theta through the axis direction.
double slide_tol(double theta) { return 5e-14 + 2e-15 / theta; }

TEST(ScrewInvariants, KnownScrew) {
  // Rotation 0.7 rad about z, translation 0.3 along z and 2 along x: d = 0.3.
  const lie::Se3d H(lie::So3d::exp(Eigen::Vector3d(0, 0, 0.7)), Eigen::Vector3d(2, 0, 0.3));
  const ScrewInvariants s = screw_invariants(H);
  EXPECT_NEAR(s.theta, 0.7, 1e-15);
  EXPECT_NEAR(s.slide, 0.3, 1e-15);
  EXPECT_NEAR(s.theta_slide, 0.21, 1e-15);
  EXPECT_NEAR(s.translation_norm, std::sqrt(4.09), 1e-15);
  EXPECT_EQ(s.kind, SlideKind::kSigned);
  // H^-1 turns by 0.7 about -z and translates by -R^T t, whose z part is -0.3: d = +0.3 again
  // (the inverse of a screw has the same pitch).
  const ScrewInvariants si = screw_invariants(H.inverse());
  EXPECT_NEAR(si.theta, 0.7, 1e-15);
  EXPECT_NEAR(si.slide, 0.3, 1e-15);
}

TEST(ScrewInvariants, PureTranslationUsesNorm) {
  const lie::Se3d H(lie::So3d(), Eigen::Vector3d(0.3, -0.4, 1.2));
  const ScrewInvariants s = screw_invariants(H);
  EXPECT_EQ(s.theta, 0);
  EXPECT_EQ(s.kind, SlideKind::kPureTranslation);
  EXPECT_DOUBLE_EQ(s.slide, 1.3);
  EXPECT_EQ(s.theta_slide, 0);
  // Conjugated, the rotation is of rounding size, still a pure translation with the same |t|.
  const lie::Se3d X(lie::So3d::exp(Eigen::Vector3d(0.3, 2.0, -1.0)), Eigen::Vector3d(1, 2, 3));
  const ScrewInvariants c = screw_invariants(X.inverse() * H * X);
  EXPECT_EQ(c.kind, SlideKind::kPureTranslation);
  EXPECT_NEAR(c.slide, 1.3, 1e-14);
  EXPECT_LT(c.theta, 1e-15);
}

TEST(ScrewInvariants, AtPiOnlyMagnitude) {
  const lie::Se3d H(lie::So3d::exp(Eigen::Vector3d(kPi, 0, 0)), Eigen::Vector3d(-0.5, 1, 0));
  const ScrewInvariants s = screw_invariants(H);
  EXPECT_NEAR(s.theta, kPi, 1e-15);
  EXPECT_EQ(s.kind, SlideKind::kMagnitudeOnly);
  EXPECT_NEAR(s.slide, 0.5, 1e-15);
  // Near pi, outside the tolerance, the sign is kept.
  const lie::Se3d H2(lie::So3d::exp(Eigen::Vector3d(kPi - 1e-6, 0, 0)),
                     Eigen::Vector3d(-0.5, 1, 0));
  const ScrewInvariants s2 = screw_invariants(H2);
  EXPECT_EQ(s2.kind, SlideKind::kSigned);
  EXPECT_NEAR(s2.slide, -0.5, 1e-12);
}

TEST(ScrewInvariants, TinyAngleIsSmooth) {
  // theta d = w . t stays exact as theta -> 0 even where d itself needs the axis.
  for (double th : {1e-3, 1e-7, 1e-9}) {
    const lie::Se3d H(lie::So3d::exp(Eigen::Vector3d(0, th, 0)), Eigen::Vector3d(0.1, 0.4, 0));
    const ScrewInvariants s = screw_invariants(H);
    EXPECT_NEAR(s.theta_slide, th * 0.4, 1e-16 + 1e-15 * th);
    EXPECT_NEAR(s.slide, 0.4, 1e-12);
  }
}

TEST(ScrewInvariants, BadToleranceThrows) {
  EXPECT_THROW(screw_invariants(lie::Se3d(), -1.0), InvalidArgument);
  EXPECT_THROW(screw_invariants(lie::Se3d(), 1e-9, std::nan("")), InvalidArgument);
}

// A and B = X^-1 A X have equal invariants, across angles from 1e-9 to within 1e-8 of pi.
RC_GTEST_PROP(ScrewInvariantsProperty, ConjugationInvariant, ()) {
  const lie::Se3d A = *invtest::pose(invtest::angle(), 2.0);
  const lie::Se3d X = *invtest::pose(invtest::uniform(0.0, kPi), 1.0);
  const lie::Se3d B = X.inverse() * A * X;
  const ScrewInvariants a = screw_invariants(A), b = screw_invariants(B);
  RC_LOG() << "theta " << a.theta << " dtheta " << a.theta - b.theta << " dslide "
           << a.slide - b.slide << " d(theta d) " << a.theta_slide - b.theta_slide;
  RC_ASSERT(std::abs(a.theta - b.theta) <= kThetaTol);
  RC_ASSERT(std::abs(a.theta_slide - b.theta_slide) <= kThetaSlideTol);
  RC_ASSERT(a.kind == b.kind);
  RC_ASSERT(std::abs(a.slide - b.slide) <= slide_tol(a.theta));
}

// The same at exactly pi (axis-aligned 180 degree turns, where n and -n are both axes): |d|.
TEST(ScrewInvariants, ConjugationInvariantAtExactlyPi) {
  const lie::Se3d X(lie::So3d::exp(Eigen::Vector3d(0.4, -1.1, 0.6)), Eigen::Vector3d(0.2, 0.3, 1));
  for (int i = 0; i < 3; ++i) {
    const lie::Se3d A(lie::So3d::exp(kPi * Eigen::Vector3d::Unit(i)),
                      Eigen::Vector3d(0.3, -0.7, 1.1));
    const ScrewInvariants a = screw_invariants(A), b = screw_invariants(X.inverse() * A * X);
    EXPECT_EQ(a.kind, SlideKind::kMagnitudeOnly);
    EXPECT_EQ(b.kind, SlideKind::kMagnitudeOnly);
    EXPECT_NEAR(a.theta, b.theta, kThetaTol);
    EXPECT_NEAR(a.slide, b.slide, 1e-14);
  }
}

}  // namespace
}  // namespace axxb::invariants
