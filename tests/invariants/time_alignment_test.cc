// Tests of the time offset / drift estimation (time_alignment.h, docs/math.md 7 (ii)).
#include "axxb/invariants/time_alignment.h"

#include <gtest/gtest.h>
#include <rapidcheck/gtest.h>

#include <cmath>
#include <cstdio>
#include <random>

#include "invariants/gen.h"
#include "invariants/trajectory.h"

namespace axxb::invariants {
namespace {

using axxb::invtest::make_stream;
using axxb::invtest::StreamSpec;
using axxb::invtest::test_W;
using axxb::invtest::test_X;
using axxb::invtest::Trajectory;

// docs/math.md 7 (ii) setup: 60 s, hand at 100 Hz, eye at 30 Hz with a 3.7 ms phase, tau = 0.1234
// s.
struct Scenario {
  double tau = 0.1234;
  double drift = 0;
  double noise = 0;
  unsigned seed = 1;
  StreamSpec hand{0, 60, 100, 0};
  StreamSpec eye{0, 60, 30, 0.0037};
};

struct Streams {
  PoseStream hand, eye;
};

Streams make(const Scenario& s) {
  const Trajectory P(s.seed);
  std::mt19937 rng(1000 + s.seed);
  Streams out;
  const auto f = [&P](double t) { return P(t); };
  out.hand = make_stream(
      f, invtest::stamps(s.hand), [](double t) { return t; }, lie::Se3d(), lie::Se3d(), s.noise,
      rng);
  const std::vector<double> te = invtest::stamps(s.eye);
  const double s0 = te.front(), tau = s.tau, drift = s.drift;
  out.eye = make_stream(
      f, te, [=](double t) { return t + tau + drift * (t - s0); }, test_W(), test_X(), s.noise,
      rng);
  return out;
}

TimeAlignmentOptions rotation_options() {
  TimeAlignmentOptions o;
  o.signal = InvariantSignal::kRotation;
  return o;
}

// Noise-free: docs/math.md measured 0.002 ms RMS; the bound 0.01 ms leaves a factor 5.
TEST(TimeAlignment, NoiseFreeOffsetWithinHundredthOfMillisecond) {
  const Streams s = make({});
  const Result<TimeAlignment> r = estimate_time_offset(s.hand, s.eye, rotation_options());
  ASSERT_TRUE(r.ok()) << r.error().message;
  const double err = r->offset - 0.1234;
  std::printf("noise-free offset error %.3g ms, peak %.6f, ratio %.3f, sigma %.3g ms\n", err * 1e3,
              r->peak, r->peak_ratio, r->offset_sigma * 1e3);
  EXPECT_LT(std::abs(err), 1e-5);
  EXPECT_GT(r->peak, 0.999);
  EXPECT_LT(r->peak_ratio, 0.9);
  EXPECT_EQ(r->signal, InvariantSignal::kRotation);
  EXPECT_GE(r->segments_used, 3);
  EXPECT_TRUE(std::isfinite(r->offset_sigma));
  EXPECT_GT(r->peak_curvature, 0);
  EXPECT_EQ(r->drift, 0);
}

// s_p = 1e-3: docs/math.md measured 0.046 ms RMS over 10 trials; each trial is asserted < 0.2 ms.
TEST(TimeAlignment, NoisyOffsetWithinFifthOfMillisecond) {
  double ss = 0;
  const int trials = 4;
  for (int k = 0; k < trials; ++k) {
    Scenario st;
    st.noise = 1e-3;
    st.seed = 10 + k;
    const Streams s = make(st);
    const Result<TimeAlignment> r = estimate_time_offset(s.hand, s.eye, rotation_options());
    ASSERT_TRUE(r.ok()) << r.error().message;
    const double err = r->offset - st.tau;
    ss += err * err;
    EXPECT_LT(std::abs(err), 2e-4) << "trial " << k;
    // The reported standard error must be of the right size (within a factor 10 of the error
    // scale docs/math.md measured).
    EXPECT_GT(r->offset_sigma, 1e-6);
    EXPECT_LT(r->offset_sigma, 5e-4);
  }
  std::printf("s_p = 1e-3: RMS offset error %.3g ms over %d trials\n", std::sqrt(ss / trials) * 1e3,
              trials);
}

TEST(TimeAlignment, ContinuousRefinementAlsoAccurate) {
  TimeAlignmentOptions o = rotation_options();
  o.refinement = PeakRefinement::kContinuous;
  const Streams s = make({});
  const Result<TimeAlignment> r = estimate_time_offset(s.hand, s.eye, o);
  ASSERT_TRUE(r.ok()) << r.error().message;
  std::printf("continuous refinement, noise-free: error %.3g ms\n", (r->offset - 0.1234) * 1e3);
  EXPECT_LT(std::abs(r->offset - 0.1234), 1e-5);
}

// Offsets from -30 s to +30 s: a 90 s hand log and a 60 s eye log leave >= 30 s of overlap.
TEST(TimeAlignment, LargeOffsetsOfEitherSign) {
  for (double tau : {-30.0, -12.345, -0.9, 3.21, 17.5, 30.0}) {
    Scenario st;
    st.tau = tau;
    st.hand = {tau < 0 ? -30.0 : 0.0, tau < 0 ? 60.0 : 90.0, 100, 0};
    const Streams s = make(st);
    const Result<TimeAlignment> r = estimate_time_offset(s.hand, s.eye, rotation_options());
    ASSERT_TRUE(r.ok()) << "tau " << tau << ": " << r.error().message;
    EXPECT_LT(std::abs(r->offset - tau), 1e-5) << "tau " << tau;
  }
}

// Shifting every eye stamp by c shifts the estimate by exactly -c (the grids live on each
// stream's own clock, so the signals are the same samples). Short streams keep 300 cases fast.
RC_GTEST_PROP(TimeAlignmentProperty, ShiftOfEyeStampsShiftsOffset, ()) {
  static const Streams base = [] {
    Scenario st;
    st.hand = {0, 12, 50, 0};
    st.eye = {0, 12, 20, 0.0037};
    st.seed = 3;
    return make(st);
  }();
  static const Result<TimeAlignment> r0 =
      estimate_time_offset(base.hand, base.eye, rotation_options());
  RC_ASSERT(r0.ok());
  const double c = *invtest::uniform(-1000.0, 1000.0);
  PoseStream eye = base.eye;
  for (double& t : eye.t) t += c;
  const Result<TimeAlignment> r = estimate_time_offset(base.hand, eye, rotation_options());
  RC_ASSERT(r.ok());
  RC_LOG() << "c = " << c << ", tau0 = " << r0->offset << ", tau = " << r->offset;
  // Rounding of t + c (|c| <= 1000 s: ulp 1e-13 s) moves the interpolation weights only.
  RC_ASSERT(std::abs(r->offset - (r0->offset - c)) < 1e-9);
}

// A single-frequency oscillation about a fixed axis: the signal repeats every half period.
TEST(TimeAlignment, PeriodicMotionIsAmbiguous) {
  const auto f = [](double t) {
    const double a = 0.8 * std::sin(2 * kPi * 0.4 * t);
    return lie::Se3d(lie::So3d::exp(Eigen::Vector3d(0.6, 0.0, 0.8) * a),
                     Eigen::Vector3d(0.2 * std::sin(2 * kPi * 0.4 * t), 0.1, 0));
  };
  std::mt19937 rng(5);
  const PoseStream hand = make_stream(
      f, invtest::stamps({0, 60, 100, 0}), [](double t) { return t; }, {}, {}, 0, rng);
  const PoseStream eye = make_stream(
      f, invtest::stamps({0, 60, 30, 0.0037}), [](double t) { return t + 0.5; }, test_W(), test_X(),
      0, rng);
  const Result<TimeAlignment> r = estimate_time_offset(hand, eye);
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.error().code, ErrorCode::kAmbiguous);
  EXPECT_NE(r.error().message.find("ratio"), std::string::npos) << r.error().message;
  // ... and names the option that resolves it.
  EXPECT_NE(r.error().message.find("max_offset"), std::string::npos) << r.error().message;
}

// Constant angular and linear velocity: every windowed relative motion is the same screw.
TEST(TimeAlignment, ConstantSpeedIsFlatAndAmbiguous) {
  const auto f = [](double t) {
    return lie::Se3d::exp((Vector6d() << 0.1, 0.2, 0.3, 0.05, 0.0, -0.02).finished() * t);
  };
  std::mt19937 rng(5);
  const PoseStream hand = make_stream(
      f, invtest::stamps({0, 30, 100, 0}), [](double t) { return t; }, {}, {}, 0, rng);
  const PoseStream eye = make_stream(
      f, invtest::stamps({0, 30, 30, 0.0037}), [](double t) { return t + 0.5; }, test_W(), test_X(),
      0, rng);
  const Result<TimeAlignment> r = estimate_time_offset(hand, eye);
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.error().code, ErrorCode::kAmbiguous);
  EXPECT_NE(r.error().message.find("flat"), std::string::npos) << r.error().message;
  // With pose noise the signal is noise only: no clear peak, still refused.
  std::mt19937 rng2(6);
  const PoseStream hn = make_stream(
      f, invtest::stamps({0, 30, 100, 0}), [](double t) { return t; }, {}, {}, 1e-3, rng2);
  const PoseStream en = make_stream(
      f, invtest::stamps({0, 30, 30, 0.0037}), [](double t) { return t + 0.5; }, test_W(), test_X(),
      1e-3, rng2);
  const Result<TimeAlignment> rn = estimate_time_offset(hn, en);
  ASSERT_FALSE(rn.ok());
  EXPECT_EQ(rn.error().code, ErrorCode::kAmbiguous) << rn.error().message;
}

