// Tests of axxb::batch::solve_batch on exact data, degenerate data and options.
#include "axxb/batch/batch.h"

#include <gtest/gtest.h>
#include <rapidcheck/gtest.h>

#include <algorithm>
#include <random>
#include <utility>
#include <vector>

#include "axxb/lie/metrics.h"
#include "batch/batch_data.h"

namespace axxb::batch {
namespace {

using lie::Se3d;
using lie::So3d;
using testing::BatchDataSpec;
using testing::make_batch_data;

// Exact data: X must come back to rounding error (the brief's bound is 1e-12; docs/math.md 3 saw
// <= 5.4e-15).
constexpr double kExact = 1e-12;

double rot_err(const Se3d& a, const Se3d& b) { return lie::rotation_error(a.so3(), b.so3()); }
double tra_err(const Se3d& a, const Se3d& b) {
  return lie::translation_error(a.translation(), b.translation());
}

TEST(SolveSkewEquation, MatchesQrLeastSquares) {
  std::mt19937_64 rng(3);
  std::normal_distribution<double> g(0, 1);
  for (int trial = 0; trial < 50; ++trial) {
    Eigen::Matrix3d L = Eigen::Matrix3d::NullaryExpr([&]() { return g(rng); });
    const Eigen::Matrix3d S = L * L.transpose() + 0.1 * Eigen::Matrix3d::Identity();
    const Eigen::Matrix3d C = Eigen::Matrix3d::NullaryExpr([&]() { return g(rng); });
    // 9x3 system: column k is vec(S hat(e_k)).
    Eigen::Matrix<double, 9, 3> M;
    for (int k = 0; k < 3; ++k) {
      const Eigen::Matrix3d Hk = S * lie::hat<double>(Eigen::Vector3d::Unit(k));
      M.col(k) = Eigen::Map<const Eigen::Matrix<double, 9, 1>>(Hk.data());
    }
    const Eigen::Vector3d qr =
        M.colPivHouseholderQr().solve(Eigen::Map<const Eigen::Matrix<double, 9, 1>>(C.data()));
    EXPECT_LT((solve_skew_equation(S, C) - qr).norm(), 1e-12 * (1 + qr.norm()));
  }
}

TEST(SolveSkewEquation, RankOneThrows) {
  const Eigen::Vector3d u(1, 2, 3);
  EXPECT_THROW(solve_skew_equation(u * u.transpose(), Eigen::Matrix3d::Identity()),
               InvalidArgument);
}

struct ExactCase {
  double spread;  // largest rotation std (rad)
  std::size_t n;
};

class ExactData : public ::testing::TestWithParam<ExactCase> {};

TEST_P(ExactData, RecoversXToRounding) {
  const ExactCase c = GetParam();
  for (std::uint64_t seed = 1; seed <= 3; ++seed) {
    BatchDataSpec spec;
    spec.n = c.n;
    spec.k = c.spread / 3;  // stds k (1, 2, 3)
    const auto d = make_batch_data(spec, seed);
    // Exactly the same motions on both sides: with the default 1% assumed unmatched, 10 motions
    // predict 0.064 rad (a tenth of an unmatched motion in 10) and are refused.
    BatchOptions o;
    o.unmatched_fraction = 0;
    const auto r = solve_batch(d.A, d.B, o);
    ASSERT_TRUE(r.ok()) << r.error().message;
    EXPECT_LT(rot_err(d.X, r->X), kExact) << "spread " << c.spread << " n " << c.n;
    EXPECT_LT(tra_err(d.X, r->X), kExact) << "spread " << c.spread << " n " << c.n;
    const BatchDiagnostics& dg = r->diagnostics;
    EXPECT_EQ(dg.method_used, BatchMethod::kEigen);
    EXPECT_GT(dg.candidate_margin, 4.7);
    EXPECT_EQ(dg.candidates.size(), 4u);
    EXPECT_LT((dg.eigenvalues_A - dg.eigenvalues_B).norm(), 1e-12 * dg.eigenvalues_A(2));
    EXPECT_NEAR(dg.mean_angle_A, dg.mean_angle_B, 1e-12);
    EXPECT_NEAR(dg.pitch_A, dg.pitch_B, 1e-12);
    EXPECT_LT(dg.mean_residual_rotation, 1e-12);
    EXPECT_LT(dg.covariance_residual, 1e-12);
    EXPECT_FALSE(dg.forced);
    // The cross-check (d) agrees on exact data.
    ASSERT_GE(dg.cross_check_angle, 0);
    EXPECT_LT(dg.cross_check_angle, 1e-9);
  }
}

INSTANTIATE_TEST_SUITE_P(Spreads, ExactData,
                         ::testing::Values(ExactCase{0.02, 10}, ExactCase{0.02, 1000},
                                           ExactCase{0.1, 10}, ExactCase{0.3, 100},
                                           ExactCase{0.6, 1000}, ExactCase{1.0, 200},
                                           ExactCase{1.0, 1000}));

TEST(ExactDataLarge, HundredThousandMotions) {
  BatchDataSpec spec;
  spec.n = 100000;
  spec.k = 0.1;
  const auto d = make_batch_data(spec, 42);
  const auto r = solve_batch(d.A, d.B);
  ASSERT_TRUE(r.ok()) << r.error().message;
  EXPECT_LT(rot_err(d.X, r->X), kExact);
  EXPECT_LT(tra_err(d.X, r->X), kExact);
}

TEST(ExactData, MeanAxisMethodRecoversX) {
  BatchDataSpec spec;
  spec.n = 200;
  const auto d = make_batch_data(spec, 5);
  BatchOptions o;
  o.method = BatchMethod::kMeanAxis;
  const auto r = solve_batch(d.A, d.B, o);
  ASSERT_TRUE(r.ok()) << r.error().message;
  EXPECT_EQ(r->diagnostics.method_used, BatchMethod::kMeanAxis);
  EXPECT_LT(rot_err(d.X, r->X), 1e-10);
  EXPECT_LT(tra_err(d.X, r->X), 1e-10);
}

// Smooth angle weights depend only on the conjugation-invariant residual angle, so exact data
// stay exact (docs/math.md 2); wide spread (stds up to 1.8 rad) puts samples in the weight ramp.
TEST(ExactData, SmoothWeightsKeepExactness) {
  BatchDataSpec spec;
  spec.n = 2000;
  spec.k = 0.6;
  const auto d = make_batch_data(spec, 16);
  BatchOptions o;
  o.mean.smooth_weights = true;
  o.mean.max_iterations = 300;
  const auto r = solve_batch(d.A, d.B, o);
  ASSERT_TRUE(r.ok()) << r.error().message;
  EXPECT_LT(rot_err(d.X, r->X), 1e-10);
  EXPECT_LT(tra_err(d.X, r->X), 1e-10);
}

TEST(ExactData, BothTranslationFramesAgree) {
  BatchDataSpec spec;
  spec.n = 100;
  const auto d = make_batch_data(spec, 6);
  for (TranslationFrame f : {TranslationFrame::kA, TranslationFrame::kB}) {
    BatchOptions o;
    o.translation_frame = f;
    const auto r = solve_batch(d.A, d.B, o);
    ASSERT_TRUE(r.ok()) << r.error().message;
    EXPECT_EQ(r->diagnostics.translation_frame_used, f);
    EXPECT_LT(tra_err(d.X, r->X), kExact);
  }
}

TEST(ExactData, MeanAngleNearZeroHandledByEigenMethod) {
  for (double angle : {1e-9, 0.02}) {
    BatchDataSpec spec;
    spec.n = 300;
    spec.mean_angle = angle;
    const auto d = make_batch_data(spec, 8);
    const auto r = solve_batch(d.A, d.B);
    ASSERT_TRUE(r.ok()) << r.error().message;
    EXPECT_EQ(r->diagnostics.method_used, BatchMethod::kEigen);
    EXPECT_LT(rot_err(d.X, r->X), kExact);
    EXPECT_LT(tra_err(d.X, r->X), kExact);
    // (d) is unavailable at angle 1e-9 and 0.02 (< min_mean_angle).
    EXPECT_FALSE(std::isfinite(r->diagnostics.predicted_error_d));
  }
}

TEST(ExactData, MeanAngleNearPi) {
  BatchDataSpec spec;
  spec.n = 300;
  spec.k = 0.05;
  spec.mean_angle = kPi - 1e-3;
  const auto d = make_batch_data(spec, 9);
  const auto r = solve_batch(d.A, d.B);
  ASSERT_TRUE(r.ok()) << r.error().message;
  EXPECT_LT(rot_err(d.X, r->X), 1e-10);
  EXPECT_LT(tra_err(d.X, r->X), 1e-10);
}

TEST(ExactData, UnequalSetsWithTenPercentOfBMissing) {
  BatchDataSpec spec;
  spec.n = 2000;
  spec.drop_B = 0.1;
  const auto d = make_batch_data(spec, 10);
  ASSERT_EQ(d.B.size(), 1800u);
  const auto r = solve_batch(d.A, d.B);
  ASSERT_TRUE(r.ok()) << r.error().message;
  EXPECT_EQ(r->diagnostics.n_B, 1800u);
  // The sample statistics of a 90% subset differ by sampling: first order ~ sqrt(0.1/n).
  EXPECT_LT(rot_err(d.X, r->X), 0.02);
  EXPECT_LT(tra_err(d.X, r->X), 0.1);
}

TEST(Refusals, TooFewMotions) {
  BatchDataSpec spec;
  spec.n = 9;
  const auto d = make_batch_data(spec, 11);
  const auto r = solve_batch(d.A, d.B);
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.error().code, ErrorCode::kTooFewSamples);
  EXPECT_NE(r.error().message.find("9 in A"), std::string::npos);
}

TEST(Refusals, EmptySetThrows) {
  std::vector<Se3d> none;
  std::vector<Se3d> one(20);
  EXPECT_THROW((void)solve_batch(none, one), InvalidArgument);
}

TEST(Refusals, BadNoiseCovarianceThrows) {
  BatchDataSpec spec;
  spec.n = 20;
  const auto d = make_batch_data(spec, 12);
  BatchOptions o;
  o.noise_B = -Matrix6d::Identity();
  EXPECT_THROW((void)solve_batch(d.A, d.B, o), InvalidArgument);
}

TEST(Refusals, PureTranslationHasNoRotationSpread) {
  std::vector<Se3d> A, B;
  for (int i = 0; i < 20; ++i) {
    A.emplace_back(So3d(), Eigen::Vector3d(i, 0.5 * i, 1));
    B.emplace_back(So3d(), Eigen::Vector3d(1, i, 0.3 * i));
  }
  const auto r = solve_batch(A, B);
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.error().code, ErrorCode::kDegenerateMotion);
  EXPECT_NE(r.error().message.find("more than one axis"), std::string::npos);
}

