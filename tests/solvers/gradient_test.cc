// The gradient flow (docs/math.md 13 (l); Ma and Chirikjian's review, Section 3.7): online updates,
// convergence, refusals.
#include <gtest/gtest.h>

#include "axxb/solvers/solvers.h"
#include "solver_test_util.h"

namespace axxb::solvers {
namespace {

using lie::Se3d;

TEST(Gradient, ConvergesFromTheIdentityForRandomX) {
  for (unsigned seed = 1; seed <= 10; ++seed) {
    std::mt19937 rng(500 + seed);
    const Se3d X = testing::random_x(rng);
    const std::vector<Se3d> A =
        testing::motions_with_angles(testing::spread_angles(12, 0.01, 3.0), rng);
    Result<HandEyeSolution> s = gradient(A, testing::eye_motions(A, X, rng));
    ASSERT_TRUE(s.ok()) << s.error().message;
    EXPECT_LE(testing::rotation_error(X, s->X), 1e-9) << "seed " << seed;
    EXPECT_LE(testing::translation_error(X, s->X), 1e-9) << "seed " << seed;
    EXPECT_LE(s->diagnostics.at("gradient_norm"), 1e-12);
    EXPECT_GT(s->diagnostics.at("pseudo_time"), 0);
  }
}

TEST(Gradient, OnlineUpdatesApproachXAsPairsArrive) {
  std::mt19937 rng(7);
  const Se3d X = testing::random_x(rng);
  const std::vector<Se3d> A =
      testing::motions_with_angles(testing::spread_angles(20, 0.2, 2.5), rng);
  const std::vector<Se3d> B = testing::eye_motions(A, X, rng);
  SolveOptions o;
  o.gradient.horizon = 2.0;
  OnlineCalibrator cal(o);
  EXPECT_EQ(cal.gradient_norm(), 0);
  const double start = testing::rotation_error(X, cal.X());
  double after5 = 0;
  for (std::size_t i = 0; i < A.size(); ++i) {
    Result<Se3d> x = cal.add(A[i], B[i]);
    ASSERT_TRUE(x.ok()) << x.error().message;
    if (i == 4) after5 = testing::rotation_error(X, *x);
  }
  const double after20 = testing::rotation_error(X, cal.X());
  EXPECT_EQ(cal.size(), 20u);
  EXPECT_DOUBLE_EQ(cal.time(), 40.0);
  EXPECT_LT(after5, start);
  EXPECT_LT(after20, 1e-3);
  Result<Se3d> x = cal.converge();
  ASSERT_TRUE(x.ok());
  EXPECT_LE(testing::rotation_error(X, *x), 1e-9);
}

TEST(Gradient, NoisyDataConvergesToAStationaryPointNearX) {
  std::mt19937 rng(8);
  const Se3d X = testing::random_x(rng);
  const std::vector<Se3d> A =
      testing::motions_with_angles(testing::spread_angles(50, 0.2, 2.5), rng);
  Result<HandEyeSolution> s = gradient(A, testing::eye_motions(A, X, rng, 1e-3, 1e-3));
  ASSERT_TRUE(s.ok());
  EXPECT_LE(s->diagnostics.at("gradient_norm"), 1e-12);
  EXPECT_LT(testing::rotation_error(X, s->X), 2e-3);
  EXPECT_LT(testing::translation_error(X, s->X), 2e-2);
}

TEST(Gradient, RefusalsAndBadOptions) {
  OnlineCalibrator empty;
  Result<Se3d> none = empty.converge();
  ASSERT_FALSE(none.ok());
  EXPECT_EQ(none.error().code, ErrorCode::kTooFewSamples);
  SolveOptions o;
  o.gradient.rate = 0;
  EXPECT_THROW(OnlineCalibrator{o}, InvalidArgument);
  // A budget too small to converge is reported, not returned as an answer.
  std::mt19937 rng(9);
  const Se3d X = testing::random_x(rng);
  const std::vector<Se3d> A = testing::motions_with_angles({0.5, 1.0, 2.0}, rng);
  o = SolveOptions{};
  o.gradient.max_time = 1e-3;
  o.gradient.horizon = 1e-4;
  Result<HandEyeSolution> s = gradient(A, testing::eye_motions(A, X, rng), o);
  ASSERT_FALSE(s.ok());
  EXPECT_EQ(s.error().code, ErrorCode::kNotConverged);
}

TEST(Gradient, StartsFromTheGivenGuess) {
  std::mt19937 rng(10);
  const Se3d X = testing::random_x(rng);
  const std::vector<Se3d> A = testing::motions_with_angles({0.5, 1.0, 2.0, 2.5}, rng);
  SolveOptions o;
  o.gradient.initial_guess = X;
  OnlineCalibrator cal(o);
  EXPECT_LE(testing::rotation_error(X, cal.X()), 1e-15);
  Result<HandEyeSolution> s = gradient(A, testing::eye_motions(A, X, rng), o);
  ASSERT_TRUE(s.ok());
  EXPECT_LE(testing::rotation_error(X, s->X), 1e-12);
  EXPECT_NE(s->notes.back().find("initial guess"), std::string::npos);
}

}  // namespace
}  // namespace axxb::solvers
