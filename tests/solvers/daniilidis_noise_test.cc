// Regression: daniilidis picked the spurious root of Eq. 28's quadratic (rotation error ~pi,
// |t_X| ~ 100 m) in 5 of 200 noisy trials of bench/solvers_vs_opencv, because the two roots
// were compared at different scales. Same data model as the benchmark: 10 absolute poses with
// rotations in a 0.5 rad ball, eye-pose noise 0.02 rad / 20 mm, all 45 pairs.
#include <gtest/gtest.h>

#include <random>

#include "axxb/solvers/solvers.h"
#include "solver_test_util.h"

namespace axxb::solvers {
namespace {

using lie::Se3d;
using lie::So3d;

TEST(Daniilidis, NoisyAllPairsNeverPickTheSpuriousRoot) {
  std::mt19937 rng(401);
  std::normal_distribution<double> g;
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  const auto ball = [&](double r) {
    Eigen::Vector3d v;
    do v = Eigen::Vector3d(u(rng), u(rng), u(rng));
    while (v.norm() > 1.0);
    return Eigen::Vector3d(r * v);
  };
  for (int trial = 0; trial < 300; ++trial) {
    const Se3d X = testing::random_x(rng), W = testing::random_x(rng);
    const So3d R0 = testing::random_rotation(rng);
    std::vector<Se3d> P, Q;
    for (int i = 0; i < 10; ++i) {
      P.emplace_back(So3d::exp(ball(0.5)) * R0, Eigen::Vector3d(0.5, 0, 0.5) + ball(0.3));
      Vector6d eta;
      for (int k = 0; k < 6; ++k) eta(k) = 0.02 * g(rng);
      Q.push_back(W * P.back() * X * Se3d::exp(eta));
    }
    const MotionPairs m = relative_motions(P, Q, PairMode::kAll);
    const Result<HandEyeSolution> d = daniilidis(m.A, m.B), pm = park_martin(m.A, m.B);
    ASSERT_TRUE(d.ok() && pm.ok()) << trial;
    const double e = testing::rotation_error(X, d->X), e_pm = testing::rotation_error(X, pm->X);
    // The RMS error here is ~0.035 rad (OpenCV's DANIILIDIS and park-martin alike).
    EXPECT_LE(e, 0.2) << "trial " << trial << ": park-martin " << e_pm;
  }
}

}  // namespace
}  // namespace axxb::solvers
