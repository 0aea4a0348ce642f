// Tests of the Gaussians on SO(3) and SE(3) (axxb/stats/gaussian.h; Ma and Chirikjian's review,
// Section 3.8.1).
#include "axxb/stats/gaussian.h"

#include <gtest/gtest.h>
#include <rapidcheck/gtest.h>

#include <Eigen/Cholesky>
#include <cmath>
#include <random>
#include <vector>

#include "axxb/stats/mean.h"
#include "axxb/stats/random.h"
#include "stats_test_util.h"

namespace axxb::stats {
namespace {

using lie::Se3d;
using lie::So3d;
using testing::gen_log_real;
using testing::gen_real;
using testing::gen_seed;
using testing::pose_distance;

constexpr double kLog2Pi = 1.8378770664093454836;

// The Euclidean Gaussian log N(x; 0, Sigma), computed independently (LDLT, log-determinant).
template <int N>
double euclidean_log_density(const Eigen::Matrix<double, N, 1>& x,
                             const Eigen::Matrix<double, N, N>& Sigma) {
  const Eigen::LDLT<Eigen::Matrix<double, N, N>> ldlt(Sigma);
  const double F = x.dot(ldlt.solve(x));
  const double logdet = ldlt.vectorD().array().log().sum();
  return -0.5 * F - 0.5 * N * kLog2Pi - 0.5 * logdet;
}

// In exponential coordinates the review's density is exactly the Euclidean Gaussian:
// log rho(M exp(x)) = log N(x; 0, Sigma) for |omega| < pi, for SE(3) and SO(3).
RC_GTEST_PROP(GaussianProperty, LogDensityIsEuclideanInExponentialCoordinates, ()) {
  const std::uint64_t seed = *gen_seed();
  std::mt19937_64 rng(seed);
  const double lo = *gen_log_real(1e-6, 1.0);
  const Matrix6d Sigma = random_spd<6>(rng, lo * lo, lo);
  const Se3Gaussian g(random_pose(rng), Sigma);
  Vector6d x = g.sample_tangent(rng);
  if (x.head<3>().norm() >= 3.0) x.head<3>() *= 3.0 / x.head<3>().norm();
  const Se3d H = g.mean() * Se3d::exp(x);
  const double expected = euclidean_log_density<6>(x, Sigma);
  RC_ASSERT(std::abs(g.log_density(H) - expected) <= 1e-8 * (1 + std::abs(expected)));
  RC_ASSERT(std::abs(g.tangent_log_density(x) - expected) <= 1e-9 * (1 + std::abs(expected)));
  RC_ASSERT((g.deviation(H) - x).norm() <= 1e-10 * (1 + x.norm()));
  RC_ASSERT(std::abs(std::log(g.density(H)) - g.log_density(H)) <= 1e-9 * (1 + std::abs(expected)));

  const So3Gaussian r(uniform_rotation(rng), Sigma.topLeftCorner<3, 3>());
  const Eigen::Vector3d w = x.head<3>();
  const So3d R = r.mean() * So3d::exp(w);
  const double expected3 = euclidean_log_density<3>(w, r.covariance());
  RC_ASSERT(std::abs(r.log_density(R) - expected3) <= 1e-8 * (1 + std::abs(expected3)));
  // exact = review - log j(theta) (principal preimage only).
  const double exact3 = r.log_density(R) - std::log(so3_jacobian_determinant(w.norm()));
  RC_ASSERT(std::abs(r.exact_log_density(R) - exact3) <= 1e-9 * (1 + std::abs(exact3)));
  const double exact6 = g.log_density(H) - 2 * std::log(so3_jacobian_determinant(w.norm()));
  RC_ASSERT(std::abs(g.exact_log_density(H) - exact6) <= 1e-8 * (1 + std::abs(exact6)));
}

TEST(Gaussian, JacobianDeterminantMatchesTheMatrixDeterminant) {
  for (const double theta : {0.0, 1e-9, 1e-5, 1e-4, 0.01, 0.5, 1.0, 2.0, 3.0, kPi, 4.0, 6.0}) {
    const Eigen::Vector3d w = theta * Eigen::Vector3d(0.36, 0.48, 0.8);
    EXPECT_NEAR(so3_jacobian_determinant(theta), lie::left_jacobian<double>(w).determinant(), 1e-14)
        << theta;
    const Vector6d xi = (Vector6d() << w, 0.3, -0.2, 0.9).finished();
    EXPECT_NEAR(so3_jacobian_determinant(theta) * so3_jacobian_determinant(theta),
                lie::se3_left_jacobian<double>(xi).determinant(), 1e-13)
        << theta;
  }
}

TEST(Gaussian, RejectsInvalidCovariance) {
  Matrix6d S = Matrix6d::Identity();
  S(0, 1) = 0.1;  // not symmetric
  EXPECT_THROW(Se3Gaussian(Se3d(), S), InvalidArgument);
  EXPECT_THROW(Se3Gaussian(Se3d(), Matrix6d::Zero()), InvalidArgument);
  Matrix6d D = Matrix6d::Identity();
  D(5, 5) = -1e-9;  // indefinite
  EXPECT_THROW(Se3Gaussian(Se3d(), D), InvalidArgument);
  D(5, 5) = 0;  // singular
  EXPECT_THROW(Se3Gaussian(Se3d(), D), InvalidArgument);
  Matrix6d N = Matrix6d::Identity();
  N(2, 2) = std::nan("");
  EXPECT_THROW(Se3Gaussian(Se3d(), N), InvalidArgument);
  Eigen::Matrix3d R = Eigen::Matrix3d::Identity();
  R(1, 1) = -1;
  EXPECT_THROW(So3Gaussian(So3d(), R), InvalidArgument);
  EXPECT_THROW(So3Gaussian(So3d(), Eigen::Matrix3d::Identity()).exact_density(So3d(), -1),
               InvalidArgument);
  // Rounding-level asymmetry is accepted and symmetrized.
  Matrix6d A = Matrix6d::Identity();
  A(0, 1) = 1e-14;
  const Se3Gaussian g(Se3d(), A);
  EXPECT_EQ(g.covariance()(0, 1), g.covariance()(1, 0));
  try {
    (void)Se3Gaussian(Se3d(), D);
  } catch (const InvalidArgument& e) {
    EXPECT_NE(std::string(e.what()).find("positive definite"), std::string::npos) << e.what();
  }
}

// A Gaussian's sample group mean and covariance converge to its parameters: the mean within a
// chi-square bound on n d^T Sigma^-1 d, every covariance entry within 5 standard errors
// sqrt((S_ii S_jj + S_ij^2)/n).
TEST(Gaussian, SampleMeanAndCovarianceConvergeToParameters) {
  std::mt19937_64 rng(41);
  constexpr int kN = 100000;
  for (const double kappa : {0.05, 0.3}) {
    const Se3Gaussian g = random_anisotropic_gaussian(rng, random_pose_with_screw(rng, 1.2, 0.5),
                                                      kappa * Eigen::Vector3d(0.5, 0.8, 1.0),
                                                      Eigen::Vector3d(0.05, 0.1, 0.2));
    const Result<MeanResult> r = mean_and_covariance(sample_n(g, rng, kN));
    ASSERT_TRUE(r.ok()) << r.error().message;
    const Vector6d d = (g.mean().inverse() * r->mean).log();
    const double chi2 = kN * d.dot(g.precision() * d);
    EXPECT_LT(chi2, 27.9) << "kappa " << kappa;  // 99.99 % quantile of chi^2_6: 27.86
    const Matrix6d& S = g.covariance();
    for (int i = 0; i < 6; ++i) {
      for (int j = 0; j <= i; ++j) {
        const double se = std::sqrt((S(i, i) * S(j, j) + S(i, j) * S(i, j)) / kN);
        EXPECT_LT(std::abs(r->covariance(i, j) - S(i, j)), 5 * se)
            << "kappa " << kappa << " entry " << i << "," << j;
      }
    }
  }
  // SO(3): the sample rotation mean and covariance.
  const So3Gaussian g3 =
      random_anisotropic_so3_gaussian(rng, uniform_rotation(rng), Eigen::Vector3d(0.1, 0.2, 0.4));
  std::vector<Se3d> H;
  for (int i = 0; i < kN; ++i) H.emplace_back(g3.sample(rng), Eigen::Vector3d::Zero());
  const Result<MeanResult> r = mean_and_covariance(H);
  ASSERT_TRUE(r.ok());
  const Eigen::Vector3d d = g3.deviation(r->mean.so3());
  EXPECT_LT(kN * d.dot(g3.precision() * d), 21.2);  // 99.99 % quantile of chi^2_3: 21.1
  const Eigen::Matrix3d S = g3.covariance();
  const Eigen::Matrix3d C = r->covariance.topLeftCorner<3, 3>();
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j <= i; ++j) {
      const double se = std::sqrt((S(i, i) * S(j, j) + S(i, j) * S(i, j)) / kN);
      EXPECT_LT(std::abs(C(i, j) - S(i, j)), 5 * se) << i << "," << j;
    }
  }
}

