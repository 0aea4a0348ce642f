// Every method on exact data: recovery to 1e-9, minimal cases, wide rotations, noise trends.
#include <gtest/gtest.h>

#include <algorithm>

#include "axxb/solvers/solvers.h"
#include "solver_test_util.h"

namespace axxb::solvers {
namespace {

using lie::Se3d;
using testing::eye_motions;
using testing::motions_with_angles;
using testing::random_x;
using testing::rotation_error;
using testing::spread_angles;
using testing::translation_error;

// Exact data: the closed forms are exact up to rounding amplified by the conditioning of their
// linear systems (measured <= 1e-12 here); 1e-9 is the accuracy the closed forms
// must meet on exact data.
constexpr double kExact = 1e-9;
constexpr double kDeg = kPi / 180;

// The gradient flow is a local method (docs/math.md 13 (l); Ma and Chirikjian's review,
// Section 3.7: convergence "depends on how good the initial guesses are"). From the identity it
// converges on rich data (gradient_test.cc), but not on minimal sets or when every motion turns by
// more than 120 deg, so where a test is about the data rather than the start it gets a rough guess:
// X perturbed by 0.3 rad and 5 cm.
SolveOptions options_for(const std::string& method, const Se3d& X) {
  SolveOptions o;
  if (method == "gradient") {
    Vector6d d;
    d << 0.2, -0.2, 0.1, 0.05, 0.0, -0.02;
    o.gradient.initial_guess = X * Se3d::exp(d);
  }
  return o;
}

std::vector<std::string> all_methods() {
  std::vector<std::string> names;
  for (const MethodInfo& m : methods()) names.push_back(m.name);
  return names;
}

class EveryMethod : public ::testing::TestWithParam<std::string> {};

TEST_P(EveryMethod, ExactOnExactDataWithAnglesFromSmallTo170Degrees) {
  for (unsigned seed = 1; seed <= 20; ++seed) {
    std::mt19937 rng(seed);
    const Se3d X = random_x(rng);
    std::vector<Se3d> A = motions_with_angles(spread_angles(12, 0.01, 170 * kDeg), rng);
    const std::vector<Se3d> B = eye_motions(A, X, rng);
    Result<HandEyeSolution> s = solve(method_named(GetParam()), A, B);
    ASSERT_TRUE(s.ok()) << GetParam() << " seed " << seed << ": " << s.error().message;
    EXPECT_LE(rotation_error(X, s->X), kExact) << GetParam() << " seed " << seed;
    EXPECT_LE(translation_error(X, s->X), kExact) << GetParam() << " seed " << seed;
    EXPECT_EQ(s->method, GetParam());
    EXPECT_LE(s->diagnostics.at("rotation_residual_rms"), kExact);
    EXPECT_LE(s->diagnostics.at("translation_residual_rms"), kExact);
  }
}

TEST_P(EveryMethod, MinimalCaseTwoMotionsWithNonParallelAxes) {
  for (unsigned seed = 1; seed <= 20; ++seed) {
    std::mt19937 rng(100 + seed);
    const Se3d X = random_x(rng);
    // Axes 90 deg apart: well-conditioned minimal data.
    const Eigen::Vector3d n1 = testing::random_unit(rng);
    const Eigen::Vector3d n2 = n1.unitOrthogonal();
    std::vector<Se3d> A = {Se3d(lie::So3d::exp(0.7 * n1), Eigen::Vector3d(0.2, -0.1, 0.4)),
                           Se3d(lie::So3d::exp(1.9 * n2), Eigen::Vector3d(-0.3, 0.5, 0.1))};
    const std::vector<Se3d> B = eye_motions(A, X, rng);
    Result<HandEyeSolution> s = solve(method_named(GetParam()), A, B, options_for(GetParam(), X));
    ASSERT_TRUE(s.ok()) << GetParam() << ": " << s.error().message;
    EXPECT_LE(rotation_error(X, s->X), kExact) << GetParam() << " seed " << seed;
    EXPECT_LE(translation_error(X, s->X), kExact) << GetParam() << " seed " << seed;
  }
}

TEST_P(EveryMethod, RelativeRotationsBeyond120Degrees) {
  for (unsigned seed = 1; seed <= 10; ++seed) {
    std::mt19937 rng(200 + seed);
    const Se3d X = random_x(rng);
    std::vector<Se3d> A = motions_with_angles(spread_angles(8, 125 * kDeg, 178 * kDeg), rng);
    const std::vector<Se3d> B = eye_motions(A, X, rng);
    Result<HandEyeSolution> s = solve(method_named(GetParam()), A, B, options_for(GetParam(), X));
    ASSERT_TRUE(s.ok()) << GetParam() << ": " << s.error().message;
    EXPECT_LE(rotation_error(X, s->X), kExact) << GetParam() << " seed " << seed;
    EXPECT_LE(translation_error(X, s->X), kExact) << GetParam() << " seed " << seed;
  }
}

TEST_P(EveryMethod, ErrorShrinksWithMoreNoisyData) {
  // Noise 1e-3 rad / 1 mm on B. RMS error over 8 trials must fall by at least 2x from 10 to
  // 100 motions (sqrt(10) ~ 3.2 expected for a consistent estimator).
  const auto rms_error = [&](int n) {
    double e = 0;
    for (unsigned seed = 1; seed <= 8; ++seed) {
      std::mt19937 rng(300 + seed);
      const Se3d X = random_x(rng);
      std::vector<Se3d> A = motions_with_angles(spread_angles(n, 0.3, 2.5), rng);
      const std::vector<Se3d> B = eye_motions(A, X, rng, 1e-3, 1e-3);
      Result<HandEyeSolution> s = solve(method_named(GetParam()), A, B);
      if (!s.ok()) ADD_FAILURE() << GetParam() << ": " << s.error().message;
      if (!s.ok()) return 1.0;
      e += std::pow(rotation_error(X, s->X), 2) + std::pow(translation_error(X, s->X), 2);
    }
    return std::sqrt(e / 8);
  };
  const double e10 = rms_error(10), e100 = rms_error(100);
  // zhao-linf minimizes the largest residual: under Gaussian noise the worst of n pairs grows
  // like sqrt(log n), so its error falls more slowly (measured 0.63x from 10 to 100).
  const double factor = GetParam() == "zhao-linf" ? 0.8 : 0.5;
  EXPECT_LT(e100, factor * e10) << GetParam() << ": " << e10 << " -> " << e100;
  EXPECT_LT(e10, 0.05) << GetParam();
}

INSTANTIATE_TEST_SUITE_P(Solvers, EveryMethod, ::testing::ValuesIn(all_methods()),
                         [](const ::testing::TestParamInfo<std::string>& info) {
                           std::string s = info.param;
                           std::replace(s.begin(), s.end(), '-', '_');
                           return s;
                         });

TEST(Solvers, MethodsListTheReviewMethodsOnce) {
  const std::vector<std::string> names = all_methods();
  const std::vector<std::string> expected = {
      "shiu-ahmad",    "park-martin", "chou-kamel", "horaud-dornaika",
      "tsai-lenz",     "daniilidis",  "andreff",    "horaud-nonlinear",
      "heller-global", "zhao-linf",   "ml",         "gradient"};
  EXPECT_EQ(names, expected);
  for (const MethodInfo& m : methods()) {
    EXPECT_FALSE(m.description.empty());
    EXPECT_FALSE(m.paper.empty());
    EXPECT_FALSE(m.section.empty());
  }
}

TEST(Solvers, CallerErrorsThrow) {
  std::mt19937 rng(1);
  std::vector<Se3d> A = motions_with_angles({0.5, 1.0, 1.5}, rng);
  std::vector<Se3d> B = eye_motions(A, random_x(rng), rng);
  B.pop_back();
  EXPECT_THROW((void)solve(Method::kParkMartin, A, B), InvalidArgument);
  EXPECT_THROW((void)relative_motions(A, B), InvalidArgument);
  SolveOptions o;
  o.iterative.seed_method = Method::kMl;
  B = eye_motions(A, random_x(rng), rng);
  EXPECT_THROW((void)ml(A, B, o), InvalidArgument);
  o = SolveOptions{};
  o.ml.sigma_rotation = -1;  // 0 means "estimate from the residuals" (solvers.h)
  EXPECT_THROW((void)ml(A, B, o), InvalidArgument);
}

// Names are parsed once, at the boundary: every Method round-trips through its name, and an
// unknown name is nullopt (parse_method) or the CLI's and Python's InvalidArgument.
TEST(Solvers, MethodNamesRoundTrip) {
  for (const MethodInfo& m : methods()) {
    EXPECT_EQ(m.name, to_string(m.method));
    EXPECT_EQ(parse_method(m.name), m.method) << m.name;
    EXPECT_EQ(method_named(m.name), m.method) << m.name;
  }
  EXPECT_EQ(methods().size(), 12u);
  EXPECT_FALSE(parse_method("no-such-method").has_value());
  EXPECT_FALSE(parse_method("Park-Martin").has_value());  // exact, lower case
  try {
    (void)method_named("no-such-method");
    ADD_FAILURE() << "no throw";
  } catch (const InvalidArgument& e) {
    EXPECT_NE(std::string(e.what()).find("unknown hand-eye method 'no-such-method'; known "
                                         "methods: shiu-ahmad, park-martin"),
              std::string::npos)
        << e.what();
  }
}

TEST(Solvers, RelativeMotionsFromAbsolutePoses) {
  std::mt19937 rng(5);
  const Se3d X = random_x(rng);
  const Se3d W = random_x(rng);
  std::vector<Se3d> P = motions_with_angles(spread_angles(6, 0.2, 2.0), rng), Q;
  for (const Se3d& p : P) Q.push_back(W * p * X);  // Q = W P X
  const MotionPairs c = relative_motions(P, Q, PairMode::kConsecutive);
  ASSERT_EQ(c.A.size(), 5u);
  const MotionPairs all = relative_motions(P, Q, PairMode::kAll);
  ASSERT_EQ(all.A.size(), 15u);
  for (const MotionPairs* m : {&c, &all}) {
    for (std::size_t k = 0; k < m->A.size(); ++k) {
      EXPECT_LE(((m->A[k] * X).matrix() - (X * m->B[k]).matrix()).norm(), 1e-12);
    }
  }
  EXPECT_LE(((P[1].inverse() * P[3]).matrix() - all.A[6].matrix()).norm(), 1e-12);  // (1, 3)
  Result<HandEyeSolution> s = park_martin(c.A, c.B);
  ASSERT_TRUE(s.ok());
  EXPECT_LE(rotation_error(X, s->X), kExact);
  EXPECT_TRUE(relative_motions({P[0]}, {Q[0]}).A.empty());
}

TEST(Solvers, ShiuAhmadSaysWhichFormulationItUsed) {
  std::mt19937 rng(9);
  const Se3d X = random_x(rng);
  std::vector<Se3d> A = motions_with_angles({0.4, 1.1}, rng);
  Result<HandEyeSolution> two = shiu_ahmad(A, eye_motions(A, X, rng));
  ASSERT_TRUE(two.ok());
  ASSERT_FALSE(two->notes.empty());
  EXPECT_NE(two->notes[0].find("9x4"), std::string::npos);
  A = motions_with_angles({0.4, 1.1, 1.6, 0.3}, rng);
  Result<HandEyeSolution> many = shiu_ahmad(A, eye_motions(A, X, rng));
  ASSERT_TRUE(many.ok());
  EXPECT_NE(many->notes[0].find("common R_X"), std::string::npos);
}

// With two noisy motions the joint form must give the paper's answer: (c, s) from the least
// squares of C Y = D (Eq. 8, 9x4, built here independently), and R_X the projection of the
// weighted mean of the two family members.
TEST(Solvers, ShiuAhmadTwoNoisyMotionsMatchThePapersSystem) {
  std::mt19937 rng(21);
  std::normal_distribution<double> noise(0, 0.02);
  const Se3d X = random_x(rng);
  const std::vector<Se3d> A = motions_with_angles({0.7, 1.9}, rng);
  std::vector<Se3d> B = eye_motions(A, X, rng);
  for (Se3d& b : B)
    b = b * Se3d::exp((Vector6d() << noise(rng), noise(rng), noise(rng), 0, 0, 0).finished());
  Eigen::Matrix3d Kc[2], Ks[2], K0[2];
  double w[2];
  for (int i = 0; i < 2; ++i) {
    const Eigen::Vector3d a = A[i].so3().log(), b = B[i].so3().log();
    const Eigen::Vector3d na = a.normalized(), nb = b.normalized();
    const Eigen::Vector3d c = nb.cross(na);
    const Eigen::Matrix3d Rp =
        lie::So3d::exp(std::atan2(c.norm(), nb.dot(na)) * c.normalized()).matrix();
    K0[i] = na * na.transpose() * Rp;
    Kc[i] = (Eigen::Matrix3d::Identity() - na * na.transpose()) * Rp;
    Ks[i] = lie::hat<double>(na) * Rp;
    w[i] = 2 * (1 - std::cos(a.norm()));
  }
  // C Y = D with Y = (c1, s1, c2, s2): vec(Kc1 c1 + Ks1 s1 - Kc2 c2 - Ks2 s2) = vec(K0_2 - K0_1).
  Eigen::Matrix<double, 9, 4> C;
  auto vec = [](const Eigen::Matrix3d& m) {
    return Eigen::Map<const Eigen::Matrix<double, 9, 1>>(m.data());
  };
  C << vec(Kc[0]), vec(Ks[0]), -vec(Kc[1]), -vec(Ks[1]);
  const Eigen::Vector4d y = C.colPivHouseholderQr().solve(vec(K0[1] - K0[0]).eval());
  const Eigen::Matrix3d M1 = K0[0] + y(0) * Kc[0] + y(1) * Ks[0];
  const Eigen::Matrix3d M2 = K0[1] + y(2) * Kc[1] + y(3) * Ks[1];
  const lie::So3d expected = lie::So3d::project((w[0] * M1 + w[1] * M2) / (w[0] + w[1]));
  Result<HandEyeSolution> s = shiu_ahmad(A, B);
  ASSERT_TRUE(s.ok());
  EXPECT_LE(rotation_error(Se3d(expected, Eigen::Vector3d::Zero()),
                           Se3d(s->X.so3(), Eigen::Vector3d::Zero())),
            1e-10);
  EXPECT_GT(rotation_error(X, s->X), 1e-4);  // the noise did act
}

TEST(Solvers, SmallMotionsAreSkippedForAxesButStillWork) {
  std::mt19937 rng(11);
  const Se3d X = random_x(rng);
  std::vector<Se3d> A = motions_with_angles({0.5, 1.2, 2.0, 1e-9, 0.8}, rng);
  const std::vector<Se3d> B = eye_motions(A, X, rng);
  for (const char* m : {"horaud-dornaika", "chou-kamel", "shiu-ahmad", "tsai-lenz"}) {
    Result<HandEyeSolution> s = solve(method_named(m), A, B);
    ASSERT_TRUE(s.ok()) << m;
    EXPECT_LE(rotation_error(X, s->X), kExact) << m;
    EXPECT_LE(translation_error(X, s->X), kExact) << m;
    bool skipped = false;  // solve() appends the covariance's note after the method's
    for (const std::string& n : s->notes)
      skipped = skipped || n.find("skipped 1 of 5") != std::string::npos;
    EXPECT_TRUE(skipped) << m;
  }
}

TEST(Solvers, DaniilidisRecoversXNearHalfTurnsWithPitch) {
  // Relative rotations within 1e-4 rad of pi, where the w >= 0 sign convention alone is
  // fragile; the pitch fixes the sign.
  for (unsigned seed = 1; seed <= 10; ++seed) {
    std::mt19937 rng(400 + seed);
    const Se3d X = random_x(rng);
    std::vector<Se3d> A = motions_with_angles({kPi - 1e-4, kPi - 3e-5, 2.0, 1.0}, rng);
    Result<HandEyeSolution> s = daniilidis(A, eye_motions(A, X, rng));
    ASSERT_TRUE(s.ok()) << s.error().message;
    EXPECT_LE(rotation_error(X, s->X), 1e-8);
    EXPECT_LE(translation_error(X, s->X), 1e-8);
  }
}

}  // namespace
// Tsai-Lenz's Cayley vector is infinite for a half-turn X: without the frame conditioning the
// system is singular there and its error grows as tan(theta_X / 2) nearby.
TEST(Solvers, TsaiLenzHandlesXNearAHalfTurn) {
  std::mt19937 rng(23);
  for (double theta_x : {kPi, kPi - 1e-3, 2.5, 0.3}) {
    const Se3d X(lie::So3d::exp(theta_x * testing::random_unit(rng)),
                 Eigen::Vector3d(0.1, -0.2, 0.3));
    const std::vector<Se3d> A = motions_with_angles(spread_angles(6, 0.3, 2.0), rng);
    Result<HandEyeSolution> s = tsai_lenz(A, eye_motions(A, X, rng));
    ASSERT_TRUE(s.ok()) << theta_x << ": " << s.error().message;
    EXPECT_LE(rotation_error(X, s->X), kExact) << theta_x;
    EXPECT_LE(translation_error(X, s->X), kExact) << theta_x;
    EXPECT_EQ(s->diagnostics.at("frame_conditioned"), theta_x > kPi / 2 ? 1 : 0) << theta_x;
  }
  // Noisy: the error near a half-turn stays that of a well-conditioned X (Park-Martin's scale),
  // also within 0.002 rad of it at 0.02 rad noise, where a single solve can land anywhere.
  double tsai = 0, park = 0;
  for (int trial = 0; trial < 80; ++trial) {
    const double theta_x = trial % 2 ? kPi - 0.002 : kPi - 0.05;
    const double noise = trial % 2 ? 0.02 : 0.01;
    const Se3d X(lie::So3d::exp(theta_x * testing::random_unit(rng)),
                 Eigen::Vector3d(0.1, 0.2, 0.3));
    const std::vector<Se3d> A = motions_with_angles(spread_angles(20, 0.3, 1.5), rng);
    const std::vector<Se3d> B = eye_motions(A, X, rng, noise, noise);
    Result<HandEyeSolution> t = tsai_lenz(A, B), p = park_martin(A, B);
    ASSERT_TRUE(t.ok() && p.ok());
    tsai += std::pow(rotation_error(X, t->X), 2);
    park += std::pow(rotation_error(X, p->X), 2);
    EXPECT_LT(rotation_error(X, t->X), 5 * rotation_error(X, p->X) + 0.01) << trial;
  }
  EXPECT_LT(std::sqrt(tsai / park), 1.5);
}

}  // namespace axxb::solvers
