// Tests of the group mean and covariance (axxb/stats/mean.h; docs/math.md sections 2 and 3).
#include "axxb/stats/mean.h"

#include <gtest/gtest.h>
#include <rapidcheck/gtest.h>

#include <random>
#include <vector>

#include "axxb/stats/random.h"
#include "stats_test_util.h"

namespace axxb::stats {
namespace {

using lie::Se3d;
using lie::So3d;
using testing::gen_int;
using testing::gen_log_real;
using testing::gen_seed;
using testing::pose_distance;
using testing::relative_error;
using testing::shuffled;

// The exactness claims of docs/math.md 3 (measured there <= 4.7e-15) with head room for n up to 150
// and residual angles close to pi.
constexpr double kExact = 1e-12;

// n samples of an anisotropic Gaussian with rotation stds kappa (0.5, 0.75, 1) rad and
// translation stds 0.3 kappa (1, 2, 3) m about a random mean, in random principal frames.
std::vector<Se3d> anisotropic_set(std::mt19937_64& rng, double kappa, int n) {
  const Se3d M = random_pose_with_screw(rng, uniform(rng, 0.1, 3.0), uniform(rng, 0.0, 1.0));
  const Se3Gaussian g = random_anisotropic_gaussian(rng, M, kappa * Eigen::Vector3d(0.5, 0.75, 1),
                                                    0.3 * kappa * Eigen::Vector3d(1, 2, 3));
  return sample_n(g, rng, n);
}

Matrix6d conjugated_covariance(const Se3d& X, const Matrix6d& Sigma_A) {
  const Matrix6d Ad = lie::adjoint<double>(X.inverse());
  return Ad * Sigma_A * Ad.transpose();
}

// docs/math.md 3: B_i = X^-1 A_i X (any order) gives M_B = X^-1 M_A X and
// Sigma_B = Ad(X^-1) Sigma_A Ad(X^-1)^T exactly, for any dispersion; with and without the
// smooth weights (they depend only on the conjugation-invariant residual angle).
RC_GTEST_PROP(MeanProperty, ExactlyEquivariantUnderConjugation, ()) {
  const std::uint64_t seed = *gen_seed();
  const double kappa = *gen_log_real(0.02, 1.0);
  const int n = static_cast<int>(*gen_int(10, 151));
  const bool smooth = *gen_int(0, 2) == 1;
  RC_LOG() << "seed " << seed << " kappa " << kappa << " n " << n << " smooth " << smooth;
  std::mt19937_64 rng(seed);
  const std::vector<Se3d> A = anisotropic_set(rng, kappa, n);
  const Se3d X = random_pose(rng, 0.5);
  std::vector<Se3d> B;
  for (const Se3d& a : A) B.push_back(X.inverse() * a * X);
  B = shuffled(B, seed + 1);

  MeanOptions options;
  options.smooth_weights = smooth;
  const Result<MeanResult> ra = mean_and_covariance(A, options);
  const Result<MeanResult> rb = mean_and_covariance(B, options);
  RC_ASSERT(ra.ok() == rb.ok());
  if (!ra.ok()) {
    RC_ASSERT(ra.error().code == rb.error().code);
    RC_TAG("refused");
    return;
  }
  RC_ASSERT(ra->converged && rb->converged);
  const double mean_error = pose_distance(rb->mean, X.inverse() * ra->mean * X);
  const double cov_error = relative_error(conjugated_covariance(X, ra->covariance), rb->covariance);
  RC_LOG() << "mean error " << mean_error << " covariance error " << cov_error;
  RC_ASSERT(mean_error <= kExact);
  RC_ASSERT(cov_error <= kExact);
  RC_ASSERT(std::abs(ra->max_residual_angle - rb->max_residual_angle) <= kExact);
  RC_ASSERT(std::abs(ra->iterations - rb->iterations) <= 1);
}

// The mean does not depend on the order of the poses (beyond rounding in the sums).
RC_GTEST_PROP(MeanProperty, OrderIndependent, ()) {
  const std::uint64_t seed = *gen_seed();
  const double kappa = *gen_log_real(0.02, 1.0);
  const int n = static_cast<int>(*gen_int(5, 101));
  std::mt19937_64 rng(seed);
  const std::vector<Se3d> A = anisotropic_set(rng, kappa, n);
  const Result<MeanResult> r1 = mean_and_covariance(A);
  const Result<MeanResult> r2 = mean_and_covariance(shuffled(A, seed ^ 0x9e3779b97f4a7c15ull));
  RC_ASSERT(r1.ok() == r2.ok());
  if (!r1.ok()) return;
  RC_ASSERT(pose_distance(r1->mean, r2->mean) <= kExact);
  RC_ASSERT(relative_error(r1->covariance, r2->covariance) <= kExact);
}

// Integer weights k_i give the same mean and covariance as repeating pose i k_i times; a zero
// weight removes a pose; scaling every weight changes nothing.
RC_GTEST_PROP(MeanProperty, IntegerWeightsEqualRepetition, ()) {
  const std::uint64_t seed = *gen_seed();
  const double kappa = *gen_log_real(0.02, 0.6);
  const int n = static_cast<int>(*gen_int(3, 41));
  std::mt19937_64 rng(seed);
  const std::vector<Se3d> A = anisotropic_set(rng, kappa, n);
  std::vector<double> w(n);
  std::vector<Se3d> repeated;
  for (int i = 0; i < n; ++i) {
    w[i] = static_cast<double>(rng() % 4);
    for (int k = 0; k < w[i]; ++k) repeated.push_back(A[i]);
  }
  if (repeated.empty()) {
    w[0] = 1;
    repeated.push_back(A[0]);
  }
  const Result<MeanResult> rw = mean_and_covariance(A, {}, w);
  const Result<MeanResult> rr = mean_and_covariance(repeated);
  // The estimates agree; the spread gate need not: it uses the effective count
  // (sum k)^2 / sum k^2 <= sum k, because repeating a pose adds no information. So the weighted
  // set is refused whenever the repeated one is, and possibly near the gate when it is not.
  if (!rr.ok()) RC_ASSERT(!rw.ok());
  if (!rw.ok()) {
    RC_ASSERT(rw.error().code == ErrorCode::kTooSpread);
    RC_TAG("refused");
    return;
  }
  RC_ASSERT(pose_distance(rw->mean, rr->mean) <= kExact);
  RC_ASSERT(relative_error(rw->covariance, rr->covariance) <= 1e-11);

  std::vector<double> scaled = w;
  const double c = *gen_log_real(1e-3, 1e3);
  for (double& x : scaled) x *= c;
  const Result<MeanResult> rs = mean_and_covariance(A, {}, scaled);
  RC_ASSERT(rs.ok());
  RC_ASSERT(pose_distance(rw->mean, rs->mean) <= kExact);
  RC_ASSERT(relative_error(rw->covariance, rs->covariance) <= 1e-11);
}

// The defining equations (docs/math.md 2; Ma and Chirikjian's review, Eq. 51) hold at the returned
// mean: sum_i w_i x_i = 0, and the covariance is the weighted second moment of x_i = log^v(M^-1
// H_i).
RC_GTEST_PROP(MeanProperty, SolvesTheMeanEquation, ()) {
  const std::uint64_t seed = *gen_seed();
  const double kappa = *gen_log_real(0.02, 1.0);
  const int n = static_cast<int>(*gen_int(2, 101));
  std::mt19937_64 rng(seed);
  const std::vector<Se3d> A = anisotropic_set(rng, kappa, n);
  std::vector<double> w(n);
  for (double& x : w) x = uniform(rng, 0.1, 2.0);
  const Result<MeanResult> r = mean_and_covariance(A, {}, w);
  if (!r.ok()) return;
  Vector6d sum = Vector6d::Zero();
  Matrix6d C = Matrix6d::Zero();
  double total = 0;
  for (int i = 0; i < n; ++i) {
    const Vector6d x = (r->mean.inverse() * A[i]).log();
    sum += w[i] * x;
    C += w[i] * x * x.transpose();
    total += w[i];
  }
  RC_ASSERT(sum.norm() / total <= 1e-11);
  RC_ASSERT(relative_error(C / total, r->covariance) <= 1e-10);
}

TEST(Mean, SinglePoseAndIdenticalPoses) {
  std::mt19937_64 rng(3);
  const Se3d H = random_pose(rng);
  const Result<MeanResult> r1 = mean_and_covariance({H});
  ASSERT_TRUE(r1.ok());
  EXPECT_LE(pose_distance(r1->mean, H), 1e-14);
  EXPECT_LE(r1->covariance.norm(), 1e-28);
  const Result<MeanResult> r5 = mean_and_covariance(std::vector<Se3d>(5, H));
  ASSERT_TRUE(r5.ok());
  EXPECT_LE(pose_distance(r5->mean, H), 1e-14);
  EXPECT_TRUE(r5->converged);
  EXPECT_TRUE(r5->unique);
  EXPECT_NEAR(r5->effective_count, 5.0, 1e-12);
}

// A symmetric set {M exp(+-x_k)} has mean exactly M and covariance (1/n) sum x_k x_k^T.
TEST(Mean, SymmetricSetHasKnownMeanAndCovariance) {
  std::mt19937_64 rng(5);
  const Se3d M = random_pose(rng);
  std::vector<Se3d> H;
  Matrix6d C = Matrix6d::Zero();
  for (int k = 0; k < 20; ++k) {
    Vector6d x = 0.4 * standard_normal_vector<6>(rng);
    H.push_back(M * Se3d::exp(x));
    H.push_back(M * Se3d::exp(-x));
    C += 2 * x * x.transpose();
  }
  const Result<MeanResult> r = mean_and_covariance(H);
  ASSERT_TRUE(r.ok());
  EXPECT_LE(pose_distance(r->mean, M), 1e-13);
  EXPECT_LE(relative_error(r->covariance, Matrix6d(C / 40.0)), 1e-12);
}

// Iteration counts as docs/math.md 2 reports them: about 4 for rotation stds <= 0.06 rad, 6-7 for
// <= 0.3, 12-13 for <= 0.9 (the limits below leave room for other spectra and seeds).
TEST(Mean, IterationCountsAreReported) {
  std::mt19937_64 rng(17);
  struct Case {
    double max_std;
    int max_iterations;
  };
  for (const Case c : {Case{0.06, 6}, Case{0.3, 10}, Case{0.9, 20}}) {
    const Se3Gaussian g = random_anisotropic_gaussian(
        rng, random_pose(rng), c.max_std * Eigen::Vector3d(1.0 / 3, 2.0 / 3, 1),
        Eigen::Vector3d(0.1, 0.2, 0.3));
    const Result<MeanResult> r = mean_and_covariance(sample_n(g, rng, 1000));
    ASSERT_TRUE(r.ok()) << r.error().message;
    EXPECT_TRUE(r->converged);
    EXPECT_GE(r->iterations, 2) << "std " << c.max_std;
    EXPECT_LE(r->iterations, c.max_iterations) << "std " << c.max_std;
    EXPECT_LT(r->last_step, 1e-12);
  }
}

// Uniform SO(3) data have no meaningful mean (docs/math.md 2): refused with kTooSpread and a
// reason.
TEST(Mean, RefusesUniformRotations) {
  std::mt19937_64 rng(23);
  std::vector<Se3d> H;
  for (int i = 0; i < 2000; ++i) H.push_back(random_pose(rng));
  const Result<MeanResult> r = mean_and_covariance(H);
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.error().code, ErrorCode::kTooSpread);
  EXPECT_NE(r.error().message.find("spread"), std::string::npos) << r.error().message;
  // The smooth weights do not make uniform data acceptable.
  MeanOptions smooth;
  smooth.smooth_weights = true;
  const Result<MeanResult> rs = mean_and_covariance(H, smooth);
  ASSERT_FALSE(rs.ok());
  EXPECT_EQ(rs.error().code, ErrorCode::kTooSpread);
}

// Bimodal data at +-pi/2 about one axis have two fixed points (docs/math.md 2): refused, exactly
// symmetric and with a little noise.
TEST(Mean, RefusesBimodalHalfPiData) {
  std::mt19937_64 rng(29);
  const Eigen::Vector3d axis = random_unit_vector(rng);
  const Se3d C = random_pose(rng);
  for (const double noise : {0.0, 0.02}) {
    std::vector<Se3d> H;
    for (int i = 0; i < 400; ++i) {
      const double sign = i % 2 == 0 ? 1.0 : -1.0;
      Vector6d x = noise * standard_normal_vector<6>(rng);
      Vector6d mode;
      mode << sign * 0.5 * kPi * axis, Eigen::Vector3d::Zero();
      H.push_back(C * Se3d::exp(mode) * Se3d::exp(x));
    }
    const Result<MeanResult> r = mean_and_covariance(H);
    ASSERT_FALSE(r.ok()) << "noise " << noise;
    EXPECT_EQ(r.error().code, ErrorCode::kTooSpread);
    EXPECT_FALSE(r.error().message.empty());
  }
  // The same through the public mixture generator.
  const So3d Rc = uniform_rotation(rng);
  std::vector<Se3Gaussian> modes;
  for (const double sign : {1.0, -1.0}) {
    modes.emplace_back(Se3d(Rc * So3d::exp(sign * 0.5 * kPi * axis), Eigen::Vector3d::Zero()),
                       Matrix6d(0.02 * 0.02 * Matrix6d::Identity()));
  }
  const Se3GaussianMixture mix({0.5, 0.5}, modes);
  const Result<MeanResult> rm = mean_and_covariance(sample_n(mix, rng, 1000));
  ASSERT_FALSE(rm.ok());
  EXPECT_EQ(rm.error().code, ErrorCode::kTooSpread);
}

// Concentrated data with one sample at a residual angle near pi: answered, with a warning
// about the cut locus (docs/math.md 6).
TEST(Mean, WarnsNearPi) {
  std::mt19937_64 rng(31);
  const Se3d M = random_pose(rng);
  std::vector<Se3d> H;
  for (int i = 0; i < 200; ++i) H.push_back(M * Se3d::exp(0.05 * standard_normal_vector<6>(rng)));
  Vector6d far;
  far << 3.0 * random_unit_vector(rng), Eigen::Vector3d(0.1, 0.2, 0.3);
  H.push_back(M * Se3d::exp(far));
  const Result<MeanResult> r = mean_and_covariance(H);
  ASSERT_TRUE(r.ok()) << r.error().message;
  EXPECT_GT(r->max_residual_angle, 0.9 * kPi);
  EXPECT_FALSE(r->unique);
  ASSERT_FALSE(r->warnings.empty());
  EXPECT_NE(r->warnings[0].find("pi"), std::string::npos) << r->warnings[0];
  // Without the far sample there is no warning.
  H.pop_back();
  const Result<MeanResult> r2 = mean_and_covariance(H);
  ASSERT_TRUE(r2.ok());
  EXPECT_TRUE(r2->warnings.empty());
  EXPECT_TRUE(r2->unique);
}

// Smooth weights (docs/math.md 2): a sample beyond weight_end has weight 0, so it changes nothing
// once the iteration has left its influence; samples inside weight_start weigh 1.
TEST(Mean, SmoothWeightsIgnoreFarSamples) {
  EXPECT_EQ(smooth_angle_weight(0.5, 1.0, 2.0), 1.0);
  EXPECT_EQ(smooth_angle_weight(2.5, 1.0, 2.0), 0.0);
  EXPECT_NEAR(smooth_angle_weight(1.5, 1.0, 2.0), 0.5, 1e-15);
  std::mt19937_64 rng(37);
  const Se3d M = random_pose(rng);
  std::vector<Se3d> H;
  for (int i = 0; i < 300; ++i) H.push_back(M * Se3d::exp(0.2 * standard_normal_vector<6>(rng)));
  MeanOptions smooth;
  smooth.smooth_weights = true;
  const Result<MeanResult> r0 = mean_and_covariance(H, smooth);
  ASSERT_TRUE(r0.ok());
  const Result<MeanResult> plain = mean_and_covariance(H);
  ASSERT_TRUE(plain.ok());
  // All residual angles are far below 0.6 pi: the weights are all 1.
  EXPECT_LE(pose_distance(r0->mean, plain->mean), kExact);
  Vector6d far;
  far << 3.05 * random_unit_vector(rng), Eigen::Vector3d(1, -1, 0.5);
  H.push_back(M * Se3d::exp(far));
  const Result<MeanResult> r1 = mean_and_covariance(H, smooth);
  ASSERT_TRUE(r1.ok());
  EXPECT_LE(pose_distance(r0->mean, r1->mean), 1e-11);
  EXPECT_LE(relative_error(r1->covariance, r0->covariance), 1e-10);
  EXPECT_LT(r1->effective_count, 300.5);
  // Unweighted, the far sample pulls the mean.
  const Result<MeanResult> r2 = mean_and_covariance(H);
  ASSERT_TRUE(r2.ok());
  EXPECT_GT(pose_distance(r0->mean, r2->mean), 1e-3);
}

TEST(Mean, InvalidArguments) {
  EXPECT_THROW((void)mean_and_covariance({}), InvalidArgument);
  const std::vector<Se3d> H(3);
  EXPECT_THROW((void)mean_and_covariance(H, {}, {1.0, 2.0}), InvalidArgument);
  EXPECT_THROW((void)mean_and_covariance(H, {}, {1.0, -1.0, 1.0}), InvalidArgument);
  EXPECT_THROW((void)mean_and_covariance(H, {}, {0.0, 0.0, 0.0}), InvalidArgument);
  EXPECT_THROW((void)mean_and_covariance(H, {}, {1.0, std::nan(""), 1.0}), InvalidArgument);
}

}  // namespace
}  // namespace axxb::stats