// The exact density integrates to 1 over SO(3), by Monte Carlo with uniform (Haar) rotations:
// int p dR = vol(SO(3)) E_uniform[p] with vol = 8 pi^2 in the measure of gaussian.h. At a 1.5 rad
// std a fair share of the mass lies beyond the cut locus, so this also checks the wrapped
// preimages. The review's rho integrates to E[j(theta) 1{theta < pi}] (header comment), about
// 1 - tr(Sigma)/12 for small Sigma.
TEST(Gaussian, So3DensitiesNormalize) {
  std::mt19937_64 rng(43);
  constexpr int kN = 400000;
  for (const double sigma : {0.5, 1.5}) {
    const So3Gaussian g = random_anisotropic_so3_gaussian(rng, uniform_rotation(rng),
                                                          sigma * Eigen::Vector3d(0.6, 0.8, 1.0));
    double s_exact = 0, s2_exact = 0, s_review = 0, s2_review = 0, s_plain = 0;
    for (int i = 0; i < kN; ++i) {
      const So3d R = uniform_rotation(rng);
      const double pe = 8 * kPi * kPi * g.exact_density(R, 2);
      const double pr = 8 * kPi * kPi * g.density(R);
      s_exact += pe;
      s2_exact += pe * pe;
      s_review += pr;
      s2_review += pr * pr;
      s_plain += 8 * kPi * kPi * g.exact_density(R, 0);
    }
    const double mean_exact = s_exact / kN, mean_review = s_review / kN;
    const double se_exact = std::sqrt((s2_exact / kN - mean_exact * mean_exact) / kN);
    const double se_review = std::sqrt((s2_review / kN - mean_review * mean_review) / kN);
    EXPECT_LT(se_exact, 0.02);
    EXPECT_LT(std::abs(mean_exact - 1.0), 5 * se_exact) << "sigma " << sigma;
    // The review's normalization from the Gaussian's own samples: E[j(|x|) 1{|x| < pi}], and
    // the mass of the principal branch alone, P(|x| < pi).
    double jsum = 0, inside = 0;
    for (int i = 0; i < kN / 4; ++i) {
      const double t = g.sample_tangent(rng).norm();
      jsum += t < kPi ? so3_jacobian_determinant(t) : 0.0;
      inside += t < kPi ? 1.0 : 0.0;
    }
    const double review_mass = jsum / (kN / 4), principal_mass = inside / (kN / 4);
    EXPECT_LT(std::abs(mean_review - review_mass), 5 * se_review + 0.005) << "sigma " << sigma;
    EXPECT_NEAR(s_plain / kN, principal_mass, 5 * se_exact + 0.005) << "sigma " << sigma;
    EXPECT_LT(review_mass, 1.0);
    if (sigma <= 0.5) {
      // Second-order estimate 1 - tr/12, accurate to O(|Sigma|^2).
      EXPECT_NEAR(g.review_normalization_estimate(), review_mass, 0.2 * (1 - review_mass));
    } else {
      // At 1.5 rad the wrapped mass is visible: the principal branch alone misses it.
      EXPECT_LT(principal_mass, 0.97);
    }
  }
}

