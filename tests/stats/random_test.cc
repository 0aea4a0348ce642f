// Tests of the seeded samplers and random distributions (axxb/stats/sampling.h, random.h).
#include "axxb/stats/random.h"

#include <gtest/gtest.h>
#include <rapidcheck/gtest.h>

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

#include "axxb/stats/sampling.h"
#include "stats_test_util.h"

namespace axxb::stats {
namespace {

using lie::Se3d;
using lie::So3d;
using testing::gen_log_real;
using testing::gen_seed;

// Kolmogorov-Smirnov statistic sup |F_n - F| of a sample against a continuous CDF.
template <typename Cdf>
double ks_statistic(std::vector<double> x, Cdf F) {
  std::sort(x.begin(), x.end());
  const double n = static_cast<double>(x.size());
  double d = 0;
  for (std::size_t i = 0; i < x.size(); ++i) {
    const double f = F(x[i]);
    d = std::max({d, (i + 1) / n - f, f - i / n});
  }
  return d;
}

// Critical value of sqrt(n) D_n at level 1e-4 (Kolmogorov distribution): 2.0 (vs 1.63 at 1 %).
constexpr double kKsCritical = 2.0;

TEST(Sampling, UniformOpenIntervalAndNormalMoments) {
  std::mt19937_64 rng(61);
  constexpr int kN = 200000;
  double s1 = 0, s2 = 0, s3 = 0, s4 = 0, umin = 1, umax = 0;
  std::vector<double> u(kN), z(kN);
  for (int i = 0; i < kN; ++i) {
    u[i] = uniform01(rng);
    umin = std::min(umin, u[i]);
    umax = std::max(umax, u[i]);
    z[i] = standard_normal(rng);
    s1 += z[i];
    s2 += z[i] * z[i];
    s3 += z[i] * z[i] * z[i];
    s4 += z[i] * z[i] * z[i] * z[i];
  }
  EXPECT_GT(umin, 0.0);
  EXPECT_LT(umax, 1.0);
  EXPECT_LT(std::sqrt(kN) * ks_statistic(u, [](double x) { return x; }), kKsCritical);
  EXPECT_LT(std::sqrt(kN) *
                ks_statistic(z, [](double x) { return 0.5 * std::erfc(-x / std::sqrt(2.0)); }),
            kKsCritical);
  // Moments within 5 standard errors: Var(z) = 1, Var(z^2) = 2, Var(z^3) = 15, Var(z^4) = 96.
  EXPECT_NEAR(s1 / kN, 0.0, 5 * std::sqrt(1.0 / kN));
  EXPECT_NEAR(s2 / kN, 1.0, 5 * std::sqrt(2.0 / kN));
  EXPECT_NEAR(s3 / kN, 0.0, 5 * std::sqrt(15.0 / kN));
  EXPECT_NEAR(s4 / kN, 3.0, 5 * std::sqrt(96.0 / kN));
  EXPECT_THROW((void)uniform(rng, 1.0, 0.0), InvalidArgument);
}

// Uniform SO(3) (Shoemake): the angle has density (1 - cos th)/pi, CDF (th - sin th)/pi; the
// axis is uniform on the sphere (its z component uniform on [-1, 1]); E[R] = 0 and
// E[R (x) R] gives E[R_ij^2] = 1/3 for Haar measure.
TEST(Sampling, UniformRotationsAreHaarDistributed) {
  std::mt19937_64 rng(67);
  constexpr int kN = 100000;
  std::vector<double> angle(kN), axis_z(kN);
  Eigen::Matrix3d mean = Eigen::Matrix3d::Zero(), second = Eigen::Matrix3d::Zero();
  for (int i = 0; i < kN; ++i) {
    const So3d R = uniform_rotation(rng);
    EXPECT_LE((R.matrix().transpose() * R.matrix() - Eigen::Matrix3d::Identity()).norm(), 1e-14);
    const Eigen::Vector3d w = R.log();
    angle[i] = w.norm();
    axis_z[i] = w.z() / w.norm();
    mean += R.matrix();
    second += R.matrix().cwiseAbs2();
  }
  EXPECT_LT(std::sqrt(kN) * ks_statistic(angle, [](double t) { return (t - std::sin(t)) / kPi; }),
            kKsCritical);
  EXPECT_LT(std::sqrt(kN) * ks_statistic(axis_z, [](double c) { return 0.5 * (c + 1); }),
            kKsCritical);
  // Each entry has variance 1/3 (so its mean has standard error sqrt(1/(3n))).
  EXPECT_LT((mean / kN).cwiseAbs().maxCoeff(), 5 * std::sqrt(1.0 / (3.0 * kN)));
  // Var(R_ij^2) = E R^4 - 1/9 = 1/5 - 1/9 (E R_ij^4 = 1/5 for a coordinate of a uniform S^2 point).
  EXPECT_LT((second / kN - Eigen::Matrix3d::Constant(1.0 / 3)).cwiseAbs().maxCoeff(),
            5 * std::sqrt((0.2 - 1.0 / 9) / kN));
  // A clearly non-uniform law fails the same angle test (the test can fail).
  std::vector<double> biased(kN);
  for (int i = 0; i < kN; ++i) biased[i] = std::min(kPi, 1.05 * angle[i]);
  EXPECT_GT(std::sqrt(kN) * ks_statistic(biased, [](double t) { return (t - std::sin(t)) / kPi; }),
            kKsCritical);
}

TEST(Sampling, ReproducibleAcrossEngines) {
  std::mt19937_64 a(5), b(5);
  for (int i = 0; i < 100; ++i) EXPECT_EQ(standard_normal(a), standard_normal(b));
  std::mt19937 c(5), d(5);
  EXPECT_EQ(uniform_rotation(c).matrix(), uniform_rotation(d).matrix());
  std::minstd_rand e(5), f(5);  // range [1, 2^31 - 2]: the generate_canonical path
  EXPECT_EQ(uniform01(e), uniform01(f));
  const double u = uniform01(e);
  EXPECT_GT(u, 0.0);
  EXPECT_LT(u, 1.0);
}

RC_GTEST_PROP(RandomProperty, RandomSpdHasEigenvaluesInRange, ()) {
  std::mt19937_64 rng(*gen_seed());
  const double lo = *gen_log_real(1e-8, 1.0);
  const double hi = lo * *gen_log_real(1.0, 1e6);
  const Matrix6d S = random_spd<6>(rng, lo, hi);
  RC_ASSERT(S == S.transpose());
  const Vector6d ev = Eigen::SelfAdjointEigenSolver<Matrix6d>(S).eigenvalues();
  RC_ASSERT(ev(0) >= lo * (1 - 1e-9));
  RC_ASSERT(ev(5) <= hi * (1 + 1e-9));
  (void)Se3Gaussian(Se3d(), S);  // accepted as a covariance
  const Eigen::Matrix3d Q = random_orthogonal<3>(rng);
  RC_ASSERT((Q.transpose() * Q - Eigen::Matrix3d::Identity()).norm() <= 1e-14);
}

RC_GTEST_PROP(RandomProperty, PrincipalCovarianceHasTheGivenAxes, ()) {
  std::mt19937_64 rng(*gen_seed());
  Eigen::Vector3d stds;
  for (int i = 0; i < 3; ++i) stds(i) = *gen_log_real(1e-4, 1.0);
  const So3d P = uniform_rotation(rng);
  const Eigen::Matrix3d S = principal_covariance(stds, P);
  for (int i = 0; i < 3; ++i) {
    const Eigen::Vector3d axis = P.matrix().col(i);
    RC_ASSERT((S * axis - stds(i) * stds(i) * axis).norm() <= 1e-14);
  }
  const Matrix6d S6 = pose_covariance(stds, P, 2 * stds, P.inverse());
  RC_ASSERT((S6.topRightCorner<3, 3>().norm() == 0.0));
  RC_ASSERT(
      ((S6.bottomRightCorner<3, 3>() - principal_covariance(2 * stds, P.inverse())).norm() == 0.0));
  const Se3Gaussian g = random_anisotropic_gaussian(rng, Se3d(), stds, 2 * stds);
  const Vector6d ev = Eigen::SelfAdjointEigenSolver<Matrix6d>(g.covariance()).eigenvalues();
  Vector6d expected;
  expected << stds.array().square(), (2 * stds).array().square();
  std::sort(expected.data(), expected.data() + 6);
  RC_ASSERT((ev - expected).norm() <= 1e-12 * expected.norm());
}

TEST(Random, PosesAndScrews) {
  std::mt19937_64 rng(71);
  for (int i = 0; i < 100; ++i) {
    const Se3d H = random_pose_with_screw(rng, 0.8, 0.3);
    const Vector6d x = H.log();
    EXPECT_NEAR(x.head<3>().norm(), 0.8, 1e-14);
    EXPECT_NEAR(x.tail<3>().norm(), 0.3, 1e-14);
    EXPECT_NEAR(random_rotation_with_angle(rng, 2.0).angle(), 2.0, 1e-14);
  }
  EXPECT_EQ(random_pose(rng, 0.0).translation(), Eigen::Vector3d::Zero());
  EXPECT_THROW((void)random_pose(rng, -1.0), InvalidArgument);
  EXPECT_THROW((void)random_spd<3>(rng, 0.0, 1.0), InvalidArgument);
  EXPECT_THROW((void)random_wishart_covariance(rng, 0.0), InvalidArgument);
  EXPECT_THROW((void)principal_covariance(Eigen::Vector3d(1, 0, 1), So3d()), InvalidArgument);
}

// docs/math.md 5's covariance generator: E[C] = I + 0.2 I, so E[Sigma] = 1.2 s^2 D^2.
TEST(Random, WishartCovarianceHasTheDocumentedMean) {
  std::mt19937_64 rng(73);
  Matrix6d sum = Matrix6d::Zero();
  constexpr int kN = 20000;
  for (int i = 0; i < kN; ++i) sum += random_wishart_covariance(rng, 0.1, 0.5);
  Vector6d d2;
  d2 << 1, 1, 1, 0.25, 0.25, 0.25;
  const Matrix6d expected = 1.2 * 0.01 * Matrix6d(d2.asDiagonal());
  // Var(C_ij) = (1 + delta_ij)/6 for L L^T/6 with L N(0, 1) 6x6.
  EXPECT_LT((sum / kN - expected).cwiseAbs().maxCoeff(), 5 * 0.01 * std::sqrt(2.0 / 6 / kN));
}

// Mixtures: component frequencies follow the weights; the density is the weighted sum.
TEST(Random, MixtureSamplesAndDensity) {
  std::mt19937_64 rng(79);
  const std::vector<Se3Gaussian> comps = {
      Se3Gaussian(random_pose(rng), random_spd<6>(rng, 1e-3, 1e-2)),
      Se3Gaussian(random_pose(rng), random_spd<6>(rng, 1e-3, 1e-2)),
      Se3Gaussian(random_pose(rng), random_spd<6>(rng, 1e-3, 1e-2))};
  const Se3GaussianMixture mix({1.0, 2.0, 1.0}, comps);
  EXPECT_DOUBLE_EQ(mix.weights()[1], 0.5);
  constexpr int kN = 40000;
  std::vector<int> count(3, 0);
  for (int i = 0; i < kN; ++i) ++count[mix.sample_component(rng)];
  for (int k = 0; k < 3; ++k) {
    const double p = mix.weights()[k];
    EXPECT_NEAR(count[k] / double(kN), p, 5 * std::sqrt(p * (1 - p) / kN)) << k;
  }
  const Se3d H = mix.sample(rng);
  double expected = 0;
  for (int k = 0; k < 3; ++k) expected += mix.weights()[k] * comps[k].density(H);
  EXPECT_DOUBLE_EQ(mix.density(H), expected);
  EXPECT_GT(mix.exact_density(H), 0.0);
  // Samples of a well-separated mixture lie near one of the component means.
  for (int i = 0; i < 100; ++i) {
    const Se3d S = mix.sample(rng);
    double best = 1e9;
    for (const Se3Gaussian& c : comps) best = std::min(best, c.mahalanobis_squared(S));
    EXPECT_LT(best, 60.0);
  }
  EXPECT_THROW(Se3GaussianMixture({1.0}, comps), InvalidArgument);
  EXPECT_THROW(Se3GaussianMixture({1.0, -1.0, 1.0}, comps), InvalidArgument);
  EXPECT_THROW(Se3GaussianMixture({0.0, 0.0, 0.0}, comps), InvalidArgument);
  EXPECT_THROW(Se3GaussianMixture({}, {}), InvalidArgument);
  const So3GaussianMixture m3({1.0}, {So3Gaussian(So3d(), 0.01 * Eigen::Matrix3d::Identity())});
  EXPECT_LT(m3.sample(rng).angle(), 1.0);
}

}  // namespace
}  // namespace axxb::stats