// 50 exact pairs B_i = X^-1 A_i X, A_i = exp(omega_i, v_i) with omega_i = offset + scale .* g
// and v_i ~ N(0, I) (g ~ N(0, I)), for a random R_X and t_X = (0.1, 0.2, -0.3).
std::pair<std::vector<Se3d>, std::vector<Se3d>> conjugate_motions(std::uint64_t seed,
                                                                  const Eigen::Vector3d& offset,
                                                                  const Eigen::Vector3d& scale) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> g(0, 1);
  const Se3d X(testing::random_rotation(rng), Eigen::Vector3d(0.1, 0.2, -0.3));
  std::vector<Se3d> A, B;
  for (int i = 0; i < 50; ++i) {
    Vector6d x;
    for (int k = 0; k < 3; ++k) x(k) = offset(k) + scale(k) * g(rng);
    for (int k = 3; k < 6; ++k) x(k) = g(rng);
    A.push_back(Se3d::exp(x));
    B.push_back(X.inverse() * A.back() * X);
  }
  return {A, B};
}

TEST(Refusals, SingleAxisRotationRefusedEvenWhenForced) {
  const auto [A, B] = conjugate_motions(14, Eigen::Vector3d(0, 0, 0.3), Eigen::Vector3d(0, 0, 0.2));
  BatchOptions o;
  o.force = true;
  const auto r = solve_batch(A, B, o);
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.error().code, ErrorCode::kDegenerateMotion);
  EXPECT_NE(r.error().message.find("single axis"), std::string::npos) << r.error().message;
}

