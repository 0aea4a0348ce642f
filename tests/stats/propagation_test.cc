// Tests of convolution covariance propagation (axxb/stats/propagation.h; Ma and Chirikjian's
// review, Eq. 52; docs/math.md section 5).
#include "axxb/stats/propagation.h"

#include <gtest/gtest.h>
#include <rapidcheck/gtest.h>

#include <Eigen/Cholesky>
#include <cmath>
#include <cstdio>
#include <random>
#include <vector>

#include "axxb/stats/mean.h"
#include "axxb/stats/random.h"
#include "stats_test_util.h"

namespace axxb::stats {
namespace {

using lie::Se3d;
using testing::gen_int;
using testing::gen_log_real;
using testing::gen_seed;
using testing::pose_distance;
using testing::relative_error;

// With Sigma2 = 0 the product M1 exp(x1) M2 = M1 M2 exp(Ad(M2^-1) x1) exactly, so Eq. 52 is exact:
// the group covariance of the symmetric set {M1 exp(+-x_k) M2} is Ad(M2^-1) S Ad(M2^-1)^T with
// S the second moment of x_k, and the mean is exactly M1 M2. Likewise with Sigma1 = 0. The
// second-order correction vanishes when either covariance is 0.
RC_GTEST_PROP(PropagationProperty, ExactWhenOneFactorIsADelta, ()) {
  std::mt19937_64 rng(*gen_seed());
  // Up to s = 0.25 (rotation stds ~0.3 rad) every residual angle stays below pi/2, so the group
  // mean is unique and never refused even for 2 n = 10 samples.
  const double s = *gen_log_real(1e-3, 0.25);
  const int n = static_cast<int>(*gen_int(5, 30));
  const Se3d M1 = random_pose(rng), M2 = random_pose(rng);
  const Se3Gaussian g(Se3d(), random_wishart_covariance(rng, s));
  std::vector<Se3d> left, right;
  Matrix6d S = Matrix6d::Zero();
  for (int k = 0; k < n; ++k) {
    const Vector6d x = g.sample_tangent(rng);
    S += 2 * x * x.transpose();
    for (const double sign : {1.0, -1.0}) {
      left.push_back(M1 * Se3d::exp(sign * x) * M2);
      right.push_back(M1 * M2 * Se3d::exp(sign * x));
    }
  }
  S /= 2 * n;
  const Matrix6d Z = Matrix6d::Zero();
  const PoseDistribution p1 = convolve_first_order(M1, S, M2, Z);
  const PoseDistribution p2 = convolve_second_order(M1, S, M2, Z);
  const Result<MeanResult> r = mean_and_covariance(left);
  RC_ASSERT(r.ok());
  RC_ASSERT(pose_distance(r->mean, M1 * M2) <= 1e-12);
  RC_ASSERT(relative_error(p1.covariance, r->covariance) <= 1e-11);
  RC_ASSERT((p2.covariance - p1.covariance).norm() <= 1e-15 * p1.covariance.norm());
  RC_ASSERT(pose_distance(p1.mean, M1 * M2) <= 1e-14);

  const PoseDistribution q1 = convolve_first_order(M1, Z, M2, S);
  const PoseDistribution q2 = convolve_second_order(M1, Z, M2, S);
  const Result<MeanResult> rr = mean_and_covariance(right);
  RC_ASSERT(rr.ok());
  RC_ASSERT(relative_error(q1.covariance, rr->covariance) <= 1e-11);
  RC_ASSERT((q2.covariance - q1.covariance).norm() <= 1e-15 * q1.covariance.norm());
}

// The correction is bilinear and symmetric, and expected_ad_squared is E[ad_a^2] for a
// symmetric discrete law with covariance A (checked by enumeration).
RC_GTEST_PROP(PropagationProperty, CorrectionIsBilinearAndMatchesEnumeration, ()) {
  std::mt19937_64 rng(*gen_seed());
  const Matrix6d A = random_spd<6>(rng, 1e-3, 1.0), B = random_spd<6>(rng, 1e-3, 1.0);
  const Matrix6d C = second_order_correction(A, B);
  RC_ASSERT(C == C.transpose());
  const double c = *gen_log_real(1e-2, 1e2);
  RC_ASSERT((second_order_correction(c * A, B) - c * C).norm() <= 1e-13 * c * C.norm());
  RC_ASSERT((second_order_correction(A, c * B) - c * C).norm() <= 1e-13 * c * C.norm());
  const Matrix6d A2 = random_spd<6>(rng, 1e-3, 1.0);
  RC_ASSERT((second_order_correction(A + A2, B) - C - second_order_correction(A2, B)).norm() <=
            1e-13 * C.norm());
  // a takes the values +-sqrt(6) L e_k (L L^T = A) with probability 1/12 each: Cov a = A.
  const Matrix6d L = A.llt().matrixL();
  Matrix6d Ead2 = Matrix6d::Zero();
  for (int k = 0; k < 6; ++k) {
    const Matrix6d ad = lie::ad<double>(Vector6d(std::sqrt(6.0) * L.col(k)));
    Ead2 += (ad * ad) / 6.0;
  }
  RC_ASSERT((expected_ad_squared(A) - Ead2).norm() <= 1e-13 * Ead2.norm());
}

// docs/math.md 6: under isotropic rotational noise B = diag(s^2 I, 0) the rotation block of the
// correction is -(5/12) s^2 A_rr + (s^2/12) tr(A_rr) I (so it keeps A_rr's eigenvectors). By
// hand: sum_ij A_ij hat(e_i) hat(e_j)^T = tr(A) I - A, A'' = A - tr(A) I, B'' = -2 s^2 I.
RC_GTEST_PROP(PropagationProperty, IsotropicRotationNoiseKeepsEigenvectors, ()) {
  std::mt19937_64 rng(*gen_seed());
  const Matrix6d A = random_spd<6>(rng, 1e-4, 1.0);
  const double s = *gen_log_real(1e-3, 1.0);
  Matrix6d B = Matrix6d::Zero();
  B.topLeftCorner<3, 3>() = s * s * Eigen::Matrix3d::Identity();
  const Eigen::Matrix3d Arr = A.topLeftCorner<3, 3>();
  const Eigen::Matrix3d expected =
      s * s * (-5.0 / 12.0 * Arr + Arr.trace() / 12.0 * Eigen::Matrix3d::Identity());
  const Eigen::Matrix3d got = second_order_correction(A, B).topLeftCorner<3, 3>();
  RC_ASSERT((got - expected).norm() <= 1e-14 * s * s * A.norm());
}

// The bilinear part of E[z z^T], z = log^v(exp(a) exp(b)), is exactly the docs/math.md 5 formula:
// with symmetric discrete laws for a and b (covariances s^2 A, s^2 B), enumerated exactly, the
// first-order residual falls as s^4 and the second-order residual as s^6 (the odd moments
// vanish, so the next terms are of degree (2, 4) and (4, 2)).
TEST(Propagation, SecondOrderIsTheExactBilinearTerm) {
  std::mt19937_64 rng(83);
  const Matrix6d A0 = random_wishart_covariance(rng, 1.0), B0 = random_wishart_covariance(rng, 1.0);
  const Matrix6d LA = A0.llt().matrixL(), LB = B0.llt().matrixL();
  std::vector<double> r1, r2;
  for (const double s : {0.08, 0.04, 0.02}) {
    std::vector<Vector6d> as, bs;
    for (int k = 0; k < 6; ++k) {
      for (const double sign : {1.0, -1.0}) {
        as.push_back(sign * s * std::sqrt(6.0) * LA.col(k));
        bs.push_back(sign * s * std::sqrt(6.0) * LB.col(k));
      }
    }
    Matrix6d Ezz = Matrix6d::Zero();
    for (const Vector6d& a : as) {
      for (const Vector6d& b : bs) {
        const Vector6d z = (Se3d::exp(a) * Se3d::exp(b)).log();
        Ezz += z * z.transpose();
      }
    }
    Ezz /= 144.0;
    const Matrix6d A = s * s * A0, B = s * s * B0;
    r1.push_back((Ezz - A - B).norm() / Ezz.norm());
    r2.push_back((Ezz - A - B - second_order_correction(A, B)).norm() / Ezz.norm());
  }
  for (int i = 0; i + 1 < 3; ++i) {
    const double rate1 = r1[i] / r1[i + 1], rate2 = r2[i] / r2[i + 1];
    EXPECT_GT(rate1, 3.0) << "first order shrinks as s^2 (relative)";
    EXPECT_LT(rate1, 5.0);
    EXPECT_GT(rate2, 12.0) << "second order shrinks as s^4 (relative)";
    EXPECT_LT(rate2, 20.0);
  }
  EXPECT_LT(r2[2], 1e-2 * r1[2]);
}

// Monte Carlo agreement at docs/math.md 5's setup (seed 11): m1, m2, Sigma_k = s^2 D C_k D,
// antithetic quadruples (+-x1, +-x2), predictions from the sample covariances of x1 and x2,
// relative Frobenius error against the group covariance of the samples. docs/math.md reports
// first order ~0.23 s^2 and second order ~0.06 s^4 above a sampling floor.
TEST(Propagation, MonteCarloRatesMatchMath5) {
  std::mt19937_64 rng(11);
  Vector6d m1, m2;
  m1 << 0.3, -0.8, 0.5, 0.4, -0.2, 0.7;
  m2 << -0.9, 0.4, 0.6, -0.5, 0.8, 0.3;
  const Se3d M1 = Se3d::exp(m1), M2 = Se3d::exp(m2);
  // C_k once; s scales them (random_wishart_covariance is s^2 D C D with D = diag(1,1,1,.5,.5,.5)).
  const Matrix6d C1 = random_wishart_covariance(rng, 1.0, 0.5);
  const Matrix6d C2 = random_wishart_covariance(rng, 1.0, 0.5);
  constexpr int kQuadruples = 100000;  // 4e5 samples per level
  for (const double s : {0.1, 0.2}) {
    const Se3Gaussian g1(Se3d(), s * s * C1), g2(Se3d(), s * s * C2);
    std::vector<Se3d> H;
    H.reserve(4 * kQuadruples);
    Matrix6d S1 = Matrix6d::Zero(), S2 = Matrix6d::Zero();
    for (int i = 0; i < kQuadruples; ++i) {
      const Vector6d x1 = g1.sample_tangent(rng), x2 = g2.sample_tangent(rng);
      S1 += x1 * x1.transpose();
      S2 += x2 * x2.transpose();
      for (const double e1 : {1.0, -1.0}) {
        const Se3d K1 = M1 * Se3d::exp(e1 * x1);
        for (const double e2 : {1.0, -1.0}) H.push_back(K1 * M2 * Se3d::exp(e2 * x2));
      }
    }
    // The sample means of +-x are exactly 0, so these are the sample covariances.
    S1 /= kQuadruples;
    S2 /= kQuadruples;
    const Result<MeanResult> mc = mean_and_covariance(H);
    ASSERT_TRUE(mc.ok()) << mc.error().message;
    const PoseDistribution p1 = convolve_first_order(M1, S1, M2, S2);
    const PoseDistribution p2 = convolve_second_order(M1, S1, M2, S2);
    const double e1 = relative_error(p1.covariance, mc->covariance);
    const double e2 = relative_error(p2.covariance, mc->covariance);
    const double mean_shift = pose_distance(M1 * M2, mc->mean);
    std::printf(
        "[ MC Eq.52 ] s = %.2f: |log((M1 M2)^-1 M_MC)| = %.2e, first order %.3e (= %.3f s^2),"
        " second order %.3e (= %.3f s^4)\n",
        s, mean_shift, e1, e1 / (s * s), e2, e2 / (s * s * s * s));
    EXPECT_GT(e1, 0.5 * 0.23 * s * s) << "s = " << s;
    EXPECT_LT(e1, 2.0 * 0.23 * s * s) << "s = " << s;
    EXPECT_LT(e2, 0.2 * e1) << "s = " << s;
    EXPECT_LT(mean_shift, 0.1 * s * s * s * s) << "s = " << s;
    // The orderings the review does not use are far off (docs/math.md 5: 0.89 and 0.85).
    const Matrix6d Ad2 = lie::adjoint<double>(M2), Ad1 = lie::adjoint<double>(M1);
    EXPECT_GT(relative_error(Matrix6d(Ad2 * S1 * Ad2.transpose() + S2), mc->covariance), 0.3);
    EXPECT_GT(relative_error(Matrix6d(S1 + Ad1 * S2 * Ad1.transpose()), mc->covariance), 0.3);
  }
}

TEST(Propagation, GaussianConvolutionAndValidation) {
  std::mt19937_64 rng(89);
  const Se3Gaussian g1(random_pose(rng), random_wishart_covariance(rng, 0.1));
  const Se3Gaussian g2(random_pose(rng), random_wishart_covariance(rng, 0.1));
  const Se3Gaussian c1 = convolve(g1, g2, PropagationOrder::kFirst);
  const Se3Gaussian c2 = convolve(g1, g2);
  const PoseDistribution p1 =
      convolve_first_order(g1.mean(), g1.covariance(), g2.mean(), g2.covariance());
  EXPECT_EQ(c1.covariance(), p1.covariance);
  EXPECT_LE(pose_distance(c2.mean(), g1.mean() * g2.mean()), 1e-14);
  EXPECT_GT((c2.covariance() - c1.covariance()).norm(), 0.0);
  Matrix6d bad = Matrix6d::Identity();
  bad(0, 0) = -1;
  EXPECT_THROW((void)convolve_first_order(Se3d(), bad, Se3d(), Matrix6d::Zero()), InvalidArgument);
  Matrix6d asym = Matrix6d::Identity();
  asym(0, 3) = 0.5;
  EXPECT_THROW((void)convolve_second_order(Se3d(), Matrix6d::Zero(), Se3d(), asym),
               InvalidArgument);
  Matrix6d nan = Matrix6d::Identity();
  nan(1, 1) = std::nan("");
  EXPECT_THROW((void)convolve_second_order(Se3d(), nan, Se3d(), nan), InvalidArgument);
}

}  // namespace
}  // namespace axxb::stats
