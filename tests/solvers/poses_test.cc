// solve_poses: park-martin on all pairs without forming them must equal the motion path, and
// ml on the pose model must be exact on exact data and efficient (covariance calibrated) on
// noisy data.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "axxb/solvers/solvers.h"
#include "solver_test_util.h"

namespace axxb::solvers {
namespace {

using lie::Se3d;
using lie::So3d;
using testing::random_rotation;
using testing::random_x;
using testing::rotation_error;
using testing::translation_error;

struct PoseLogs {
  Se3d X, W;
  std::vector<Se3d> P, Q;
};

// Hand poses spread over about 1 rad about every axis; Q_i = W P_i X exp(eta_i).
PoseLogs make_logs(std::size_t n, double sr, double st, std::mt19937& rng) {
  std::uniform_real_distribution<double> u(-1, 1);
  std::normal_distribution<double> g;
  PoseLogs L;
  L.X = random_x(rng);
  L.W = Se3d(random_rotation(rng), Eigen::Vector3d(u(rng), u(rng), u(rng)));
  const So3d R0 = random_rotation(rng);
  for (std::size_t i = 0; i < n; ++i) {
    const Eigen::Vector3d w(0.6 * u(rng), 0.6 * u(rng), 0.6 * u(rng));
    L.P.emplace_back(So3d::exp(w) * R0,
                     Eigen::Vector3d(0.5 + 0.3 * u(rng), 0.3 * u(rng), 0.5 + 0.3 * u(rng)));
    Vector6d eta;
    eta << sr * g(rng), sr * g(rng), sr * g(rng), st * g(rng), st * g(rng), st * g(rng);
    L.Q.push_back(L.W * L.P.back() * L.X * Se3d::exp(eta));
  }
  return L;
}

TEST(SolvePoses, ParkMartinAllPairsEqualsTheMotionPath) {
  std::mt19937 rng(31);
  for (double s : {0.0, 0.01}) {
    const PoseLogs L = make_logs(40, s, s, rng);
    const MotionPairs m = relative_motions(L.P, L.Q, PairMode::kAll);
    Result<HandEyeSolution> direct = park_martin(m.A, m.B);
    Result<HandEyeSolution> fused = solve_poses(Method::kParkMartin, L.P, L.Q, PairMode::kAll);
    ASSERT_TRUE(direct.ok() && fused.ok());
    EXPECT_LE(rotation_error(direct->X, fused->X), 1e-12) << s;
    EXPECT_LE((direct->X.translation() - fused->X.translation()).norm(), 1e-12) << s;
    for (const char* key :
         {"rotation_residual_rms", "translation_residual_rms", "m_singular_value_ratio"}) {
      const double a = direct->diagnostics.at(key), b = fused->diagnostics.at(key);
      EXPECT_NEAR(a, b, 1e-9 * std::max(1.0, std::abs(a)) + 1e-14) << key << " at s = " << s;
    }
    if (s == 0) {
      EXPECT_LE(rotation_error(L.X, fused->X), 1e-12);
    }
  }
}

TEST(SolvePoses, EveryMethodIsExactOnExactPoses) {
  std::mt19937 rng(32);
  const PoseLogs L = make_logs(12, 0, 0, rng);
  for (const MethodInfo& m : methods()) {
    for (PairMode mode : {PairMode::kConsecutive, PairMode::kAll}) {
      Result<HandEyeSolution> s = solve_poses(m.method, L.P, L.Q, mode);
      ASSERT_TRUE(s.ok()) << m.name << ": " << s.error().message;
      EXPECT_LE(rotation_error(L.X, s->X), 1e-9) << m.name;
      EXPECT_LE(translation_error(L.X, s->X), 1e-9) << m.name;
    }
  }
}

// ml on the pose model is the MLE of this noise: its errors are below Park-Martin's, and its
// covariance (W marginalized) is calibrated: E[e^T C^-1 e] = 6 for e = log(X_est^-1 X_true).
TEST(SolvePoses, PoseModelMlIsEfficientAndItsCovarianceCalibrated) {
  std::mt19937 rng(33);
  const double s = 0.01;
  SolveOptions o;
  o.ml.sigma_rotation = s;
  o.ml.sigma_translation = s;
  double nees = 0, ml_rot = 0, park_rot = 0;
  const int trials = 60;
  for (int k = 0; k < trials; ++k) {
    const PoseLogs L = make_logs(15, s, s, rng);
    Result<HandEyeSolution> ml = solve_poses(Method::kMl, L.P, L.Q, PairMode::kAll, o);
    Result<HandEyeSolution> park = solve_poses(Method::kParkMartin, L.P, L.Q, PairMode::kAll, o);
    ASSERT_TRUE(ml.ok() && park.ok() && ml->covariance);
    const Vector6d e = (ml->X.inverse() * L.X).log();
    nees += e.dot(ml->covariance->ldlt().solve(e));
    ml_rot += std::pow(rotation_error(L.X, ml->X), 2);
    park_rot += std::pow(rotation_error(L.X, park->X), 2);
    EXPECT_NEAR(ml->diagnostics.at("whitened_rms"), 1.0, 0.35);
  }
  nees /= trials;
  EXPECT_GT(nees, 6 * 0.75);
  EXPECT_LT(nees, 6 * 1.3);
  EXPECT_LT(ml_rot, park_rot);
}

TEST(SolvePoses, DegeneratePosesAreRefusedWithTheReason) {
  std::mt19937 rng(34);
  PoseLogs L = make_logs(10, 0, 0, rng);
  // Every hand pose rotated about one axis: R_X about it and t_X along it are unobservable.
  for (std::size_t i = 0; i < L.P.size(); ++i) {
    L.P[i] = Se3d(So3d::exp(Eigen::Vector3d(0, 0, 0.2 * static_cast<double>(i))),
                  Eigen::Vector3d(0.1 * static_cast<double>(i), 0.3, 0.0));
    L.Q[i] = L.W * L.P[i] * L.X;
  }
  for (const char* m : {"park-martin", "ml"}) {
    Result<HandEyeSolution> s = solve_poses(method_named(m), L.P, L.Q, PairMode::kAll);
    ASSERT_FALSE(s.ok()) << m;
    EXPECT_EQ(s.error().code, ErrorCode::kDegenerateMotion) << m;
    EXPECT_NE(s.error().message.find("parallel"), std::string::npos) << s.error().message;
  }
  Result<HandEyeSolution> one =
      solve_poses(Method::kParkMartin, {L.P[0]}, {L.Q[0]}, PairMode::kAll);
  ASSERT_FALSE(one.ok());
  EXPECT_EQ(one.error().code, ErrorCode::kTooFewSamples);
  EXPECT_THROW((void)solve_poses(Method::kParkMartin, L.P, {L.Q[0]}, PairMode::kAll),
               InvalidArgument);
}

}  // namespace
}  // namespace axxb::solvers
