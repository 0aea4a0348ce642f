// ml: covariance against Monte Carlo, robust loss against outliers, the SE(3) manifold.
#include <ceres/manifold_test_utils.h>
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "axxb/solvers/solvers.h"
#include "ceres_support.h"
#include "solver_test_util.h"

namespace axxb::solvers {
namespace {

using lie::Se3d;

TEST(Se3RightManifold, SatisfiesCeresManifoldInvariants) {
  using namespace ceres;  // NOLINT: the Ceres macro names its matchers unqualified
  std::mt19937 rng(1);
  const ceres_support::Se3RightManifold manifold;
  for (int k = 0; k < 10; ++k) {
    double x[7], y[7];
    ceres_support::to_parameters(testing::random_x(rng), x);
    ceres_support::to_parameters(testing::random_x(rng), y);
    Vector delta(6);
    std::normal_distribution<double> g;
    for (int i = 0; i < 6; ++i) delta(i) = 0.3 * g(rng);
    const Vector xv = Eigen::Map<const Eigen::Matrix<double, 7, 1>>(x);
    const Vector yv = Eigen::Map<const Eigen::Matrix<double, 7, 1>>(y);
    EXPECT_THAT_MANIFOLD_INVARIANTS_HOLD(manifold, xv, delta, yv, 1e-9);
  }
}

TEST(Se3RightManifold, PlusIsRightMultiplicationByExp) {
  std::mt19937 rng(2);
  const Se3d X = testing::random_x(rng);
  Vector6d xi;
  xi << 0.3, -0.2, 0.5, 0.1, 0.7, -0.4;
  double x[7], out[7];
  ceres_support::to_parameters(X, x);
  ceres_support::Se3RightManifold().Plus(x, xi.data(), out);
  EXPECT_LE((ceres_support::from_parameters(out).matrix() - (X * Se3d::exp(xi)).matrix()).norm(),
            1e-14);
}

TEST(Ml, CovarianceMatchesMonteCarloSpread) {
  // 12 motions, noise sigma_r = 2e-3 rad, sigma_t = 2e-3 on B, 400 trials. The Monte Carlo
  // covariance of xi = log(X_est^-1 X_true) must match ml's covariance (the same in every
  // trial to first order): each diagonal entry within 25% (the sampling error of a variance
  // from 400 draws is ~7%), and the whole matrix within 20% in Frobenius norm.
  std::mt19937 rng(3);
  const Se3d X = testing::random_x(rng);
  const std::vector<Se3d> A =
      testing::motions_with_angles(testing::spread_angles(12, 0.3, 2.8), rng);
  SolveOptions o;
  o.ml.sigma_rotation = 2e-3;
  o.ml.sigma_translation = 2e-3;
  Matrix6d mc = Matrix6d::Zero(), predicted = Matrix6d::Zero();
  constexpr int kTrials = 400;
  for (int k = 0; k < kTrials; ++k) {
    const std::vector<Se3d> B =
        testing::eye_motions(A, X, rng, o.ml.sigma_rotation, o.ml.sigma_translation);
    Result<HandEyeSolution> s = ml(A, B, o);
    ASSERT_TRUE(s.ok()) << s.error().message;
    ASSERT_TRUE(s->covariance.has_value());
    const Vector6d xi = (s->X.inverse() * X).log();
    mc += xi * xi.transpose() / kTrials;
    predicted += *s->covariance / kTrials;
  }
  for (int i = 0; i < 6; ++i) {
    EXPECT_NEAR(mc(i, i) / predicted(i, i), 1.0, 0.25) << "entry " << i;
  }
  EXPECT_LE((mc - predicted).norm() / predicted.norm(), 0.2);
}

TEST(Ml, BeatsTheSeedUnderNoiseAndReportsWhitenedRms) {
  std::mt19937 rng(4);
  double e_seed = 0, e_ml = 0;
  for (int k = 0; k < 20; ++k) {
    const Se3d X = testing::random_x(rng);
    const std::vector<Se3d> A =
        testing::motions_with_angles(testing::spread_angles(30, 0.2, 2.5), rng);
    const std::vector<Se3d> B = testing::eye_motions(A, X, rng, 1e-3, 1e-3);
    Result<HandEyeSolution> s = ml(A, B), p = park_martin(A, B);
    ASSERT_TRUE(s.ok() && p.ok());
    e_ml += std::pow(testing::rotation_error(X, s->X), 2);
    e_seed += std::pow(testing::rotation_error(X, p->X), 2);
    EXPECT_NEAR(s->diagnostics.at("whitened_rms"), 1.0, 0.25);
  }
  EXPECT_LT(e_ml, e_seed);
}

TEST(Ml, RobustLossRejectsOutliers) {
  std::mt19937 rng(5);
  const Se3d X = testing::random_x(rng);
  const std::vector<Se3d> A =
      testing::motions_with_angles(testing::spread_angles(40, 0.2, 2.5), rng);
  std::vector<Se3d> B = testing::eye_motions(A, X, rng, 1e-3, 1e-3);
  for (int i = 0; i < 40; i += 8)
    B[i] = B[i] * Se3d::exp((Vector6d() << 0.2, 0, 0, 0.1, 0, 0).finished());
  SolveOptions o;
  o.iterative.seed_method = Method::kAndreff;
  Result<HandEyeSolution> plain = ml(A, B, o);
  o.ml.loss = RobustLoss::kCauchy;
  Result<HandEyeSolution> robust = ml(A, B, o);
  ASSERT_TRUE(plain.ok() && robust.ok());
  EXPECT_LT(testing::rotation_error(X, robust->X), 2e-3);
  EXPECT_LT(testing::rotation_error(X, robust->X), 0.2 * testing::rotation_error(X, plain->X));
  EXPECT_FALSE(robust->notes.empty());
}

}  // namespace
}  // namespace axxb::solvers
