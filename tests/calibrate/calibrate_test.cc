// Tests of axxb/calibrate/calibrate.h on simulated logs (axxb/sim): exact recovery, noise,
// offsets of +-30 s, corruptions (outliers, gaps, jitter), the stamp-shift property, order
// independence of the input rows, and refusals.
#include "axxb/calibrate/calibrate.h"

#include <gtest/gtest.h>
#include <rapidcheck/gtest.h>

#include <algorithm>
#include <cmath>
#include <iostream>
#include <map>
#include <random>
#include <sstream>

#include "axxb/io/pose_io.h"
#include "axxb/lie/metrics.h"
#include "axxb/sim/simulate.h"
#include "support/sim_streams.h"

namespace axxb::calibrate {
namespace {

using lie::Se3d;

using testing::to_stream;

// Simulations are cached by a key: several tests reuse the same logs.
const sim::SimulationResult& simulated(const std::string& key, const sim::SimulationOptions& o) {
  static std::map<std::string, sim::SimulationResult> cache;
  auto it = cache.find(key);
  if (it == cache.end()) {
    Result<sim::SimulationResult> r = sim::simulate(o);
    if (!r.ok()) throw std::runtime_error("simulate failed: " + r.error().message);
    it = cache.emplace(key, std::move(r).value()).first;
  }
  return it->second;
}

void no_noise(sim::SimulationOptions* o) {
  for (sim::StreamOptions* s : {&o->hand, &o->eye}) s->rotation_noise = s->translation_noise = 0;
}

// Noise-free logs whose eye capture times fall exactly on hand stamps (eye 25 Hz, hand
// 100 Hz, tau = 0.12 s = 12 hand periods): the piecewise-geodesic hand interpolation is then
// exact at the true tau, so X and tau must come back to rounding level.
sim::SimulationOptions exact_options() {
  sim::SimulationOptions o;
  o.seed = 11;
  o.hand = sim::StreamOptions::at_rate(100);
  o.eye = sim::StreamOptions::at_rate(25);
  o.hand.duration = o.eye.duration = 40;
  o.time_offset = 0.12;
  no_noise(&o);
  return o;
}

double rot_err(const Se3d& a, const Se3d& b) { return lie::rotation_error(a.so3(), b.so3()); }
double trans_err(const Se3d& a, const Se3d& b) {
  return (a.translation() - b.translation()).norm();
}

Calibration run(const PoseStream& hand, const PoseStream& eye, const CalibrateOptions& o = {}) {
  Result<Calibration> r = calibrate(hand, eye, o);
  if (!r.ok()) throw std::runtime_error("calibrate failed: " + r.error().message);
  return std::move(r).value();
}

// Chi-square-like check: delta^T Sigma^-1 delta for the 6 components of the error of X.
double mahalanobis(const Se3d& truth, const Calibration& c) {
  const Vector6d d = (c.X.inverse() * truth).log();
  return std::sqrt(d.dot(c.covariance->ldlt().solve(d)));
}

TEST(Calibrate, NoiseFreeIsExact) {
  const sim::SimulationResult& s = simulated("exact", exact_options());
  const Calibration c = run(to_stream(s.hand), to_stream(s.eye));
  std::cout << "[ measured ] noise-free: rot " << rot_err(s.X, c.X) << " rad, trans "
            << trans_err(s.X, c.X) << " m, tau " << c.time_offset - s.options.time_offset
            << " s, route " << axxb::calibrate::to_string(c.diagnostics.initial_route) << " (batch "
            << (c.diagnostics.batch.ok() ? "ok"
                                         : axxb::calibrate::describe(c.diagnostics.batch.error))
            << ", batch median " << c.diagnostics.batch.median_rotation_deg
            << " deg vs Park-Martin " << c.diagnostics.correspondence.median_rotation_deg
            << " deg), alignment error " << c.diagnostics.alignment.offset - s.options.time_offset
            << " s, " << c.diagnostics.total_seconds << " s wall\n";
  EXPECT_LE(rot_err(s.X, c.X), 1e-6);
  EXPECT_LE(trans_err(s.X, c.X), 1e-6);
  EXPECT_LE(std::abs(c.time_offset - s.options.time_offset), 1e-6);
  EXPECT_LE(rot_err(s.W, c.W), 1e-6);
  EXPECT_LE(trans_err(s.W, c.W), 1e-6);
  EXPECT_LE(c.residuals.rotation_rms_deg, 1e-6);
  EXPECT_EQ(c.inliers, c.correspondences);
  ASSERT_TRUE(c.diagnostics.batch.attempted);
}

TEST(Calibrate, RefineFromTheTruthStaysThere) {
  const sim::SimulationResult& s = simulated("exact", exact_options());
  InitialGuess g{s.X, s.options.time_offset, s.W};
  Result<Calibration> r = refine(to_stream(s.hand), to_stream(s.eye), g);
  ASSERT_TRUE(r.ok()) << r.error().message;
  EXPECT_LE(rot_err(s.X, r->X), 1e-9);
  EXPECT_LE(trans_err(s.X, r->X), 1e-9);
  EXPECT_LE(std::abs(r->time_offset - s.options.time_offset), 1e-9);
}

// Realistic log: hand 100 Hz, eye 30 Hz, 1 mrad / 1 mm on both streams, tau = 0.1234 s.
TEST(Calibrate, NoisyWithinAFewSigma) {
  sim::SimulationOptions o;
  o.seed = 5;
  const sim::SimulationResult& s = simulated("noisy", o);
  const Calibration c = run(to_stream(s.hand), to_stream(s.eye));
  ASSERT_TRUE(c.covariance.has_value());
  const double sr = std::sqrt(c.covariance->topLeftCorner<3, 3>().trace() / 3);
  const double st = std::sqrt(c.covariance->bottomRightCorner<3, 3>().trace() / 3);
  std::cout << "[ measured ] noisy 100/30 Hz, 1 mrad/1 mm: rot err " << rot_err(s.X, c.X)
            << " rad (sigma " << sr << "), trans err " << trans_err(s.X, c.X) << " m (sigma " << st
            << "), tau err " << c.time_offset - s.options.time_offset << " s (sigma "
            << c.time_offset_std << "), alignment err "
            << c.diagnostics.alignment.offset - s.options.time_offset << " s, mahalanobis "
            << mahalanobis(s.X, c) << ", inliers " << c.inliers << "/" << c.correspondences
            << ", route " << axxb::calibrate::to_string(c.diagnostics.initial_route) << ", "
            << c.diagnostics.total_seconds << " s\n";
  // Six components: sqrt(chi2_6) exceeds 5 with probability 1.4e-4.
  EXPECT_LE(mahalanobis(s.X, c), 5.0);
  // The tau error (~1e-4 s here) exceeds the covariance's sigma (~2e-5 s) by up to ~6: the
  // piecewise-geodesic interpolation of the 100 Hz hand log is biased by about dt^2/8 times the
  // acceleration, which the noise model does not contain. The required accuracy is 0.1 ms.
  EXPECT_LE(std::abs(c.time_offset - s.options.time_offset), 1.5e-4);
  EXPECT_LE(rot_err(s.X, c.X), 1e-3);
  EXPECT_LE(trans_err(s.X, c.X), 2e-3);
  // Residual noise: each log adds 1 mrad per component; the estimate must see both.
  EXPECT_NEAR(c.sigma_rotation, std::sqrt(2.0) * 1e-3, 0.3e-3);
  EXPECT_GE(c.inlier_fraction, 0.98);
}

class CalibrateOffset : public ::testing::TestWithParam<double> {};

TEST_P(CalibrateOffset, RecoversLargeOffsetsOfEitherSign) {
  sim::SimulationOptions o;
  o.seed = 21;
  o.hand.duration = o.eye.duration = 90;
  o.time_offset = GetParam();
  std::ostringstream key;
  key << "offset" << GetParam();
  const sim::SimulationResult& s = simulated(key.str(), o);
  const Calibration c = run(to_stream(s.hand), to_stream(s.eye));
  std::cout << "[ measured ] tau = " << GetParam() << ": err " << c.time_offset - GetParam()
            << " s, rot err " << rot_err(s.X, c.X) << ", trans err " << trans_err(s.X, c.X) << "\n";
  EXPECT_LE(std::abs(c.time_offset - GetParam()), 2e-4);
  EXPECT_LE(mahalanobis(s.X, c), 5.0);
}

INSTANTIATE_TEST_SUITE_P(Offsets, CalibrateOffset, ::testing::Values(-30.0, -7.25, 29.5, 30.0));

// 2 % outliers on both logs, a 5 s gap in each, 2 ms stamp jitter: the answer must stay within
// the noise of the clean one.
TEST(Calibrate, CorruptionsDoNotMoveTheAnswer) {
  sim::SimulationOptions o;
  o.seed = 8;
  const sim::SimulationResult& clean = simulated("corrupt-clean", o);
  sim::SimulationOptions oc = o;
  for (sim::StreamOptions* st : {&oc.hand, &oc.eye}) {
    st->outlier_fraction = 0.02;
    st->jitter_std = 2e-3;
  }
  oc.hand.gaps = {{20.0, 25.0}};
  oc.eye.gaps = {{40.0, 45.0}};
  const sim::SimulationResult& bad = simulated("corrupt-bad", oc);
  const Calibration a = run(to_stream(clean.hand), to_stream(clean.eye));
  const Calibration b = run(to_stream(bad.hand), to_stream(bad.eye));
  std::cout << "[ measured ] corrupted: rot err " << rot_err(bad.X, b.X) << " (clean "
            << rot_err(clean.X, a.X) << "), trans err " << trans_err(bad.X, b.X) << " (clean "
            << trans_err(clean.X, a.X) << "), tau err " << b.time_offset - o.time_offset
            << " (clean " << a.time_offset - o.time_offset << "), inliers " << b.inliers << "/"
            << b.correspondences << ", dropped in gaps " << b.diagnostics.dropped_gap
            << ", mahalanobis " << mahalanobis(bad.X, b) << "\n";
  EXPECT_LE(mahalanobis(bad.X, b), 5.0);
  // Measured: tau moves by ~0.4 ms with these corruptions (2 ms jitter on both stamps), against
  // ~0.02 ms on the clean log.
  EXPECT_LE(std::abs(b.time_offset - o.time_offset), 6e-4) << "sigma " << b.time_offset_std;
  EXPECT_LE(rot_err(bad.X, b.X), 1.5e-3);
  EXPECT_LE(trans_err(bad.X, b.X), 3e-3);
  // The outliers are rejected: about 2 % of each log, so at most ~6 % of the correspondences.
  EXPECT_LE(b.inlier_fraction, 0.99);
  EXPECT_GE(b.inlier_fraction, 0.80);
  EXPECT_GT(b.diagnostics.dropped_gap, 0u);
}

// Shifting every eye stamp by c shifts tau by exactly -c and leaves X and W unchanged.
TEST(Calibrate, ShiftOfEyeStampsShiftsTau) {
  const sim::SimulationResult& s = simulated("exact", exact_options());
  const PoseStream hand = to_stream(s.hand);
  const PoseStream eye = to_stream(s.eye);
  const Calibration c0 = run(hand, eye);
  for (double shift : {-37.5, 0.0123, 1000.0}) {
    PoseStream e2 = eye;
    for (double& t : e2.t) t += shift;
    const Calibration c = run(hand, e2);
    EXPECT_NEAR(c.time_offset, c0.time_offset - shift, 1e-8) << shift;
    EXPECT_LE(rot_err(c0.X, c.X), 1e-8) << shift;
    EXPECT_LE(trans_err(c0.X, c.X), 1e-8) << shift;
  }
}

// The same property on the refinement alone (cheap enough for RapidCheck), on a short noisy log.
RC_GTEST_PROP(CalibrateProperty, RefineShiftsTauByMinusTheStampShift, ()) {
  sim::SimulationOptions o;
  o.seed = 31;
  o.hand.duration = o.eye.duration = 6;
  o.hand.rate_hz = 50;
  o.eye.rate_hz = 20;
  o.time_offset = 0.0537;  // no eye sample lands exactly on the hand log's ends
  const sim::SimulationResult& s = simulated("short", o);
  static const PoseStream hand = to_stream(s.hand), eye = to_stream(s.eye);
  // Plain least squares without the inlier gate: a sample at the gate's edge could flip with
  // the rounding of shifted stamps and move the answer by ~1e-6 s; the property is about the
  // model, whose least-squares optimum shifts exactly.
  CalibrateOptions co;
  co.compute_covariance = false;
  co.loss = RobustLoss::kNone;
  co.inlier_threshold = 1e6;
  static const Calibration base =
      refine(hand, eye, InitialGuess{s.X, s.options.time_offset, std::nullopt}, co).value();
  const double shift = *rc::gen::inRange(-100000, 100000) * 1e-3;
  PoseStream e2 = eye;
  for (double& t : e2.t) t += shift;
  Result<Calibration> r =
      refine(hand, e2, InitialGuess{s.X, s.options.time_offset - shift, std::nullopt}, co);
  RC_ASSERT(r.ok());
  RC_LOG() << "shift " << shift << " tau " << r->time_offset << " base " << base.time_offset;
  RC_ASSERT(std::abs(r->time_offset - (base.time_offset - shift)) <= 1e-8);
  RC_ASSERT(rot_err(base.X, r->X) <= 1e-7);
}

// Rows of the log files in any order: the reader sorts them, so the answer is identical.
TEST(Calibrate, RowOrderOfTheLogFilesDoesNotMatter) {
  const sim::SimulationResult& s = simulated("exact", exact_options());
  const PoseStream hand = to_stream(s.hand);
  const PoseStream eye = to_stream(s.eye);
  const Calibration c0 = run(hand, eye);
  std::vector<std::size_t> order(eye.size());
  for (std::size_t i = 0; i < order.size(); ++i) order[i] = i;
  std::mt19937 rng(4);
  std::shuffle(order.begin(), order.end(), rng);
  std::ostringstream text;
  for (std::size_t i : order)
    text << io::format_pose_line(eye.pose[i], io::PoseFormat::kTum8, eye.t[i]) << "\n";
  const io::PoseLog log = io::parse_pose_text(text.str(), "shuffled.tum");
  EXPECT_FALSE(log.warnings.empty());  // the reader reports the sort
  PoseStream e2;
  e2.t = log.stamps;
  e2.pose = log.poses;
  const Calibration c = run(hand, e2);
  EXPECT_LE(rot_err(c0.X, c.X), 1e-12);
  EXPECT_LE(trans_err(c0.X, c.X), 1e-12);
  EXPECT_NEAR(c.time_offset, c0.time_offset, 1e-12);
}

TEST(Calibrate, ScoreOfTheTruthIsZeroOnExactData) {
  const sim::SimulationResult& s = simulated("exact", exact_options());
  Result<ResidualStats> r = score(to_stream(s.hand), to_stream(s.eye), s.X, 0.12);
  ASSERT_TRUE(r.ok());
  EXPECT_LE(r->rotation_rms_deg, 1e-9);
  EXPECT_LE(r->translation_rms, 1e-9);
  EXPECT_GT(r->count, 900u);
  // A wrong tau gives a clearly larger residual.
  Result<ResidualStats> w = score(to_stream(s.hand), to_stream(s.eye), s.X, 0.17);
  ASSERT_TRUE(w.ok());
  EXPECT_GT(w->rotation_rms_deg, 0.1);
}

TEST(Calibrate, WindowedMotionsSkipGaps) {
  PoseStream p;
  for (int k = 0; k <= 100; ++k) {
    if (k > 40 && k < 60) continue;  // a 0.2 s gap in a 100 Hz log
    p.t.push_back(0.01 * k);
    p.pose.push_back(Se3d::exp((Vector6d() << 0.1 * k, 0, 0, 0, 0.01 * k, 0).finished() * 0.1));
  }
  const std::vector<Se3d> m = windowed_motions(p, 0.07, 0.05, 0, 1);
  // Windows [s, s + 0.07], s = 0, 0.05, ..., that avoid the gap (0.40, 0.60): s = 0..0.30 and
  // s = 0.60..0.90, 7 each.
  EXPECT_EQ(m.size(), 14u);
  EXPECT_THROW(windowed_motions(p, 0, 0.05, 0, 1), InvalidArgument);
}

TEST(Calibrate, RefusesFlatMotion) {
  sim::SimulationOptions o;
  o.seed = 2;
  o.hand.duration = o.eye.duration = 20;
  Vector6d xi;
  xi << 0.3, 0.1, -0.2, 0.05, 0.02, 0.01;
  o.profile = sim::VelocityProfile::constant(xi);
  const sim::SimulationResult& s = simulated("flat", o);
  Result<Calibration> r = calibrate(to_stream(s.hand), to_stream(s.eye));
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.error().code, ErrorCode::kAmbiguous) << r.error().message;
}

TEST(Calibrate, RefusesNonOverlappingLogs) {
  const sim::SimulationResult& s = simulated("exact", exact_options());
  PoseStream eye = to_stream(s.eye);
  for (double& t : eye.t) t += 1000;
  CalibrateOptions o;
  o.alignment.max_offset = 5;  // the true offset -999.88 s is outside the searched range
  Result<Calibration> r = calibrate(to_stream(s.hand), eye, o);
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.error().code, ErrorCode::kTooFewSamples) << r.error().message;
}