// Pure translation: the rotation signal is flat, kAuto falls back to |t| and finds the offset.
TEST(TimeAlignment, PureTranslationUsesTranslationSignal) {
  const Trajectory P(7);
  const auto f = [&P](double t) { return lie::Se3d(lie::So3d(), P(t).translation()); };
  const lie::Se3d X(lie::So3d(), Eigen::Vector3d(0.1, 0.2, 0.3));  // rotation of X is free here
  const lie::Se3d X_rot(lie::So3d::exp(Eigen::Vector3d(0.4, 0.1, -0.3)),
                        Eigen::Vector3d(0.1, 0, 0));
  std::mt19937 rng(5);
  const PoseStream hand = make_stream(
      f, invtest::stamps({0, 60, 100, 0}), [](double t) { return t; }, {}, {}, 0, rng);
  const PoseStream eye = make_stream(
      f, invtest::stamps({0, 60, 30, 0.0037}), [](double t) { return t - 2.5; }, test_W(), X_rot, 0,
      rng);
  (void)X;
  const Result<TimeAlignment> r = estimate_time_offset(hand, eye);
  ASSERT_TRUE(r.ok()) << r.error().message;
  EXPECT_EQ(r->signal, InvariantSignal::kTranslation);
  EXPECT_LT(std::abs(r->offset + 2.5), 1e-5);
}