// Rotations of 1e-7 rad pass every relative rank test, but their t_X is set by rounding.
TEST(Refusals, TinyRotationsRefused) {
  const auto [A, B] =
      conjugate_motions(15, Eigen::Vector3d::Zero(), Eigen::Vector3d(1, 2, 3) * 1e-7);
  const auto r = solve_batch(A, B);
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.error().code, ErrorCode::kDegenerateMotion);
  EXPECT_NE(r.error().message.find("too little rotation"), std::string::npos) << r.error().message;
}

TEST(Refusals, NanTranslationThrows) {
  BatchDataSpec spec;
  spec.n = 20;
  auto d = make_batch_data(spec, 15);
  d.B[3] = Se3d(d.B[3].so3(), Eigen::Vector3d(0, std::nan(""), 0));
  EXPECT_THROW((void)solve_batch(d.A, d.B), InvalidArgument);
}

/// Exactly isotropic rotation spread: the samples +-a e_k about the mean (and their
/// translations) give S1 = (2 a^2 / 6) I exactly, so the eigenvectors are undetermined.
TEST(Refusals, IsotropicExactDataRefused) {
  std::mt19937_64 rng(13);
  const Se3d X(testing::random_rotation(rng), Eigen::Vector3d(0.1, 0.2, -0.3));
  const Se3d M = Se3d::exp((Vector6d() << 0.5, 0.2, -0.1, 0.1, 0.2, 0.3).finished());
  std::vector<Se3d> A, B;
  for (int k = 0; k < 3; ++k) {
    for (double s : {-1.0, 1.0}) {
      for (int rep = 0; rep < 3; ++rep) {
        Vector6d x = Vector6d::Zero();
        x(k) = 0.2 * s;
        x(3 + (k + rep) % 3) = 0.05 * s * (rep + 1);
        A.push_back(M * Se3d::exp(x));
        B.push_back(X.inverse() * A.back() * X);
      }
    }
  }
  const auto r = solve_batch(A, B);
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.error().code, ErrorCode::kNotDetermined);
  EXPECT_NE(r.error().message.find("more than one axis"), std::string::npos) << r.error().message;
  BatchOptions o;
  o.force = true;
  const auto f = solve_batch(A, B, o);
  ASSERT_TRUE(f.ok());
  EXPECT_TRUE(f->diagnostics.forced);
  EXPECT_FALSE(f->diagnostics.forced_reason.empty());
}