// The SE(3) exact density integrated over translations gives the rotation marginal:
// int p(R, t) dt = p_rot(R) (dH = dR dt). Importance sampling with a Gaussian proposal in t.
TEST(Gaussian, Se3DensityMarginalizesToRotation) {
  std::mt19937_64 rng(47);
  const Se3Gaussian g(random_pose_with_screw(rng, 0.9, 0.4), random_wishart_covariance(rng, 0.3));
  const So3Gaussian marginal = g.rotation_marginal();
  for (int trial = 0; trial < 3; ++trial) {
    const Se3d H0 = g.sample(rng);
    const So3d R = H0.so3();
    // Proposal q(t) = N(t0, s^2 I) wide enough to cover the conditional of t given R.
    const Eigen::Vector3d t0 = H0.translation();
    const double s = 0.6;
    constexpr int kN = 200000;
    double sum = 0, sum2 = 0;
    for (int i = 0; i < kN; ++i) {
      const Eigen::Vector3d z = standard_normal_vector<3>(rng);
      const Eigen::Vector3d t = t0 + s * z;
      const double q = std::exp(-0.5 * z.squaredNorm()) / std::pow(2 * kPi * s * s, 1.5);
      const double w = g.exact_density(Se3d(R, t)) / q;
      sum += w;
      sum2 += w * w;
    }
    const double est = sum / kN;
    const double se = std::sqrt((sum2 / kN - est * est) / kN);
    const double truth = marginal.exact_density(R);
    EXPECT_LT(se, 0.03 * truth);
    EXPECT_LT(std::abs(est - truth), 5 * se) << "trial " << trial;
  }
}

