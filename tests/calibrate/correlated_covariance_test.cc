// The correlation-robust covariance of calibrate() (docs/uncertainty.md) and the split-half
// agreement: on the bundled robot-arm logs, whose residuals are correlated in time, and on logs
// simulated with AR(1) pose noise. Each test fails with CalibrateOptions::correlated_covariance
// off (covariance = covariance_iid).
#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <iostream>
#include <string>

#include "axxb/calibrate/calibrate.h"
#include "axxb/io/pose_io.h"
#include "axxb/sim/simulate.h"

namespace axxb::calibrate {
namespace {

// 99 % quantile of chi-square with 6 dof: two halves that agree within their reported
// uncertainty give a d2 below it.
constexpr double kChi2_6_99 = 16.81;

PoseStream read_stream(const std::string& name) {
  const io::PoseLog log =
      io::read_pose_file(std::string(AXXB_DATA_DIR) + "/robot_arm_real/" + name);
  PoseStream s;
  s.t = log.stamps;
  s.pose = log.poses;
  return s;
}

PoseStream to_stream(const sim::StreamSamples& s) {
  PoseStream p;
  p.t = s.stamps;
  p.pose = s.poses;
  return p;
}

// Smallest eigenvalue of C - C_iid relative to C_iid's largest (>= -1e-9: C >= C_iid).
double loewner_margin(const Matrix6d& C, const Matrix6d& C_iid) {
  const double scale = Eigen::SelfAdjointEigenSolver<Matrix6d>(C_iid).eigenvalues().maxCoeff();
  return Eigen::SelfAdjointEigenSolver<Matrix6d>(C - C_iid).eigenvalues().minCoeff() / scale;
}

TEST(CorrelatedCovariance, RobotArmHalvesDisagreeFarLessUnderTheHonestCovariance) {
  const Result<Calibration> r = calibrate(read_stream("hand.tum"), read_stream("eye.tum"));
  ASSERT_TRUE(r.ok()) << r.error().message;
  ASSERT_TRUE(r->halves && r->covariance && r->covariance_iid);
  const HalvesAgreement& h = *r->halves;
  EXPECT_EQ(r->diagnostics.covariance_estimator.name, "bartlett_hac");
  // The halves are 0.5 deg / 12 mm apart: far outside the i.i.d. covariance.
  EXPECT_GT(h.d2_iid, 10 * kChi2_6_99);
  // The correlation model brings d2 from ~400 to ~17 (docs/uncertainty.md), near kChi2_6_99;
  // the bound leaves room for small changes of the pipeline. It was ~49 with the equivalent dof
  // of the sandwich taken away from frequency zero (3 span / B), so it guards that too.
  EXPECT_LT(h.d2, h.d2_iid / 3);
  EXPECT_LT(h.d2, 1.6 * kChi2_6_99);
  EXPECT_LT(std::abs(h.tau_z), 3.0);
  EXPECT_GT(loewner_margin(*r->covariance, *r->covariance_iid), -1e-9);
  EXPECT_GT(loewner_margin(*r->covariance_W, *r->covariance_W_iid), -1e-9);
  EXPECT_GE(r->time_offset_std, r->time_offset_std_iid);
}

TEST(CorrelatedCovariance, HalvesCanBeSwitchedOff) {
  CalibrateOptions o;
  o.split_halves = false;
  const Result<Calibration> r = calibrate(read_stream("hand.tum"), read_stream("eye.tum"), o);
  ASSERT_TRUE(r.ok());
  EXPECT_FALSE(r->halves.has_value());
}

// The halves' scale factor (CalibrateOptions::halves_scale): covariance and covariance_W are
// exactly the unscaled ones times S^2 = max(1, d2 / 6), tau's std is untouched; on the robot-arm
// logs the halves disagree (d2 ~ 17), so S^2 ~ 2.9. Fails when the scale is not applied (S^2
// would be 1) or applied to the wrong blocks.
TEST(CorrelatedCovariance, HalvesScaleWidensXAndWByTheBirgeRatio) {
  const PoseStream hand = read_stream("hand.tum"), eye = read_stream("eye.tum");
  CalibrateOptions off;
  off.halves_scale = false;
  const Result<Calibration> a = calibrate(hand, eye);
  const Result<Calibration> b = calibrate(hand, eye, off);
  ASSERT_TRUE(a.ok() && b.ok());
  ASSERT_TRUE(a->halves && a->covariance && b->covariance && a->covariance_W && b->covariance_W);
  const double s2 = a->diagnostics.covariance_estimator.halves_scale;
  EXPECT_NEAR(s2, std::max(1.0, a->halves->d2 / 6), 1e-12);
  EXPECT_GT(s2, 2.0);
  EXPECT_EQ(b->diagnostics.covariance_estimator.halves_scale, 1.0);
  EXPECT_LT((*a->covariance - s2 * *b->covariance).norm(), 1e-12 * a->covariance->norm());
  EXPECT_LT((*a->covariance_W - s2 * *b->covariance_W).norm(), 1e-12 * a->covariance_W->norm());
  EXPECT_EQ(a->time_offset_std, b->time_offset_std);
  EXPECT_EQ(a->covariance_iid->norm(), b->covariance_iid->norm());
}

// The scale is a widening only: on a simulated log whose halves agree within their covariances
// it is 1 (max(1, d2 / 6) with d2 below 6) or small; never below 1. Noise 1e-3 rad / 1e-3 and
// 1e-5: the factor does not depend on the noise level when the model holds.
TEST(CorrelatedCovariance, HalvesScaleIsNeverBelowOneAndNearOneWhereTheModelHolds) {
  for (double noise : {1e-3, 1e-5}) {
    for (std::uint64_t seed : {11u, 12u, 13u}) {
      sim::SimulationOptions so;
      so.seed = seed;
      so.hand.duration = so.eye.duration = 30;
      so.hand.rotation_noise = so.eye.rotation_noise = noise;
      so.hand.translation_noise = so.eye.translation_noise = noise;
      const auto s = sim::simulate(so);
      ASSERT_TRUE(s.ok());
      CalibrateOptions o;
      o.force = true;
      const Result<Calibration> r = calibrate(to_stream(s->hand), to_stream(s->eye), o);
      ASSERT_TRUE(r.ok() && r->halves) << r.error().message;
      const double s2 = r->diagnostics.covariance_estimator.halves_scale;
      EXPECT_GE(s2, 1.0);
      EXPECT_NEAR(s2, std::max(1.0, r->halves->d2 / 6), 1e-12);
      // chi-square(6) / 6 exceeds 3 with probability 0.6 %.
      EXPECT_LT(s2, 3.0) << "noise " << noise << " seed " << seed;
    }
  }
}

// AR(1) pose noise of 0.5 s on both streams (15 eye samples per correlation time): the i.i.d.
// covariance is ~20x too small. 16 trials of 30 s logs (about 15 correlation times each, so
// the honest covariance itself rests on few equivalent dof): measured mean d2 / dof 24.7
// (i.i.d.) and 0.81 (honest) at these seeds; a right covariance gives 1 +- 0.2. The bounds leave
// room for small changes of the pipeline and fail when the correlation model is off (both 24.7)
// or its small-sample factor uses the dof away from frequency zero (3 span / B: 2.0).
TEST(CorrelatedCovariance, CoverageUnderAr1NoiseIsMuchBetterThanIid) {
  constexpr int kTrials = 16;
  double sum_iid = 0, sum_hac = 0;
  int n = 0;
  for (int t = 0; t < kTrials; ++t) {
    sim::SimulationOptions so;
    so.seed = 700 + static_cast<std::uint64_t>(t);
    so.hand.duration = so.eye.duration = 30;
    so.hand.noise_correlation_time = so.eye.noise_correlation_time = 0.5;
    const auto s = sim::simulate(so);
    ASSERT_TRUE(s.ok());
    CalibrateOptions o;
    o.force = true;
    o.split_halves = false;
    const Result<Calibration> r = calibrate(to_stream(s->hand), to_stream(s->eye), o);
    ASSERT_TRUE(r.ok()) << r.error().message;
    const Vector6d d = (r->X.inverse() * s->X).log();
    sum_iid += d.dot(r->covariance_iid->ldlt().solve(d));
    sum_hac += d.dot(r->covariance->ldlt().solve(d));
    ++n;
  }
  const double iid = sum_iid / (6.0 * n), hac = sum_hac / (6.0 * n);
  std::cout << "mean d2/dof: iid " << iid << ", honest " << hac << "\n";
  EXPECT_GT(iid, 5.0);
  EXPECT_LT(hac, 1.67);
  EXPECT_LT(4 * hac, iid);
  EXPECT_GT(hac, 0.4);
}

}  // namespace
}  // namespace axxb::calibrate