/// docs/math.md 6: {A_i, A_i^-1} about M_A = I is symmetric; all candidates fit equally (margin 1).
TEST(Refusals, SymmetricDataRefused) {
  for (std::uint64_t seed = 20; seed < 25; ++seed) {
    std::mt19937_64 rng(seed);
    std::normal_distribution<double> g(0, 1);
    const Se3d X(testing::random_rotation(rng), 0.5 * testing::random_unit(rng));
    std::vector<Se3d> A;
    for (int i = 0; i < 100; ++i) {
      Vector6d x;
      x << 0.05 * g(rng), 0.1 * g(rng), 0.15 * g(rng), 0.02 * g(rng), 0.03 * g(rng), 0.05 * g(rng);
      A.push_back(Se3d::exp(x));
      A.push_back(Se3d::exp(-x));
    }
    std::vector<Se3d> B;
    for (const Se3d& a : A) B.push_back(X.inverse() * a * X);
    std::shuffle(B.begin(), B.end(), rng);
    const auto r = solve_batch(A, B);
    ASSERT_FALSE(r.ok()) << "seed " << seed;
    EXPECT_EQ(r.error().code, ErrorCode::kAmbiguous) << r.error().message;
    BatchOptions o;
    o.force = true;
    const auto f = solve_batch(A, B, o);
    ASSERT_TRUE(f.ok());
    EXPECT_TRUE(f->diagnostics.forced);
    EXPECT_LT(f->diagnostics.candidate_margin, 1.5);
  }
}

