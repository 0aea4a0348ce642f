// The verdict of calibrate() (axxb/calibrate/verdict.h; docs/trust.md): a corpus of logs that
// cannot determine X, each simulated at pose noise 0, 1e-5 and 1e-3 (rad and m), must be refused
// with a reason that names the problem; good logs at the same noise levels must pass with every
// check ok. The same corpus goes through the CLI (tests/cli/verdict_cli_test.cc) and Python
// (tests/python/test_axxb.py, VerdictTest).
#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <random>
#include <string>
#include <vector>

#include "axxb/calibrate/calibrate.h"
#include "axxb/sim/simulate.h"
#include "support/sim_streams.h"

namespace axxb::calibrate {
namespace {

using lie::Se3d;
using lie::So3d;
using testing::to_stream;

constexpr double kDuration = 30;  // s: long enough for a clear time-offset peak

sim::SimulationResult simulated(double noise, std::uint64_t seed = 3,
                                const std::function<void(sim::SimulationOptions*)>& edit = {}) {
  sim::SimulationOptions o;
  o.seed = seed;
  o.hand.duration = o.eye.duration = kDuration;
  for (sim::StreamOptions* s : {&o.hand, &o.eye}) s->rotation_noise = s->translation_noise = noise;
  if (edit) edit(&o);
  return testing::simulate_or_throw(o);
}

PoseStream mapped(PoseStream s, const std::function<Se3d(const Se3d&)>& f) {
  for (Se3d& p : s.pose) p = f(p);
  return s;
}

// 88 paired poses, one per robot stop, both logs stamped 0, dt, 2 dt, ... (data/usda_ds1: dt = 1
// s, the stop's index): the hand turns by tens of degrees between stops.
std::pair<PoseStream, PoseStream> paired_poses(double noise, double dt) {
  std::mt19937_64 rng(11);
  std::normal_distribution<double> g(0, 1);
  Vector6d x, w;
  x << 0.3, -0.2, 0.5, 0.05, 0.02, 0.1;
  w << -0.1, 0.4, 0.2, 0.5, -0.3, 0.8;
  const Se3d X = Se3d::exp(x), W = Se3d::exp(w);
  PoseStream hand, eye;
  for (int k = 0; k < 88; ++k) {
    Vector6d xi, e;
    for (int i = 0; i < 6; ++i) {
      xi(i) = (i < 3 ? 0.6 : 0.3) * g(rng);
      e(i) = noise * g(rng);
    }
    const Se3d P = Se3d::exp(xi);
    hand.t.push_back(dt * k);
    eye.t.push_back(dt * k);
    hand.pose.push_back(P);
    eye.pose.push_back(W * P * X * Se3d::exp(e));
  }
  return {hand, eye};
}

struct Case {
  const char* name;
  // Words one of which the refusal must contain (the check or the reason that names it).
  std::vector<std::string> reasons;
  std::function<std::pair<PoseStream, PoseStream>(double noise)> make;
};

std::vector<Case> corpus() {
  return {
      {"motionless",
       {"excitation", "weak correlation", "flat"},
       [](double n) {
         const sim::SimulationResult s = simulated(n, 3, [](sim::SimulationOptions* o) {
           o->motion.min_angular_amplitude = 1e-5;
           o->motion.max_angular_amplitude = 2e-5;
           o->motion.min_linear_amplitude = 1e-5;
           o->motion.max_linear_amplitude = 2e-5;
         });
         return std::make_pair(to_stream(s.hand), to_stream(s.eye));
       }},
      {"single_axis",
       {"rotation_axes", "parallel"},
       [](double n) {
         const sim::SimulationResult s = simulated(n, 3, [](sim::SimulationOptions* o) {
           o->motion.kind = sim::MotionKind::kSingleAxis;
         });
         return std::make_pair(to_stream(s.hand), to_stream(s.eye));
       }},
      {"unrelated_recordings",
       {"inlier_fraction", "fit_rotation", "unrelated", "time_offset", "weak correlation"},
       [](double n) {
         return std::make_pair(to_stream(simulated(n, 3).hand), to_stream(simulated(n, 77).eye));
       }},
      {"eye_played_backwards",
       {"inlier_fraction", "fit_rotation", "unrelated", "time_offset"},
       [](double n) {
         const sim::SimulationResult s = simulated(n);
         PoseStream eye = to_stream(s.eye);
         std::reverse(eye.pose.begin(), eye.pose.end());
         return std::make_pair(to_stream(s.hand), eye);
       }},
      {"hand_angles_doubled",
       {"inlier_fraction", "fit_rotation", "unrelated", "time_offset"},
       [](double n) {
         const sim::SimulationResult s = simulated(n);
         PoseStream hand = mapped(to_stream(s.hand), [](const Se3d& p) {
           return Se3d(So3d::exp(2 * p.so3().log()), p.translation());
         });
         return std::make_pair(hand, to_stream(s.eye));
       }},
      {"hand_in_mm",
       {"units"},
       [](double n) {
         const sim::SimulationResult s = simulated(n);
         PoseStream hand = mapped(to_stream(s.hand), [](const Se3d& p) {
           return Se3d(p.so3(), 1000 * p.translation());
         });
         return std::make_pair(hand, to_stream(s.eye));
       }},
      {"paired_poses", {"paired_poses"}, [](double n) { return paired_poses(n, 1.0); }},
      // Stamped as a 10 Hz stream: the steps between stops still give them away.
      {"paired_poses_at_10_hz", {"paired_poses"}, [](double n) { return paired_poses(n, 0.1); }},
      {"eye_inverted",
       {"--invert-eye"},
       [](double n) {
         const sim::SimulationResult s = simulated(n);
         return std::make_pair(to_stream(s.hand), inverted(to_stream(s.eye)));
       }},
  };
}

const double kNoise[] = {0.0, 1e-5, 1e-3};

bool names_one_of(const std::string& text, const std::vector<std::string>& words) {
  for (const std::string& w : words) {
    if (text.find(w) != std::string::npos) return true;
  }
  return false;
}

TEST(Verdict, DegenerateCorpusIsRefusedAtEveryNoiseLevel) {
  for (const Case& c : corpus()) {
    for (double noise : kNoise) {
      const auto [hand, eye] = c.make(noise);
      const Result<Calibration> r = calibrate(hand, eye);
      ASSERT_FALSE(r.ok()) << c.name << " at noise " << noise
                           << ": exit 0 with X t = " << r->X.translation().transpose();
      const std::string& why = r.error().message;
      EXPECT_TRUE(names_one_of(why, c.reasons))
          << c.name << " at noise " << noise << ": refused, but for another reason: " << why;
      std::cout << "[ refused  ] " << c.name << " @ " << noise << ": " << to_string(r.error().code)
                << ": " << why.substr(0, 160) << "\n";
    }
  }
}

TEST(Verdict, GoodLogsPassWithEveryCheckOk) {
  for (double noise : kNoise) {
    const sim::SimulationResult s = simulated(noise);
    const Result<Calibration> r = calibrate(to_stream(s.hand), to_stream(s.eye));
    ASSERT_TRUE(r.ok()) << "noise " << noise << ": " << r.error().message;
    EXPECT_TRUE(r->verdict.ok());
    for (const Check& k : r->verdict.checks) {
      EXPECT_TRUE(k.ok) << "noise " << noise << ": " << k.name << ": " << k.message;
    }
    EXPECT_LT((s.X.so3().inverse() * r->X.so3()).angle(), 1e-2);
  }
}

// The paired-poses check looks at stamps and steps, not at a shared clock: continuous streams
// sampled at the same stamps (one tracker logging both bodies) are not paired poses.
TEST(Verdict, ContinuousStreamsOnOneClockAreNotPairedPoses) {
  const sim::SimulationResult s = simulated(1e-3);
  const PoseStream hand = to_stream(s.hand);
  const PoseStream eye = mapped(hand, [&](const Se3d& p) { return s.W * p * s.X; });
  const Result<Calibration> r = calibrate(hand, eye);
  ASSERT_TRUE(r.ok()) << r.error().message;
  for (const Check& k : r->verdict.checks) {
    if (k.name == "paired_poses") EXPECT_TRUE(k.ok) << k.message;
  }
  EXPECT_LT((s.X.so3().inverse() * r->X.so3()).angle(), 1e-2);
}

// force returns the refused answer with the failed checks; without it the same data are an error
// whose message lists exactly the failed checks of the forced verdict.
TEST(Verdict, ForceReturnsTheAnswerWithTheFailedChecks) {
  const sim::SimulationResult s = simulated(
      1e-3, 3, [](sim::SimulationOptions* o) { o->motion.kind = sim::MotionKind::kSingleAxis; });
  CalibrateOptions o;
  o.force = true;
  const Result<Calibration> forced = calibrate(to_stream(s.hand), to_stream(s.eye), o);
  ASSERT_TRUE(forced.ok()) << forced.error().message;
  EXPECT_FALSE(forced->verdict.ok());
  const Result<Calibration> refused = calibrate(to_stream(s.hand), to_stream(s.eye));
  ASSERT_FALSE(refused.ok());
  EXPECT_EQ(refused.error().code, ErrorCode::kNotDetermined);
  EXPECT_EQ(refused.error().message, forced->verdict.refusal("X").message);
  bool axes_failed = false;
  for (const Check& k : forced->verdict.checks) axes_failed |= k.name == "rotation_axes" && !k.ok;
  EXPECT_TRUE(axes_failed);
}

// The unit check names the mix-up and its ratio, which the fit checks alone would not.
TEST(Verdict, UnitMixUpIsNamed) {
  const sim::SimulationResult s = simulated(1e-3);
  PoseStream hand = mapped(to_stream(s.hand),
                           [](const Se3d& p) { return Se3d(p.so3(), 1000 * p.translation()); });
  CalibrateOptions o;
  o.force = true;
  const Result<Calibration> r = calibrate(hand, to_stream(s.eye), o);
  ASSERT_TRUE(r.ok()) << r.error().message;
  for (const Check& k : r->verdict.checks) {
    if (k.name != "units") continue;
    EXPECT_FALSE(k.ok);
    EXPECT_NEAR(k.value, 1e-3, 1e-4);
    EXPECT_NE(k.advice.find("hand in mm, eye in m"), std::string::npos) << k.advice;
    return;
  }
  FAIL() << "no units check";
}

}  // namespace
}  // namespace axxb::calibrate