// kAuto on rotating motion keeps the exact rotation invariant.
TEST(TimeAlignment, AutoPrefersRotationForRotatingMotion) {
  const Streams s = make({});
  const Result<TimeAlignment> r = estimate_time_offset(s.hand, s.eye);
  ASSERT_TRUE(r.ok()) << r.error().message;
  EXPECT_EQ(r->signal, InvariantSignal::kRotation);
  EXPECT_LT(std::abs(r->offset - 0.1234), 1e-5);
}

PoseStream drop(const PoseStream& s, double from, double to) {
  PoseStream out;
  for (std::size_t k = 0; k < s.size(); ++k) {
    if (s.t[k] < from || s.t[k] > to) {
      out.t.push_back(s.t[k]);
      out.pose.push_back(s.pose[k]);
    }
  }
  return out;
}

// A 5 s gap in the eye log and a 3 s gap in the hand log: the windows touching them are masked,
// so nothing is interpolated across, and the answer stays at the noise-free accuracy.
TEST(TimeAlignment, GapsAreMaskedNotInterpolated) {
  const Streams s = make({});
  const PoseStream eye = drop(s.eye, 20, 25), hand = drop(s.hand, 40, 43);
  // The gap runs from the last stamp before 20 s to the first after 25 s.
  const std::size_t k = segment_index(eye, 22.0);
  const double gap_start = eye.t[k], gap_end = eye.t[k + 1];
  ASSERT_LT(gap_start, 20.0);
  ASSERT_GT(gap_end, 25.0);
  const SampledSignal g = sample_invariant_signal(eye, InvariantSignal::kRotation, 0.1, 0.005);
  std::size_t masked = 0;
  for (std::size_t i = 0; i < g.valid.size(); ++i) {
    const double t = g.origin + static_cast<double>(i) * g.step;
    if (!g.valid[i]) {
      ++masked;
      EXPECT_GT(t + 0.1, gap_start);
      EXPECT_LT(t, gap_end);
    }
  }
  EXPECT_GT(masked, 990u);  // >= 5 s + D of 5 ms samples
  const Result<TimeAlignment> r = estimate_time_offset(hand, eye, rotation_options());
  ASSERT_TRUE(r.ok()) << r.error().message;
  std::printf("gaps: offset error %.3g ms\n", (r->offset - 0.1234) * 1e3);
  EXPECT_LT(std::abs(r->offset - 0.1234), 1e-5);
}