/// docs/math.md 6, second symmetric case: a screw mean along z and a sample closed under
/// conjugation by G = Rz(pi), so X and G X explain the data equally (mean angle 0.8 rad, so (d)
/// runs too). Both routes must refuse.
TEST(Refusals, SampleClosedUnderConjugationRefused) {
  std::mt19937_64 rng(26);
  std::normal_distribution<double> g(0, 1);
  const Se3d X(testing::random_rotation(rng), 0.5 * testing::random_unit(rng));
  const Se3d G(So3d::exp(Eigen::Vector3d(0, 0, kPi)), Eigen::Vector3d::Zero());
  const Se3d M = Se3d::exp((Vector6d() << 0, 0, 0.8, 0, 0, 0.3).finished());
  std::vector<Se3d> A;
  for (int i = 0; i < 100; ++i) {
    Vector6d x;
    x << 0.05 * g(rng), 0.1 * g(rng), 0.15 * g(rng), 0.02 * g(rng), 0.03 * g(rng), 0.05 * g(rng);
    A.push_back(M * Se3d::exp(x));
    A.push_back(G * A.back() * G.inverse());
  }
  std::vector<Se3d> B;
  for (const Se3d& a : A) B.push_back(X.inverse() * a * X);
  std::shuffle(B.begin(), B.end(), rng);
  for (BatchMethod m : {BatchMethod::kAuto, BatchMethod::kEigen, BatchMethod::kMeanAxis}) {
    BatchOptions o;
    o.method = m;
    const auto r = solve_batch(A, B, o);
    ASSERT_FALSE(r.ok()) << to_string(m);
    EXPECT_EQ(r.error().code, ErrorCode::kAmbiguous) << to_string(m) << ": " << r.error().message;
  }
}

TEST(Refine, KeepsExactSolutionAndGivesCovariance) {
  BatchDataSpec spec;
  spec.n = 200;
  const auto d = make_batch_data(spec, 30);
  BatchOptions o;
  o.refine = true;
  const auto r = solve_batch(d.A, d.B, o);
  ASSERT_TRUE(r.ok()) << r.error().message;
  EXPECT_TRUE(r->diagnostics.refined);
  EXPECT_LT(rot_err(d.X, r->X), 1e-11);
  EXPECT_LT(tra_err(d.X, r->X), 1e-11);
  ASSERT_TRUE(r->covariance.has_value());
  EXPECT_TRUE(r->covariance->allFinite());
}

/// The answer does not depend on the order of either set.
RC_GTEST_PROP(BatchProperty, IndependentOfOrder, ()) {
  const auto seed = *rc::gen::inRange<std::uint64_t>(0, 1u << 30);
  const auto n = *rc::gen::inRange<std::size_t>(10, 60);
  const auto ki = *rc::gen::inRange(1, 50);
  BatchDataSpec spec;
  spec.n = n;
  spec.k = 0.01 * ki;  // largest std 0.03 .. 1.5 rad
  const auto d = make_batch_data(spec, seed);
  std::mt19937_64 rng(seed + 1);
  auto A2 = d.A, B2 = d.B;
  std::shuffle(A2.begin(), A2.end(), rng);
  std::shuffle(B2.begin(), B2.end(), rng);
  const auto r1 = solve_batch(d.A, d.B);
  const auto r2 = solve_batch(A2, B2);
  RC_ASSERT(r1.ok() == r2.ok());
  if (!r1.ok()) {
    RC_ASSERT(r1.error().code == r2.error().code);
    return;
  }
  RC_ASSERT(rot_err(r1->X, r2->X) < 1e-12);
  RC_ASSERT((r1->X.translation() - r2->X.translation()).norm() <
            1e-12 * (1 + r1->X.translation().norm()));
  RC_ASSERT(rot_err(d.X, r1->X) < kExact);
}

}  // namespace
}  // namespace axxb::batch