TEST(Calibrate, BadOptionsThrow) {
  const sim::SimulationResult& s = simulated("exact", exact_options());
  CalibrateOptions o;
  o.window = 0;
  EXPECT_THROW((void)calibrate(to_stream(s.hand), to_stream(s.eye), o), InvalidArgument);
  o = {};
  o.inlier_threshold = -1;
  EXPECT_THROW((void)calibrate(to_stream(s.hand), to_stream(s.eye), o), InvalidArgument);
  PoseStream one;
  one.t = {0};
  one.pose = {Se3d()};
  EXPECT_THROW((void)calibrate(one, to_stream(s.eye)), InvalidArgument);
  o = {};
  o.threads = -1;
  EXPECT_THROW((void)calibrate(to_stream(s.hand), to_stream(s.eye), o), InvalidArgument);
}

// The sums over eye samples run over fixed chunks added in order and the halves are independent,
// so every number of the answer is the same for any thread count (not merely close). The log is
// long enough (2400 eye samples) for several chunks per stage, and noisy, with stamp jitter and
// outliers, so that every path (robust loss, gate, jitter model, halves) runs.
TEST(Calibrate, ThreadCountDoesNotChangeABit) {
  sim::SimulationOptions so;
  so.seed = 23;
  so.hand.duration = so.eye.duration = 80;
  so.eye.jitter_std = 0.002;
  so.hand.outlier_fraction = 0.005;
  const sim::SimulationResult& s = simulated("threads", so);
  const PoseStream hand = to_stream(s.hand), eye = to_stream(s.eye);
  std::vector<Calibration> c;
  for (int threads : {1, 2, 3}) {
    CalibrateOptions o;
    o.threads = threads;
    c.push_back(run(hand, eye, o));
  }
  for (std::size_t i = 1; i < c.size(); ++i) {
    EXPECT_EQ(c[i].X.matrix(), c[0].X.matrix());
    EXPECT_EQ(c[i].W.matrix(), c[0].W.matrix());
    EXPECT_EQ(c[i].time_offset, c[0].time_offset);
    EXPECT_EQ(c[i].time_offset_std, c[0].time_offset_std);
    ASSERT_TRUE(c[i].covariance && c[0].covariance);
    EXPECT_EQ(*c[i].covariance, *c[0].covariance);
    EXPECT_EQ(*c[i].covariance_iid, *c[0].covariance_iid);
    EXPECT_EQ(c[i].inliers, c[0].inliers);
    ASSERT_TRUE(c[i].halves && c[0].halves);
    EXPECT_EQ(c[i].halves->d2, c[0].halves->d2);
    EXPECT_EQ(c[i].halves->tau_z, c[0].halves->tau_z);
    ASSERT_EQ(c[i].diagnostics.stages.size(), c[0].diagnostics.stages.size());
    for (std::size_t k = 0; k < c[0].diagnostics.stages.size(); ++k) {
      EXPECT_EQ(c[i].diagnostics.stages[k].final_cost, c[0].diagnostics.stages[k].final_cost);
      EXPECT_EQ(c[i].diagnostics.stages[k].iterations, c[0].diagnostics.stages[k].iterations);
    }
  }
}

}  // namespace
}  // namespace axxb::calibrate
