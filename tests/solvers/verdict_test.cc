// The residual-noise covariance (axxb/solvers/verdict.h, docs/math.md 15) and the verdict of
// solve() / solve_poses() (docs/trust.md): the covariance covers the error on data of known
// noise; degenerate data (motionless, one rotation axis, mm against m, an inverted log) are
// refused at pose noise 0, 1e-5 and 1e-3 naming the problem; good data pass.
#include "axxb/solvers/verdict.h"

#include <gtest/gtest.h>

#include <cstdio>
#include <functional>
#include <random>
#include <string>

#include "axxb/io/pose_io.h"
#include "axxb/solvers/solvers.h"
#include "solver_test_util.h"

namespace axxb::solvers {
namespace {

using lie::Se3d;
using lie::So3d;
using testing::random_unit;
using testing::random_x;

bool has(const std::string& s, const std::string& part) {
  return s.find(part) != std::string::npos;
}

Vector6d noise_vector(std::mt19937& rng, double sr, double st) {
  std::normal_distribution<double> g;
  Vector6d e;
  e << sr * g(rng), sr * g(rng), sr * g(rng), st * g(rng), st * g(rng), st * g(rng);
  return e;
}

// Mahalanobis d2 of the error xi (X_true = X exp(xi)) under the covariance.
double d2(const Se3d& X_true, const HandEyeSolution& s) {
  const Vector6d xi = (s.X.inverse() * X_true).log();
  return xi.dot(s.covariance->ldlt().solve(xi));
}

// 100 seeds of motions with known noise on B: mean d2 per dof in [0.6, 1.67] (a covariance
// 1.67 x too small or too large fails), for a closed-form method and ml (measured: 1.06, 1.26).
TEST(ResidualCovariance, MotionModelCovers) {
  for (const std::string method : {"park-martin", "ml"}) {
    double sum = 0;
    const int seeds = 100;
    for (int seed = 0; seed < seeds; ++seed) {
      std::mt19937 rng(seed);
      const Se3d X = random_x(rng);
      const auto A = testing::motions_with_angles(testing::spread_angles(12, 0.3, 2.0), rng);
      // Unequal sigmas for ml. A closed-form method's covariance is the ml (Cramer-Rao) bound
      // at its answer: it covers the method's error while the method is near-efficient (equal
      // sigmas here: 1.06); with sigma_r = 4 sigma_t park-martin's error is 1.75 x the bound
      // (mean d2 per dof 3.08), which docs/math.md 15 states.
      const bool unequal = method == "ml";
      const auto B = testing::eye_motions(A, X, rng, unequal ? 2e-3 : 1e-3, unequal ? 5e-4 : 1e-3);
      const Result<HandEyeSolution> s = solve(method_named(method), A, B);
      ASSERT_TRUE(s.ok()) << s.error().message;
      ASSERT_TRUE(s->covariance.has_value());
      EXPECT_EQ(s->diagnostics.at("covariance_model"), 0.0);
      sum += d2(X, *s) / 6;
    }
    std::printf("%s: mean d2 per dof %.3f\n", method.c_str(), sum / seeds);
    EXPECT_GT(sum / seeds, 0.6) << method;
    EXPECT_LT(sum / seeds, 1.67) << method;
  }
}

// Pose logs Q_k = W P_k X exp(eta_k), general motion.
struct PoseLogs {
  std::vector<Se3d> P, Q;
  Se3d X;
};

enum class Motion { kGeneral, kStill, kSingleAxis };

PoseLogs pose_logs(std::mt19937& rng, int n, Motion motion, double noise) {
  PoseLogs d;
  d.X = random_x(rng);
  const Se3d W(testing::random_rotation(rng), Eigen::Vector3d(1, -2, 0.5));
  const Se3d P0(testing::random_rotation(rng), Eigen::Vector3d(0.3, 0.2, 0.6));
  std::normal_distribution<double> g;
  for (int k = 0; k < n; ++k) {
    Vector6d xi = Vector6d::Zero();
    if (motion == Motion::kGeneral) xi << 0.5 * random_unit(rng), 0.3 * random_unit(rng);
    if (motion == Motion::kSingleAxis) xi << 0, 0, 1.5 * g(rng), 0.3 * random_unit(rng);
    const Se3d P = P0 * Se3d::exp(xi);
    d.P.push_back(P * Se3d::exp(noise_vector(rng, noise, noise)));
    d.Q.push_back(W * P * d.X * Se3d::exp(noise_vector(rng, noise, noise)));
  }
  return d;
}

// Pose model on all pairs (correlated): the covariance must still cover.
TEST(ResidualCovariance, PoseModelCoversAllPairs) {
  for (const std::string method : {"park-martin", "ml"}) {
    double sum = 0;
    const int seeds = 100;
    for (int seed = 0; seed < seeds; ++seed) {
      std::mt19937 rng(1000 + seed);
      const PoseLogs d = pose_logs(rng, 15, Motion::kGeneral, 1e-3);
      const Result<HandEyeSolution> s = solve_poses(method_named(method), d.P, d.Q, PairMode::kAll);
      ASSERT_TRUE(s.ok()) << s.error().message;
      ASSERT_TRUE(s->covariance.has_value());
      EXPECT_EQ(s->diagnostics.at("covariance_model"), 1.0);
      sum += d2(d.X, *s) / 6;
    }
    std::printf("%s: mean d2 per dof %.3f\n", method.c_str(), sum / seeds);
    EXPECT_GT(sum / seeds, 0.6) << method;
    EXPECT_LT(sum / seeds, 1.67) << method;
  }
}

std::vector<Se3d> usda(const std::string& name) {
  return io::read_pose_file(std::string(AXXB_DATA_DIR) + "/usda_ds1/" + name + ".tum").poses;
}

// data/usda_ds1: with no sigma given, ml whitens by the noise its residuals show (the 1e-3
// default gave 6.05), and the default methods pass their verdict.
TEST(SolveVerdict, UsdaWhitenedRmsNearOneAndDefaultMethodsPass) {
  const std::vector<Se3d> P = usda("hand"), Q = usda("eye");
  const Result<HandEyeSolution> ml = solve_poses(Method::kMl, P, Q, PairMode::kAll);
  ASSERT_TRUE(ml.ok()) << ml.error().message;
  EXPECT_NEAR(ml->diagnostics.at("whitened_rms"), 1.0, 0.05);
  EXPECT_GT(ml->diagnostics.at("estimated_sigma_rotation"), 0);
  for (const std::string method : {"park-martin", "andreff", "daniilidis", "ml"}) {
    const Result<HandEyeSolution> s = solve_poses(method_named(method), P, Q, PairMode::kAll);
    ASSERT_TRUE(s.ok()) << method << ": " << s.error().message;
    EXPECT_TRUE(s->verdict.ok()) << method << ": " << s->verdict.failures();
    EXPECT_GE(s->verdict.checks.size(), 8u);
  }
}

// Exact minimal data: two motions with non-parallel axes (residual 0) pass.
TEST(SolveVerdict, ExactMinimalPasses) {
  std::mt19937 rng(7);
  const Se3d X = random_x(rng);
  const std::vector<Se3d> A = {Se3d(So3d::exp(Eigen::Vector3d(0.8, 0, 0)), {0.1, 0.2, 0.3}),
                               Se3d(So3d::exp(Eigen::Vector3d(0, 0.7, 0.1)), {-0.2, 0.1, 0.4})};
  const auto B = testing::eye_motions(A, X, rng);
  for (const std::string method : {"park-martin", "andreff", "daniilidis", "ml"}) {
    const Result<HandEyeSolution> s = solve(method_named(method), A, B);
    ASSERT_TRUE(s.ok()) << method << ": " << s.error().message;
    EXPECT_TRUE(s->verdict.ok()) << s->verdict.failures();
  }
}

const double kNoise[] = {0, 1e-5, 1e-3};

// A refusal: kNotDetermined from the verdict, or kDegenerateMotion from the methods' own check
// (exact degenerate data never reach the verdict), with the reason in the message.
void expect_refused(const Result<HandEyeSolution>& s, const std::vector<std::string>& reasons,
                    const std::string& what) {
  ASSERT_FALSE(s.ok()) << what << " was answered: verdict " << s->verdict.failures();
  EXPECT_TRUE(s.error().code == ErrorCode::kNotDetermined ||
              s.error().code == ErrorCode::kDegenerateMotion)
      << what << ": " << s.error().message;
  bool named = false;
  for (const std::string& r : reasons) named = named || has(s.error().message, r);
  EXPECT_TRUE(named) << what << ": " << s.error().message;
}

TEST(SolveVerdict, DegenerateCorpusRefused) {
  for (const double noise : kNoise) {
    const std::string at = " at noise " + std::to_string(noise);
    std::mt19937 rng(11);
    PoseLogs d = pose_logs(rng, 30, Motion::kStill, noise);
    expect_refused(solve_poses(Method::kParkMartin, d.P, d.Q, PairMode::kAll),
                   {"excitation", "pure translations", "too little rotation"}, "still" + at);
    d = pose_logs(rng, 30, Motion::kSingleAxis, noise);
    expect_refused(solve_poses(Method::kParkMartin, d.P, d.Q, PairMode::kAll),
                   {"rotation_axes", "parallel"}, "single axis" + at);
    d = pose_logs(rng, 30, Motion::kGeneral, noise);
    PoseLogs mm = d;
    for (Se3d& p : mm.P) p = Se3d(p.so3(), 1000 * p.translation());
    const Result<HandEyeSolution> s = solve_poses(Method::kParkMartin, mm.P, mm.Q, PairMode::kAll);
    expect_refused(s, {"units: "}, "hand in mm" + at);
    if (!s.ok()) {
      EXPECT_TRUE(has(s.error().message, "hand in mm, eye in m")) << s.error().message;
    }
    PoseLogs inv = d;
    for (Se3d& q : inv.Q) q = q.inverse();
    expect_refused(solve_poses(Method::kParkMartin, inv.P, inv.Q, PairMode::kAll),
                   {"conventions: ", "fit_rotation"}, "eye inverted" + at);
  }
}

TEST(SolveVerdict, UsdaEyeInvertedRefusedAndForceAnswers) {
  const std::vector<Se3d> P = usda("hand");
  std::vector<Se3d> Q = usda("eye");
  for (Se3d& q : Q) q = q.inverse();
  const Result<HandEyeSolution> s = solve_poses(Method::kParkMartin, P, Q, PairMode::kAll);
  ASSERT_FALSE(s.ok());
  EXPECT_EQ(s.error().code, ErrorCode::kNotDetermined);
  EXPECT_TRUE(has(s.error().message, "conventions: ")) << s.error().message;
  SolveOptions force;
  force.force = true;
  const Result<HandEyeSolution> f = solve_poses(Method::kParkMartin, P, Q, PairMode::kAll, force);
  ASSERT_TRUE(f.ok());
  EXPECT_FALSE(f->verdict.ok());
}

}  // namespace
}  // namespace axxb::solvers
