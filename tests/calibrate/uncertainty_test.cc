// Monte-Carlo checks of the uncertainty calibrate reports: the time offset's std (and the
// bias it must not hide) against the errors observed over independent simulated logs.
//
// The setup of the requirement: hand 100 Hz, eye 30 Hz, 1 mrad / 1 mm pose noise on both logs,
// tau = 0.1234 s (the same sub-sample phase in every trial, so a phase-dependent bias adds up
// instead of averaging out). Before the refinement weighted each residual by the noise its
// interpolated hand pose carries (calibrate.cc, NoiseModel), this test measured an RMS tau error
// of 2.0x the reported std and a mean error of 0.061 ms (after: 1.08x, 0.009 ms): least squares
// pulled the eye samples towards the middle of the hand segments, where the interpolated hand
// noise is smallest. The bias does not shrink with the log's length, the std does.
#include <gtest/gtest.h>

#include <cmath>
#include <iostream>
#include <vector>

#include "axxb/calibrate/calibrate.h"
#include "axxb/invariants/time_alignment.h"
#include "axxb/sim/simulate.h"
#include "support/sim_streams.h"

namespace axxb::calibrate {
namespace {

using testing::to_stream;

sim::SimulationResult simulated(std::uint64_t seed, double duration, double hand_rate = 100,
                                double eye_jitter = 0) {
  sim::SimulationOptions o;
  o.seed = seed;
  o.hand.duration = o.eye.duration = duration;
  o.hand.rate_hz = hand_rate;
  o.eye.jitter_std = eye_jitter;
  return testing::simulate_or_throw(o);
}

using testing::rms;

TEST(CalibrateUncertainty, TimeOffsetStdMatchesTheObservedErrors) {
  constexpr int kTrials = 16;
  std::vector<double> err, sd;
  double mean = 0;
  for (int t = 0; t < kTrials; ++t) {
    const sim::SimulationResult s = simulated(300 + t, 12);
    // refine() from the truth: the same optimum calibrate() reaches (its later stages), at a
    // fraction of the cost.
    Result<Calibration> r =
        refine(to_stream(s.hand), to_stream(s.eye), InitialGuess{s.X, s.options.time_offset, s.W});
    ASSERT_TRUE(r.ok()) << r.error().message;
    err.push_back(r->time_offset - s.options.time_offset);
    sd.push_back(r->time_offset_std);
    mean += err.back() / kTrials;
  }
  const double ratio = rms(err) / rms(sd);
  std::cout << "[ measured ] tau: RMS error " << rms(err) * 1e3 << " ms, mean error " << mean * 1e3
            << " ms, RMS reported std " << rms(sd) * 1e3 << " ms, ratio " << ratio << "\n";
  // 16 trials estimate an RMS to about +-18% (1 sigma); the requirement is a factor ~1.5.
  EXPECT_GE(ratio, 1 / 1.5);
  EXPECT_LE(ratio, 1.5);
  // No bias beyond 3 standard errors of the mean.
  EXPECT_LE(std::abs(mean), 3 * rms(sd) / std::sqrt(static_cast<double>(kTrials)));
}

// Eye stamp jitter (2 ms) as long as the hand period (400 Hz hand, 1 mrad hand noise): the
// eye samples sit across the kinks of the interpolated hand pose, whose segments each have their
// own noisy slope, and the cost is rough in tau on the scale of its own error. The sandwich
// alone (a local estimate) reported 1/5 of the observed error here (40 trials, 20 s logs:
// 0.038 ms against 0.19 ms); the block refits (calibrate.cc, block_tau_std) see it.
TEST(CalibrateUncertainty, TimeOffsetStdWithJitterAcrossHandSamples) {
  constexpr int kTrials = 12;
  std::vector<double> err, sd, sandwich;
  for (int t = 0; t < kTrials; ++t) {
    const sim::SimulationResult s = simulated(700 + t, 12, 400, 0.002);
    Result<Calibration> r =
        refine(to_stream(s.hand), to_stream(s.eye), InitialGuess{s.X, s.options.time_offset, s.W});
    ASSERT_TRUE(r.ok()) << r.error().message;
    err.push_back(r->time_offset - s.options.time_offset);
    sd.push_back(r->time_offset_std);
    sandwich.push_back(r->diagnostics.time_offset_std_sandwich);
    EXPECT_GE(r->time_offset_std, r->diagnostics.time_offset_std_sandwich);
  }
  const double ratio = rms(err) / rms(sd);
  std::cout << "[ measured ] tau: RMS error " << rms(err) * 1e3 << " ms, RMS reported std "
            << rms(sd) * 1e3 << " ms (sandwich alone " << rms(sandwich) * 1e3 << " ms), ratio "
            << ratio << "\n";
  // 12 trials estimate an RMS to about +-20% (1 sigma).
  EXPECT_LE(ratio, 2.0);
  EXPECT_GE(ratio, 1 / 2.0);
}

// A pause (the hand still for 2 s of a 20 s log, as robots do between moves): the block refits
// of that stretch have no tau information and must not inflate the std (block_tau_std weights
// each block by its information). Measured: RMS error 0.019 ms, RMS reported std 0.028 ms, the
// blocks' std within 0.74-1.39x the sandwich's; with equal block weights it is 1.3-15x and the
// test fails (tried).
TEST(CalibrateUncertainty, TimeOffsetStdWithAPauseInTheMotion) {
  std::vector<double> err, sd;
  for (std::uint64_t seed : {801, 802, 803, 804, 805, 806}) {
    sim::SimulationResult s = simulated(seed, 20);
    const auto in_pause = [](double t) { return t >= 6.0 && t <= 8.0; };
    std::size_t i0 = 0;
    while (!in_pause(s.hand.capture_times[i0])) ++i0;
    const lie::Se3d still = s.hand.true_poses[i0];
    for (std::size_t i = 0; i < s.hand.poses.size(); ++i) {
      if (!in_pause(s.hand.capture_times[i])) continue;
      s.hand.poses[i] = still * s.hand.true_poses[i].inverse() * s.hand.poses[i];  // own noise
    }
    for (std::size_t k = 0; k < s.eye.poses.size(); ++k) {
      if (!in_pause(s.eye.capture_times[k])) continue;
      s.eye.poses[k] = s.W * still * s.X * (s.eye.true_poses[k].inverse() * s.eye.poses[k]);
    }
    Result<Calibration> r = calibrate(to_stream(s.hand), to_stream(s.eye));
    ASSERT_TRUE(r.ok()) << r.error().message;
    const CalibrationDiagnostics& d = r->diagnostics;
    ASSERT_TRUE(std::isfinite(d.time_offset_std_blocks));
    std::cout << "seed " << seed << ": std sandwich " << d.time_offset_std_sandwich * 1e3
              << " ms, blocks " << d.time_offset_std_blocks * 1e3 << " ms\n";
    EXPECT_LE(d.time_offset_std_blocks, 3 * d.time_offset_std_sandwich);
    err.push_back(r->time_offset - s.options.time_offset);
    sd.push_back(r->time_offset_std);
  }
  const double ratio = rms(err) / rms(sd);
  std::cout << "[ measured ] pause: RMS error " << rms(err) * 1e3 << " ms, RMS reported std "
            << rms(sd) * 1e3 << " ms, ratio " << ratio << "\n";
  EXPECT_LE(ratio, 2.0);
  EXPECT_GE(ratio, 1 / 2.0);
}

}  // namespace
}  // namespace axxb::calibrate