// 2% gross outlier poses in both logs and 2 ms stamp jitter, at s_p = 1e-3: the outliers are
// removed before the signals are formed, and the error stays at the noise level.
TEST(TimeAlignment, OutliersAndJitterDoNotMoveTheOffset) {
  Scenario st;
  st.noise = 1e-3;
  st.seed = 21;
  Streams s = make(st);
  std::mt19937 rng(77);
  std::normal_distribution<double> g(0, 1);
  std::uniform_real_distribution<double> u(0, 1);
  std::size_t injected = 0;
  for (PoseStream* p : {&s.hand, &s.eye}) {
    for (std::size_t k = 1; k + 1 < p->size(); ++k) p->t[k] += 0.001 * g(rng);  // 1 ms std
    std::sort(p->t.begin(), p->t.end());
    for (lie::Se3d& H : p->pose) {
      if (u(rng) < 0.02) {
        Vector6d e;
        for (int i = 0; i < 6; ++i) e(i) = g(rng);
        H = H * lie::Se3d::exp(e);
        injected += p == &s.eye ? 1 : 0;
      }
    }
  }
  const Result<TimeAlignment> r = estimate_time_offset(s.hand, s.eye);
  ASSERT_TRUE(r.ok()) << r.error().message;
  std::printf(
      "2%% outliers + jitter: error %.3g ms, %zu hand / %zu eye poses removed (%zu eye "
      "outliers injected)\n",
      (r->offset - st.tau) * 1e3, r->hand_outliers, r->eye_outliers, injected);
  EXPECT_LT(std::abs(r->offset - st.tau), 2e-4);
  EXPECT_GE(r->eye_outliers, injected);
  // Without the rejection the spikes dominate the ZNCC (measured: every trial refused).
  TimeAlignmentOptions o;
  o.outlier_threshold = 0;
  const Result<TimeAlignment> raw = estimate_time_offset(s.hand, s.eye, o);
  EXPECT_TRUE(!raw.ok() || std::abs(raw->offset - st.tau) > std::abs(r->offset - st.tau));
}

// 200 ppm over 120 s (24 ms of offset change): recovered within 10 ppm (the required drift
// accuracy), noise-free and at s_p = 1e-3.
TEST(TimeAlignment, DriftRecovered) {
  for (double noise : {0.0, 1e-3}) {
    Scenario st;
    st.drift = 200e-6;
    st.noise = noise;
    st.hand = {0, 121, 100, 0};
    st.eye = {0, 120, 30, 0.0037};
    const Streams s = make(st);
    TimeAlignmentOptions o = rotation_options();
    o.estimate_drift = true;
    const Result<TimeAlignment> r = estimate_time_offset(s.hand, s.eye, o);
    ASSERT_TRUE(r.ok()) << r.error().message;
    std::printf(
        "drift (noise %g): drift %.3f ppm (sigma %.3f), offset error %.3g ms (sigma %.3g), %d "
        "segments\n",
        noise, r->drift * 1e6, r->drift_sigma * 1e6, (r->offset - st.tau) * 1e3,
        r->offset_sigma * 1e3, r->segments_used);
    EXPECT_LT(std::abs(r->drift - 200e-6), 10e-6);
    EXPECT_LT(std::abs(r->offset - st.tau), 2e-4);
    EXPECT_GE(r->segments_used, 3);
    EXPECT_TRUE(std::isfinite(r->drift_sigma));
    EXPECT_LT(r->drift_sigma, 10e-6);
    EXPECT_DOUBLE_EQ(r->reference_time, s.eye.t.front());
    // The clock model maps the last eye stamp to its true hand time.
    const double s_last = s.eye.t.back();
    EXPECT_LT(std::abs(to_hand_time(*r, s_last) -
                       (s_last + st.tau + st.drift * (s_last - s.eye.t.front()))),
              5e-4);
  }
}

