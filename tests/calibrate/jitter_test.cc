// Stamp jitter in the refinement's noise model (CalibrateOptions::model_stamp_jitter,
// calibrate.cc NoiseModel::whiten): the jitter std estimated from each log's stamp intervals,
// the rotation error with the rank-1 velocity term against the error without it on the same
// jittered logs, and clean logs (exactly regular stamps) left bit-for-bit unchanged.
//
// Setup as bench/streams_accuracy's jitter cell: hand 100 Hz, eye 30 Hz, 1 mrad / 1 mm pose
// noise on both logs, 2 ms stamp jitter on both. There the rotation error without the model was
// 1.64x the ML oracle's (the oracle uses the true capture times).
#include <gtest/gtest.h>

#include <cmath>
#include <iostream>
#include <vector>

#include "axxb/calibrate/calibrate.h"
#include "axxb/lie/metrics.h"
#include "axxb/sim/simulate.h"
#include "support/sim_streams.h"

namespace axxb::calibrate {
namespace {

using testing::to_stream;

sim::SimulationResult simulated(std::uint64_t seed, double duration, double jitter) {
  sim::SimulationOptions o;
  o.seed = seed;
  o.hand.duration = o.eye.duration = duration;
  o.hand.jitter_std = o.eye.jitter_std = jitter;
  return testing::simulate_or_throw(o);
}

using testing::rms;

TEST(CalibrateJitter, JitterStdEstimatedFromTheStamps) {
  const sim::SimulationResult s = simulated(41, 20, 0.002);
  Result<Calibration> r =
      refine(to_stream(s.hand), to_stream(s.eye), InitialGuess{s.X, s.options.time_offset, s.W});
  ASSERT_TRUE(r.ok()) << r.error().message;
  // 2000 hand and 600 eye intervals: the MAD estimate is good to a few percent.
  EXPECT_NEAR(r->diagnostics.hand_stamp_jitter, 0.002, 0.0003);
  EXPECT_NEAR(r->diagnostics.eye_stamp_jitter, 0.002, 0.0003);

  CalibrateOptions off;
  off.model_stamp_jitter = false;
  Result<Calibration> r_off = refine(to_stream(s.hand), to_stream(s.eye),
                                     InitialGuess{s.X, s.options.time_offset, s.W}, off);
  ASSERT_TRUE(r_off.ok()) << r_off.error().message;
  EXPECT_EQ(r_off->diagnostics.hand_stamp_jitter, 0.0);
  EXPECT_EQ(r_off->diagnostics.eye_stamp_jitter, 0.0);
}

// The noise model must fit jittered residuals: pose noise from the components orthogonal to the
// velocity (calibrate.cc push_components), jitter along it. Measured before that fix (pose noise
// from the all-component MAD minus the typical jitter variance): whitened residual variance
// 1.8 per component, 6% of these clean samples failed the inlier gate.
TEST(CalibrateJitter, WhitenedResidualsHaveUnitVariance) {
  for (std::uint64_t seed : {601, 602, 603}) {
    const sim::SimulationResult s = simulated(seed, 20, 0.002);
    Result<Calibration> r = calibrate(to_stream(s.hand), to_stream(s.eye));
    ASSERT_TRUE(r.ok()) << r.error().message;
    const RefineStage& last = r->diagnostics.stages.back();
    const double per_component =
        2 * last.final_cost / (6.0 * static_cast<double>(last.residual_blocks));
    std::cout << "seed " << seed << ": whitened variance per component " << per_component
              << ", inlier fraction " << r->inlier_fraction << "\n";
    EXPECT_NEAR(per_component, 1.0, 0.15);
    EXPECT_GE(r->inlier_fraction, 0.99);
  }
}

TEST(CalibrateJitter, RegularStampsAreUnchanged) {
  const sim::SimulationResult s = simulated(42, 12, 0.0);
  const PoseStream hand = to_stream(s.hand), eye = to_stream(s.eye);
  CalibrateOptions off;
  off.model_stamp_jitter = false;
  Result<Calibration> on = calibrate(hand, eye);
  Result<Calibration> no = calibrate(hand, eye, off);
  ASSERT_TRUE(on.ok()) << on.error().message;
  ASSERT_TRUE(no.ok()) << no.error().message;
  EXPECT_EQ(on->diagnostics.eye_stamp_jitter, 0.0);
  EXPECT_EQ(on->diagnostics.hand_stamp_jitter, 0.0);
  EXPECT_EQ(on->X.matrix(), no->X.matrix());
  EXPECT_EQ(on->time_offset, no->time_offset);
}

// Monte Carlo on jittered logs, refine() from the truth (the optimum calibrate() reaches in its
// later stages): the modelled covariance must reduce the rotation RMS error clearly. Measured
// (seeds 500-509, 12 s logs): see the printed figures; the bench gives the oracle comparison.
TEST(CalibrateJitter, ModelReducesTheRotationError) {
  constexpr int kTrials = 10;
  std::vector<double> rot_on, rot_off, tra_on, tra_off;
  CalibrateOptions off;
  off.model_stamp_jitter = false;
  for (int t = 0; t < kTrials; ++t) {
    const sim::SimulationResult s = simulated(500 + t, 12, 0.002);
    const PoseStream hand = to_stream(s.hand), eye = to_stream(s.eye);
    const InitialGuess g{s.X, s.options.time_offset, s.W};
    Result<Calibration> a = refine(hand, eye, g);
    Result<Calibration> b = refine(hand, eye, g, off);
    ASSERT_TRUE(a.ok()) << a.error().message;
    ASSERT_TRUE(b.ok()) << b.error().message;
    rot_on.push_back(lie::rotation_error(s.X.so3(), a->X.so3()));
    rot_off.push_back(lie::rotation_error(s.X.so3(), b->X.so3()));
    tra_on.push_back(lie::translation_error(s.X.translation(), a->X.translation()));
    tra_off.push_back(lie::translation_error(s.X.translation(), b->X.translation()));
  }
  std::cout << "rotation RMS with / without the jitter model: " << rms(rot_on) << " / "
            << rms(rot_off) << " rad; translation " << rms(tra_on) << " / " << rms(tra_off) << "\n";
  EXPECT_LT(rms(rot_on), 0.8 * rms(rot_off));
  EXPECT_LT(rms(tra_on), 1.1 * rms(tra_off));
}

}  // namespace
}  // namespace axxb::calibrate