// The review's density omits 1/det J, so its integral is E[j(theta)^2] ~ 1 - tr(S_ww)/6.
TEST(Gaussian, Se3ReviewNormalization) {
  std::mt19937_64 rng(53);
  const Se3Gaussian g(random_pose(rng), random_wishart_covariance(rng, 0.1));
  // int rho dH = E_x[rho(M exp x) / p(M exp x)] over samples of the exact law.
  double s = 0;
  constexpr int kN = 100000;
  for (int i = 0; i < kN; ++i) {
    const Se3d H = g.sample(rng);
    s += g.density(H) / g.exact_density(H);
  }
  const double mass = s / kN;
  EXPECT_LT(mass, 1.0);
  EXPECT_NEAR(mass, g.review_normalization_estimate(), 0.1 * (1 - mass));
}

// For small Sigma both densities agree with the Euclidean Gaussian near the mean (the review's
// "valid when |Sigma| is small"): relative difference j^-2 - 1 = O(theta^2).
TEST(Gaussian, ReviewAndExactDensitiesAgreeForSmallSigma) {
  std::mt19937_64 rng(59);
  const Se3Gaussian g(random_pose(rng), random_spd<6>(rng, 1e-8, 1e-6));
  for (int i = 0; i < 100; ++i) {
    const Se3d H = g.sample(rng);
    EXPECT_NEAR(g.exact_log_density(H), g.log_density(H), 1e-5);
    EXPECT_NEAR(g.exact_log_density(H, 3), g.log_density(H), 1e-5);  // wraps are negligible
  }
  // Wrapped density at the identity rotation diverges (integrable singularity).
  const So3Gaussian w(So3d(), Eigen::Matrix3d::Identity());
  EXPECT_TRUE(std::isinf(w.exact_log_density(So3d(), 1)));
  EXPECT_TRUE(std::isfinite(w.exact_log_density(So3d(), 0)));
  EXPECT_GT(w.exact_log_density(So3d::exp(Eigen::Vector3d(0.01, 0, 0)), 1),
            w.exact_log_density(So3d::exp(Eigen::Vector3d(0.01, 0, 0)), 0));
}

// Sampling is reproducible: the same seed gives the same draws.
TEST(Gaussian, SamplingIsReproducible) {
  const Se3Gaussian g(Se3d(), 0.01 * Matrix6d::Identity());
  std::mt19937_64 a(7), b(7), c(8);
  const Se3d ha = g.sample(a), hb = g.sample(b), hc = g.sample(c);
  EXPECT_EQ(ha.matrix(), hb.matrix());
  EXPECT_NE(ha.matrix(), hc.matrix());
  std::mt19937 a32(7), b32(7);  // 32-bit engines work too
  EXPECT_EQ(g.sample(a32).matrix(), g.sample(b32).matrix());
}

}  // namespace
}  // namespace axxb::stats
