// Refusals: too few motions, pure translations, parallel axes, too little rotation; and the
// Andreff observability analysis on the same degenerate sets.
#include <gtest/gtest.h>

#include "axxb/solvers/solvers.h"
#include "solver_test_util.h"

namespace axxb::solvers {
namespace {

using lie::Se3d;
using lie::So3d;
using testing::eye_motions;
using testing::random_x;

bool contains(const std::string& s, const std::string& part) {
  return s.find(part) != std::string::npos;
}

std::vector<Se3d> pure_translations() {
  return {Se3d(So3d(), Eigen::Vector3d(0.3, 0, 0)), Se3d(So3d(), Eigen::Vector3d(0, 0.2, 0.1)),
          Se3d(So3d(), Eigen::Vector3d(0.1, -0.1, 0.4))};
}

std::vector<Se3d> single_axis(const Eigen::Vector3d& n) {
  return {Se3d(So3d::exp(0.4 * n), Eigen::Vector3d(0.3, 0, 0.1)),
          Se3d(So3d::exp(1.3 * n), Eigen::Vector3d(0, 0.2, -0.1)),
          Se3d(So3d::exp(-2.2 * n), Eigen::Vector3d(0.1, -0.1, 0.4))};
}

class EveryMethodRefuses : public ::testing::TestWithParam<std::string> {};

TEST_P(EveryMethodRefuses, TooFewMotions) {
  std::mt19937 rng(1);
  const Se3d X = random_x(rng);
  std::vector<Se3d> A = testing::motions_with_angles({0.8}, rng);
  for (std::size_t n : {0, 1}) {
    A.resize(n);
    Result<HandEyeSolution> s = solve(method_named(GetParam()), A, eye_motions(A, X, rng));
    ASSERT_FALSE(s.ok());
    EXPECT_EQ(s.error().code, ErrorCode::kTooFewSamples) << s.error().message;
    EXPECT_TRUE(contains(s.error().message, "at least 2 motions")) << s.error().message;
  }
}

TEST_P(EveryMethodRefuses, PureTranslations) {
  std::mt19937 rng(2);
  const std::vector<Se3d> A = pure_translations();
  Result<HandEyeSolution> s =
      solve(method_named(GetParam()), A, eye_motions(A, random_x(rng), rng));
  ASSERT_FALSE(s.ok());
  EXPECT_EQ(s.error().code, ErrorCode::kDegenerateMotion);
  EXPECT_TRUE(contains(s.error().message, "pure translations")) << s.error().message;
  EXPECT_TRUE(contains(s.error().message, "t_X is not determined")) << s.error().message;
}

TEST_P(EveryMethodRefuses, ParallelRotationAxes) {
  std::mt19937 rng(3);
  const Eigen::Vector3d n = testing::random_unit(rng);
  const std::vector<Se3d> A = single_axis(n);
  Result<HandEyeSolution> s =
      solve(method_named(GetParam()), A, eye_motions(A, random_x(rng), rng));
  ASSERT_FALSE(s.ok());
  EXPECT_EQ(s.error().code, ErrorCode::kDegenerateMotion);
  EXPECT_TRUE(contains(s.error().message, "parallel")) << s.error().message;
  EXPECT_TRUE(contains(s.error().message, "unobservable")) << s.error().message;
}

TEST_P(EveryMethodRefuses, TooLittleRotationForTheNoise) {
  std::mt19937 rng(4);
  const std::vector<Se3d> A = testing::motions_with_angles({1e-3, 2e-3, 1.5e-3, 1e-3}, rng);
  SolveOptions o;
  o.degeneracy.rotation_noise = 1e-2;
  Result<HandEyeSolution> s =
      solve(method_named(GetParam()), A, eye_motions(A, random_x(rng), rng), o);
  ASSERT_FALSE(s.ok());
  EXPECT_EQ(s.error().code, ErrorCode::kDegenerateMotion);
  EXPECT_TRUE(contains(s.error().message, "too little rotation")) << s.error().message;
  // The same motions are fine when the noise is below them. Not for the gradient flow, whose
  // rotational curvature scales as theta^2 ~ 1e-6: it would need pseudo-time ~1e8.
  if (GetParam() == "gradient") return;
  o.degeneracy.rotation_noise = 1e-6;
  EXPECT_TRUE(solve(method_named(GetParam()), A, eye_motions(A, random_x(rng), rng), o).ok())
      << GetParam();
}

std::vector<std::string> names() {
  std::vector<std::string> out;
  for (const MethodInfo& m : methods()) out.push_back(m.name);
  return out;
}

INSTANTIATE_TEST_SUITE_P(Solvers, EveryMethodRefuses, ::testing::ValuesIn(names()),
                         [](const ::testing::TestParamInfo<std::string>& info) {
                           std::string s = info.param;
                           for (char& c : s)
                             if (c == '-') c = '_';
                           return s;
                         });

TEST(CheckMotions, ReportsTheCommonAxis) {
  std::mt19937 rng(5);
  const Eigen::Vector3d n = testing::random_unit(rng);
  const std::vector<Se3d> A = single_axis(n);
  Result<MotionCheck> c = check_motions(A, A);
  ASSERT_FALSE(c.ok());
  // The message names the axis; check_motions on good data reports it as dominant_axis.
  std::vector<Se3d> good = A;
  good.emplace_back(So3d::exp(0.5 * n.unitOrthogonal()), Eigen::Vector3d::Zero());
  Result<MotionCheck> ok = check_motions(good, good);
  ASSERT_TRUE(ok.ok());
  EXPECT_EQ(ok->rotating_motions, 4);
  EXPECT_GT(std::abs(ok->dominant_axis.dot(n)), 0.9);
}

TEST(Observability, GenericMotionsDetermineEverything) {
  std::mt19937 rng(6);
  const std::vector<Se3d> A = testing::motions_with_angles({0.5, 1.0, 2.0}, rng);
  const Observability o = observability(A, eye_motions(A, random_x(rng), rng));
  EXPECT_EQ(o.rotation_nullity, 1);
  EXPECT_EQ(o.rotation_free_dof, 0);
  EXPECT_EQ(o.translation_rank, 3);
  EXPECT_TRUE(o.translation_free_directions.empty());
  EXPECT_FALSE(o.rotation_free_axis.has_value());
  ASSERT_EQ(o.summary.size(), 2u);
  EXPECT_TRUE(contains(o.summary[0], "R_X is determined"));
}

TEST(Observability, PureTranslationsFixRotationOnlyThroughTranslations) {
  std::mt19937 rng(7);
  const std::vector<Se3d> A = pure_translations();
  const Observability o = observability(A, eye_motions(A, random_x(rng), rng));
  EXPECT_EQ(o.rotation_nullity, 9);
  EXPECT_EQ(o.rotation_free_dof, 3);
  EXPECT_EQ(o.translation_direction_rank, 3);
  EXPECT_EQ(o.translation_rank, 0);
  EXPECT_EQ(o.translation_free_directions.size(), 3u);
  EXPECT_TRUE(contains(o.summary[0], "pure translations"));
  EXPECT_TRUE(contains(o.summary[0], "t_A = R_X t_B"));
  EXPECT_TRUE(contains(o.summary[1], "not determined in any direction"));
  // Two translations along one line: too few to fix R_X.
  const std::vector<Se3d> line = {Se3d(So3d(), Eigen::Vector3d(0.3, 0, 0)),
                                  Se3d(So3d(), Eigen::Vector3d(-0.6, 0, 0))};
  const Observability l = observability(line, eye_motions(line, random_x(rng), rng));
  EXPECT_EQ(l.translation_direction_rank, 1);
  EXPECT_TRUE(contains(l.summary[0], "too few"));
}

TEST(Observability, SingleAxisLeavesRotationAboutAndTranslationAlongItFree) {
  std::mt19937 rng(8);
  const Eigen::Vector3d n = testing::random_unit(rng);
  const std::vector<Se3d> A = single_axis(n);
  const Observability o = observability(A, eye_motions(A, random_x(rng), rng));
  EXPECT_EQ(o.rotation_nullity, 3);
  EXPECT_EQ(o.rotation_free_dof, 1);
  ASSERT_TRUE(o.rotation_free_axis.has_value());
  EXPECT_GT(std::abs(o.rotation_free_axis->dot(n)), 1 - 1e-9);
  EXPECT_EQ(o.translation_rank, 2);
  ASSERT_EQ(o.translation_free_directions.size(), 1u);
  EXPECT_GT(std::abs(o.translation_free_directions[0].dot(n)), 1 - 1e-9);
  EXPECT_TRUE(contains(o.summary[0], "not determined"));
  EXPECT_TRUE(contains(o.summary[1], "t_X along"));
  // andreff() refuses with the analysis in its message.
  Result<HandEyeSolution> s = andreff(A, eye_motions(A, random_x(rng), rng));
  ASSERT_FALSE(s.ok());
  EXPECT_TRUE(contains(s.error().message, "Observability"));
  EXPECT_TRUE(contains(s.error().message, "t_X along"));
}

TEST(Observability, AndreffDiagnosticsOnGoodData) {
  std::mt19937 rng(9);
  const Se3d X = random_x(rng);
  const std::vector<Se3d> A = testing::motions_with_angles({0.5, 1.0, 2.0, 0.1}, rng);
  Result<HandEyeSolution> s = andreff(A, eye_motions(A, X, rng));
  ASSERT_TRUE(s.ok());
  EXPECT_EQ(s->diagnostics.at("observability.rotation_nullity"), 1);
  EXPECT_EQ(s->diagnostics.at("observability.translation_rank"), 3);
  EXPECT_LT(s->diagnostics.at("observability.rotation_singular_value_0"), 1e-7);
  EXPECT_GT(s->diagnostics.at("observability.rotation_singular_value_1"), 1e-3);
}

}  // namespace
}  // namespace axxb::solvers