// The coarse drift grid on only the central 30 s of a 120 s log (the path long logs take), with
// a negative drift: the segment fit over the whole overlap still recovers it.
TEST(TimeAlignment, DriftWithShortCoarseSearchWindow) {
  Scenario st;
  st.drift = -150e-6;
  st.noise = 1e-3;
  st.seed = 5;
  st.hand = {-1, 121, 100, 0};
  st.eye = {0, 120, 30, 0.0037};
  const Streams s = make(st);
  TimeAlignmentOptions o = rotation_options();
  o.estimate_drift = true;
  o.drift_search_duration = 30;
  const Result<TimeAlignment> r = estimate_time_offset(s.hand, s.eye, o);
  ASSERT_TRUE(r.ok()) << r.error().message;
  std::printf("drift -150 ppm, 30 s coarse window: drift %.3f ppm, offset error %.3g ms\n",
              r->drift * 1e6, (r->offset - st.tau) * 1e3);
  EXPECT_LT(std::abs(r->drift + 150e-6), 10e-6);
  EXPECT_LT(std::abs(r->offset - st.tau), 2e-4);
}

// Without drift in the data the drift search returns ~0.
TEST(TimeAlignment, NoDriftGivesZeroDrift) {
  Scenario st;
  st.hand = {0, 61, 100, 0};
  const Streams s = make(st);
  TimeAlignmentOptions o = rotation_options();
  o.estimate_drift = true;
  const Result<TimeAlignment> r = estimate_time_offset(s.hand, s.eye, o);
  ASSERT_TRUE(r.ok()) << r.error().message;
  EXPECT_LT(std::abs(r->drift), 2e-6);
  EXPECT_LT(std::abs(r->offset - st.tau), 1e-5);
}

// max_offset bounds the search: around the truth it works, excluding it the peak is refused.
TEST(TimeAlignment, MaxOffsetBoundsTheSearch) {
  const Streams s = make({});
  TimeAlignmentOptions o = rotation_options();
  o.max_offset = 0.5;
  const Result<TimeAlignment> r = estimate_time_offset(s.hand, s.eye, o);
  ASSERT_TRUE(r.ok()) << r.error().message;
  EXPECT_LT(std::abs(r->offset - 0.1234), 1e-5);
  o.max_offset = 0.05;  // [-0.05, 0.05] excludes 0.1234
  const Result<TimeAlignment> bad = estimate_time_offset(s.hand, s.eye, o);
  ASSERT_FALSE(bad.ok());
  EXPECT_EQ(bad.error().code, ErrorCode::kAmbiguous);
}

// The FFT path and the direct sums give the same ZNCC at every lag.
TEST(TimeAlignment, FftMatchesDirectSums) {
  Scenario st;
  st.hand = {0, 20, 100, 0};
  st.eye = {0, 15, 30, 0.0037};
  st.noise = 1e-3;
  const Streams s = make(st);
  const SampledSignal a = sample_invariant_signal(s.hand, InvariantSignal::kRotation, 0.1, 0.005);
  SampledSignal b = sample_invariant_signal(s.eye, InvariantSignal::kRotation, 0.1, 0.005);
  for (std::size_t i = 300; i < 500; ++i) b.valid[i] = 0;  // a masked stretch
  const std::vector<double> f = zncc_lags(a, b, -2000, 3000, 100, true);
  const std::vector<double> d = zncc_lags(a, b, -2000, 3000, 100, false);
  ASSERT_EQ(f.size(), d.size());
  double worst = 0;
  for (std::size_t i = 0; i < f.size(); ++i) {
    ASSERT_EQ(std::isfinite(f[i]), std::isfinite(d[i])) << i;
    if (std::isfinite(f[i])) worst = std::max(worst, std::abs(f[i] - d[i]));
  }
  EXPECT_LT(worst, 1e-9);
}

TEST(TimeAlignment, ShortLogsAreRefused) {
  Scenario st;
  st.hand = {0, 1, 100, 0};
  st.eye = {0, 1, 30, 0.0037};
  const Streams s = make(st);
  const Result<TimeAlignment> r = estimate_time_offset(s.hand, s.eye, rotation_options());
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.error().code, ErrorCode::kTooFewSamples);
}

TEST(TimeAlignment, BadArgumentsThrow) {
  const Streams s = make({});
  TimeAlignmentOptions o;
  o.window = 0;
  EXPECT_THROW((void)estimate_time_offset(s.hand, s.eye, o), InvalidArgument);
  o = {};
  o.step = 0.2;  // > window
  EXPECT_THROW((void)estimate_time_offset(s.hand, s.eye, o), InvalidArgument);
  o = {};
  o.max_offset = -1;
  EXPECT_THROW((void)estimate_time_offset(s.hand, s.eye, o), InvalidArgument);
  PoseStream bad = s.eye;
  std::swap(bad.t[3], bad.t[4]);
  EXPECT_THROW((void)estimate_time_offset(s.hand, bad), InvalidArgument);
}

}  // namespace
}  // namespace axxb::invariants
