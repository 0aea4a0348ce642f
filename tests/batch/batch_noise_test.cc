// Statistical tests of axxb::batch::solve_batch on noisy data (docs/math.md 6 setup, seeded).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <vector>

#include "axxb/batch/batch.h"
#include "axxb/lie/metrics.h"
#include "batch/batch_data.h"

namespace axxb::batch {
namespace {

using testing::BatchDataSpec;
using testing::make_batch_data;

double rot_err(const lie::Se3d& a, const lie::Se3d& b) {
  return lie::rotation_error(a.so3(), b.so3());
}

/// Signed relative translation error along t_true: the S1 noise bias of Eq. 63b shrinks t_X
/// (docs/math.md 6), so its mean is clearly negative when the bias is present.
double parallel_error(const lie::Se3d& truth, const lie::Se3d& est) {
  const Eigen::Vector3d t = truth.translation();
  return (est.translation() - t).dot(t) / t.squaredNorm();
}

// E_rot ~ 1.1 s / (k sqrt n) (docs/math.md 6) for the stds k (1, 2, 3) and noise s on B. Over 80
// trials the RMS has a relative sampling std of about 1/sqrt(6 * 80) ~ 5%; 200 trials gave
// RMS/law = 1.01 (k = 0.05) and 1.02 (k = 0.15). Each trial also checks that no wrong
// candidate was chosen (a wrong one is about pi away).
TEST(NoisyData, RotationErrorFollowsTheScalingLaw) {
  constexpr int kTrials = 80;
  constexpr std::size_t kN = 1000;
  constexpr double kNoise = 0.01;
  for (double k : {0.05, 0.15}) {
    std::vector<double> errors;
    for (int t = 0; t < kTrials; ++t) {
      BatchDataSpec spec;
      spec.n = kN;
      spec.k = k;
      spec.noise_B = kNoise;
      const auto d = make_batch_data(spec, 100 + t);
      BatchOptions o;
      o.method = BatchMethod::kEigen;
      const auto r = solve_batch(d.A, d.B, o);
      ASSERT_TRUE(r.ok()) << r.error().message;
      const double e = rot_err(d.X, r->X);
      EXPECT_LT(e, 0.1) << "wrong candidate? k " << k << " trial " << t;
      EXPECT_GT(r->diagnostics.candidate_margin, 2);
      errors.push_back(e);
    }
    const double law = 1.1 * kNoise / (k * std::sqrt(static_cast<double>(kN)));
    const double ratio = lie::rms(errors) / law;
    EXPECT_GT(ratio, 1 / 1.2) << "k " << k;
    EXPECT_LT(ratio, 1.2) << "k " << k;
  }
}

// The predicted error in the diagnostics tracks the actual error when it is told that both sets
// hold the same motions (unmatched_fraction = 0: noise is then the only mismatch).
TEST(NoisyData, PredictedErrorMatchesActual) {
  std::vector<double> actual, predicted;
  for (int t = 0; t < 40; ++t) {
    BatchDataSpec spec;
    spec.n = 1000;
    spec.k = 0.1;
    spec.noise_B = 0.01;
    const auto d = make_batch_data(spec, 300 + t);
    BatchOptions o;
    o.method = BatchMethod::kEigen;
    o.noise_B = testing::noise_covariance(0.01);
    o.unmatched_fraction = 0;  // both sets hold exactly the same motions
    const auto r = solve_batch(d.A, d.B, o);
    ASSERT_TRUE(r.ok()) << r.error().message;
    actual.push_back(rot_err(d.X, r->X));
    predicted.push_back(r->diagnostics.predicted_error_c);
  }
  const double ratio = lie::rms(actual) / lie::rms(predicted);
  EXPECT_GT(ratio, 0.7);
  EXPECT_LT(ratio, 1.4);
}

// Noise on both sides: without the noise covariances t_X is biased by ~s^2/lambda; with them
// subtracted it is unbiased (docs/math.md 6: RMS 0.165 -> 0.0165 at n = 10000).
TEST(NoisyData, TranslationUnbiasedWhenNoiseCovariancesGiven) {
  constexpr int kTrials = 12;
  constexpr double kNoise = 0.05;
  std::vector<double> plain, given, given_abs;
  for (int t = 0; t < kTrials; ++t) {
    BatchDataSpec spec;
    spec.n = 4000;
    spec.k = 0.05;
    spec.noise_A = kNoise;
    spec.noise_B = kNoise;
    const auto d = make_batch_data(spec, 400 + t);
    BatchOptions o;
    o.method = BatchMethod::kEigen;
    // Noise as large as the spread (s = k): the 95% bound of the rotation error (~0.1 rad) is
    // above the default limit; this test is about the translation bias.
    o.max_predicted_error = 0.2;
    const auto rp = solve_batch(d.A, d.B, o);
    ASSERT_TRUE(rp.ok()) << rp.error().message;
    plain.push_back(parallel_error(d.X, rp->X));
    o.noise_A = testing::noise_covariance(kNoise);
    o.noise_B = testing::noise_covariance(kNoise);
    const auto rg = solve_batch(d.A, d.B, o);
    ASSERT_TRUE(rg.ok()) << rg.error().message;
    given.push_back(parallel_error(d.X, rg->X));
    given_abs.push_back(lie::translation_error(d.X.translation(), rg->X.translation()));
  }
  const auto mean = [](const std::vector<double>& v) {
    double s = 0;
    for (double x : v) s += x;
    return s / static_cast<double>(v.size());
  };
  const double spread = lie::rms(given_abs);
  EXPECT_LT(mean(plain), -0.05);  // the bias is there without the covariances
  EXPECT_LT(std::abs(mean(given)), 3 * spread / std::sqrt(static_cast<double>(kTrials)));
  EXPECT_LT(spread, 0.3 * lie::rms(plain));
}

// Noise on A only: the automatic translation frame takes S1 from B (the clean side), which
// is unbiased; forcing the A frame shows the bias.
TEST(NoisyData, AutomaticTranslationFrameAvoidsTheNoisySide) {
  std::vector<double> automatic, forced_a;
  for (int t = 0; t < 10; ++t) {
    BatchDataSpec spec;
    spec.n = 4000;
    spec.k = 0.05;
    spec.noise_A = 0.05;
    const auto d = make_batch_data(spec, 500 + t);
    BatchOptions o;
    o.method = BatchMethod::kEigen;
    o.max_predicted_error = 0.2;  // s = k, as above: the test is about the translation frame
    const auto ra = solve_batch(d.A, d.B, o);
    ASSERT_TRUE(ra.ok()) << ra.error().message;
    EXPECT_EQ(ra->diagnostics.translation_frame_used, TranslationFrame::kB);
    // s_B^2 - s_A^2 = -0.05^2, estimated from the eigenvalue shift.
    EXPECT_NEAR(ra->diagnostics.noise_variance_difference, -0.0025, 0.0005);
    automatic.push_back(parallel_error(d.X, ra->X));
    o.translation_frame = TranslationFrame::kA;
    const auto rf = solve_batch(d.A, d.B, o);
    ASSERT_TRUE(rf.ok()) << rf.error().message;
    forced_a.push_back(parallel_error(d.X, rf->X));
  }
  EXPECT_LT(lie::rms(automatic), 0.3 * lie::rms(forced_a));
}

// 10% of B missing, with noise: still solved, at the accuracy the subset sampling allows.
TEST(NoisyData, UnequalSetsSolved) {
  for (int t = 0; t < 10; ++t) {
    BatchDataSpec spec;
    spec.n = 2000;
    spec.k = 0.15;
    spec.noise_B = 0.01;
    spec.drop_B = 0.1;
    const auto d = make_batch_data(spec, 600 + t);
    const auto r = solve_batch(d.A, d.B);
    ASSERT_TRUE(r.ok()) << r.error().message;
    EXPECT_LT(rot_err(d.X, r->X), 0.03);
    EXPECT_LT(lie::translation_error(d.X.translation(), r->X.translation()), 0.1);
  }
}

// Isotropic rotation spread with noise: the eigenvectors are set by sampling gaps only, and
// both routes give errors of 0.01-0.8 rad (forced runs of these seeds): refused, naming the fix.
TEST(NoisyData, IsotropicDataRefused) {
  for (int t = 0; t < 10; ++t) {
    BatchDataSpec spec;
    spec.n = 1000;
    spec.k = 0.1;
    spec.stds_shape = Eigen::Vector3d(1, 1, 1);
    spec.noise_B = 0.05;
    const auto d = make_batch_data(spec, 700 + t);
    const auto r = solve_batch(d.A, d.B);
    ASSERT_FALSE(r.ok()) << "trial " << t << ": error " << rot_err(d.X, r->X) << " predicted "
                         << r->diagnostics.predicted_error_c;
    EXPECT_EQ(r.error().code, ErrorCode::kNotDetermined);
    EXPECT_NE(r.error().message.find("excite rotation about more than one axis"),
              std::string::npos);
  }
}

// Near-repeated eigenvalues (stds (1, 1.1, 3) k): auto switches to (d), which is far better
// there (docs/math.md 6: (c) 2.2e-2, (d) 3.3e-3 at n = 1000).
TEST(NoisyData, AutoUsesMeanAxisForNearRepeatedEigenvalues) {
  std::vector<double> automatic, eigen;
  for (int t = 0; t < 10; ++t) {
    BatchDataSpec spec;
    spec.n = 1000;
    spec.k = 0.1;
    spec.stds_shape = Eigen::Vector3d(1, 1.1, 3);
    spec.noise_B = 0.01;
    const auto d = make_batch_data(spec, 800 + t);
    const auto r = solve_batch(d.A, d.B);
    ASSERT_TRUE(r.ok()) << r.error().message;
    EXPECT_EQ(r->diagnostics.method_used, BatchMethod::kMeanAxis);
    EXPECT_GE(r->diagnostics.cross_check_angle, 0);
    automatic.push_back(rot_err(d.X, r->X));
    BatchOptions o;
    o.method = BatchMethod::kEigen;
    o.force = true;
    const auto rc = solve_batch(d.A, d.B, o);
    ASSERT_TRUE(rc.ok());
    eigen.push_back(rot_err(d.X, rc->X));
  }
  EXPECT_LT(lie::rms(automatic), 0.5 * lie::rms(eigen));
  EXPECT_LT(lie::rms(automatic), 0.01);
}

// Near-repeated eigenvalues with a mean angle near 0: (d) cannot help, so refused.
TEST(NoisyData, NearRepeatedEigenvaluesAtZeroMeanAngleRefused) {
  BatchDataSpec spec;
  spec.n = 1000;
  spec.k = 0.1;
  spec.stds_shape = Eigen::Vector3d(1, 1.02, 3);
  spec.noise_B = 0.02;
  spec.mean_angle = 0.01;
  const auto d = make_batch_data(spec, 900);
  const auto r = solve_batch(d.A, d.B);
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.error().code, ErrorCode::kNotDetermined);
  EXPECT_NE(r.error().message.find("near 0 or pi"), std::string::npos) << r.error().message;
}

// Refinement against both equations: no worse than (c), and its covariance is calibrated to
// within a factor ~2 (mean of err^T C^-1 err should be 6; 200 trials gave 4.3 and 7.2).
TEST(NoisyData, RefinementCovarianceIsCalibrated) {
  std::vector<double> refined, plain, chi2;
  for (int t = 0; t < 30; ++t) {
    BatchDataSpec spec;
    spec.n = 1000;
    spec.k = 0.1;
    spec.noise_B = 0.01;
    const auto d = make_batch_data(spec, 1000 + t);
    BatchOptions o;
    o.method = BatchMethod::kEigen;
    const auto rp = solve_batch(d.A, d.B, o);
    ASSERT_TRUE(rp.ok()) << rp.error().message;
    plain.push_back(rot_err(d.X, rp->X));
    o.refine = true;
    const auto r = solve_batch(d.A, d.B, o);
    ASSERT_TRUE(r.ok()) << r.error().message;
    ASSERT_TRUE(r->covariance.has_value());
    refined.push_back(rot_err(d.X, r->X));
    const Vector6d e = (d.X.inverse() * r->X).log();
    chi2.push_back(e.dot(r->covariance->ldlt().solve(e)));
  }
  double m = 0;
  for (double c : chi2) m += c / static_cast<double>(chi2.size());
  EXPECT_LT(lie::rms(refined), lie::rms(plain));
  EXPECT_GT(m, 3);
  EXPECT_LT(m, 12);
}

// The refinement's weights carry the same mismatch model as the calibrated prediction (sensor
// noise and the Wishart fluctuation of unmatched motions, refine.cc): with 10 % of B unmatched
// the refined covariance holds the 6-dof error at mean d2 / 6 ~ 1.23 with 87 % inside the 95 %
// ellipsoid (docs/benchmarks.md, "refined" table); weighted for sensor noise alone it gave
// 1.66 and 72 % in the same cell.
TEST(NoisyData, RefinementCovarianceCoversWithUnmatchedMotions) {
  constexpr int kTrials = 100;
  constexpr double kChi2_6_95 = 12.592;
  double mean_d2 = 0;
  int inside = 0;
  for (int t = 0; t < kTrials; ++t) {
    BatchDataSpec spec;
    spec.n = 3000;
    spec.k = 0.195;
    spec.stds_shape = Eigen::Vector3d(1, 1.5, 2);
    spec.noise_B = 0.01;
    spec.drop_B = 0.1;
    const auto d = make_batch_data(spec, 7000 + t);
    BatchOptions o;
    o.force = true;
    o.refine = true;
    const auto r = solve_batch(d.A, d.B, o);
    ASSERT_TRUE(r.ok()) << r.error().message;
    ASSERT_TRUE(r->covariance.has_value());
    const Vector6d e = (d.X.inverse() * r->X).log();
    const double d2 = e.dot(r->covariance->ldlt().solve(e));
    mean_d2 += d2 / (6.0 * kTrials);
    inside += d2 <= kChi2_6_95 ? 1 : 0;
  }
  EXPECT_GT(mean_d2, 0.6);
  EXPECT_LT(mean_d2, 1.45);
  EXPECT_GE(inside, 80);
}

// The calibrated prediction (docs/math.md 6) against the observed error on sets where 1% of B
// is missing (the default unmatched_fraction): observed / predicted RMS within 0.7-1.4 for a
// clearly anisotropic, a near-repeated and an isotropic spread, both routes, forced. The old
// noise-only prediction gave ratios up to 2 on such data (docs/benchmarks.md).
TEST(NoisyData, CalibratedPredictionOverSpreads) {
  for (const Eigen::Vector3d& shape :
       {Eigen::Vector3d(1, 1.5, 2), Eigen::Vector3d(1, 1.1, 1.2), Eigen::Vector3d(1, 1, 1)}) {
    for (BatchMethod m : {BatchMethod::kEigen, BatchMethod::kMeanAxis}) {
      std::vector<double> actual, predicted;
      for (int t = 0; t < 30; ++t) {
        BatchDataSpec spec;
        spec.n = 1000;
        spec.k = 0.1;
        spec.stds_shape = shape;
        spec.noise_B = 0.003;
        spec.drop_B = 0.01;
        const auto d = make_batch_data(spec, 1200 + t);
        BatchOptions o;
        o.method = m;
        o.force = true;
        const auto r = solve_batch(d.A, d.B, o);
        ASSERT_TRUE(r.ok()) << r.error().message;
        actual.push_back(rot_err(d.X, r->X));
        predicted.push_back(m == BatchMethod::kEigen ? r->diagnostics.predicted_error_c
                                                     : r->diagnostics.predicted_error_d);
      }
      const double ratio = lie::rms(actual) / lie::rms(predicted);
      EXPECT_GT(ratio, 0.7) << shape.transpose() << " route " << to_string(m);
      EXPECT_LT(ratio, 1.4) << shape.transpose() << " route " << to_string(m);
    }
  }
}

// The nearly isotropic case of docs/math.md 6: a nearly isotropic spread (eigenvalues ~0.038
// rad^2, k = 0.195), n = 3000, at noise 1e-5, 1e-3 and 1e-2, with B exactly the shuffled A and
// with 10% of B dropped. The sample's axes are not axes of the spread (spread_anisotropy far
// below its limit on every seed), so every sample is refused with kNotDetermined naming the
// check and what to record, at any noise; the previous rule (calibrated prediction < 0.05)
// answered 14 of 20 at noise 1e-5 and 1e-3, and forced answers with 10% dropped err by up to
// 0.27 rad. The clearly anisotropic spread (1, 2, 3) is accepted in both settings.
TEST(NoisyData, IsotropicRefusedAtAnyNoiseAnisotropicAccepted) {
  for (double drop : {0.0, 0.1}) {
    for (double noise : {1e-5, 1e-3, 1e-2}) {
      for (int t = 0; t < 20; ++t) {
        BatchDataSpec spec;
        spec.n = 3000;
        spec.k = 0.195;
        spec.stds_shape = Eigen::Vector3d(1, 1, 1);
        spec.noise_B = noise;
        spec.drop_B = drop;
        const auto d = make_batch_data(spec, 1400 + t);
        const auto r = solve_batch(d.A, d.B);
        ASSERT_FALSE(r.ok()) << "drop " << drop << " noise " << noise << " seed " << 1400 + t
                             << ": error " << rot_err(d.X, r->X) << ", predicted "
                             << r->verdict.checks[0].value;
        EXPECT_EQ(r.error().code, ErrorCode::kNotDetermined);
        EXPECT_NE(r.error().message.find("spread_anisotropy"), std::string::npos)
            << r.error().message;
        EXPECT_NE(r.error().message.find("clearly different rotation spreads"), std::string::npos);
        BatchOptions o;
        o.force = true;
        const auto f = solve_batch(d.A, d.B, o);
        ASSERT_TRUE(f.ok());
        EXPECT_FALSE(f->verdict.ok());
        EXPECT_TRUE(f->diagnostics.forced);
      }
      BatchDataSpec spec;
      spec.n = 3000;
      spec.k = 0.195;
      spec.noise_B = noise;
      spec.drop_B = drop;
      const auto d = make_batch_data(spec, 1500);
      const auto r = solve_batch(d.A, d.B);
      ASSERT_TRUE(r.ok()) << r.error().message;
      EXPECT_TRUE(r->verdict.ok());
      EXPECT_EQ(r->verdict.checks[0].name, "predicted_rotation_error");
      EXPECT_EQ(r->verdict.checks[1].name, "spread_anisotropy");
      // 10% dropped: the subset sampling alone gives ~0.017 rad here, within its prediction.
      EXPECT_LT(rot_err(d.X, r->X), std::min(0.03, 3 * r->verdict.checks[0].value));
    }
  }
}

// unmatched_fraction = 0 says both sets hold exactly the same motions: the isotropic sample's
// own axes are then shared by both sides, spread_anisotropy is not required, and the exactly
// shuffled set at noise 1e-5 is answered to within its (noise-only) bound.
TEST(NoisyData, IsotropicExactlyMatchedAnsweredWhenSaid) {
  for (int t = 0; t < 5; ++t) {
    BatchDataSpec spec;
    spec.n = 3000;
    spec.k = 0.195;
    spec.stds_shape = Eigen::Vector3d(1, 1, 1);
    spec.noise_B = 1e-5;
    const auto d = make_batch_data(spec, 1400 + t);
    BatchOptions o;
    o.unmatched_fraction = 0;
    const auto r = solve_batch(d.A, d.B, o);
    ASSERT_TRUE(r.ok()) << r.error().message;
    EXPECT_LT(rot_err(d.X, r->X), 3 * r->verdict.checks[0].value + 1e-9);
  }
}

}  // namespace
}  // namespace axxb::batch
