// Tests of axxb/calibrate/conventions.h on simulated logs (axxb/sim): an inverted eye log or an
// inverted hand log is detected and named; the single inversions are duals that fit alike;
// inverting both logs, or swapping them, is not detectable (and is not reported); correct logs
// pass untouched; auto's choice recovers X from an inverted eye log.
#include "axxb/calibrate/conventions.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cstdio>
#include <map>
#include <stdexcept>

#include "axxb/calibrate/calibrate.h"
#include "axxb/invariants/time_alignment.h"
#include "axxb/io/pose_io.h"
#include "axxb/lie/metrics.h"
#include "axxb/sim/simulate.h"
#include "support/sim_streams.h"

namespace axxb::calibrate {
namespace {

using lie::Se3d;
using ::testing::HasSubstr;

using testing::to_stream;

// 30 s, hand 100 Hz, eye 25 Hz, tau = 0.12 s; noise 1 mrad / 1 mm (noisy) or none (exact).
const sim::SimulationResult& simulated(bool noisy) {
  static std::map<bool, sim::SimulationResult> cache;
  auto it = cache.find(noisy);
  if (it == cache.end()) {
    sim::SimulationOptions o;
    o.seed = 21;
    o.hand = sim::StreamOptions::at_rate(100);
    o.eye = sim::StreamOptions::at_rate(25);
    o.hand.duration = o.eye.duration = 30;
    o.time_offset = 0.12;
    if (!noisy) {
      for (sim::StreamOptions* s : {&o.hand, &o.eye}) s->rotation_noise = s->translation_noise = 0;
    }
    Result<sim::SimulationResult> r = sim::simulate(o);
    if (!r.ok()) throw std::runtime_error("simulate failed: " + r.error().message);
    it = cache.emplace(noisy, std::move(r).value()).first;
  }
  return it->second;
}

ConventionOptions all() {
  ConventionOptions o;
  o.evaluate_all = true;
  return o;
}

class Conventions : public ::testing::TestWithParam<bool> {};

TEST_P(Conventions, CorrectLogsPassUntouched) {
  const sim::SimulationResult& s = simulated(GetParam());
  const ConventionCheck c =
      check_stream_conventions(to_stream(s.hand), to_stream(s.eye), s.options.time_offset);
  EXPECT_TRUE(c.consistent) << c.summary;
  EXPECT_FALSE(c.mistake);
  EXPECT_FALSE(c.invert_hand || c.invert_eye);
  ASSERT_EQ(c.checked.size(), 3u);
  EXPECT_TRUE(c.checked[0].evaluated && c.checked[0].X);
  // Cheap when fine: the alternatives are not fitted.
  EXPECT_FALSE(c.checked[1].evaluated);
  EXPECT_FALSE(c.checked[2].evaluated);
  EXPECT_LE(c.checked[0].ratio, 3.0);
  EXPECT_GT(c.motions, 200u);
}

TEST_P(Conventions, InvertedEyeLogIsDetected) {
  const sim::SimulationResult& s = simulated(GetParam());
  const ConventionCheck c = check_stream_conventions(to_stream(s.hand), inverted(to_stream(s.eye)),
                                                     s.options.time_offset);
  ASSERT_TRUE(c.mistake) << c.summary;
  EXPECT_TRUE(c.invert_eye);
  EXPECT_FALSE(c.invert_hand);
  // As given the residual is far above the noise; with the eye inverted it is at the noise.
  EXPECT_GT(c.checked[0].ratio, 50.0) << c.summary;
  EXPECT_LE(c.checked[1].ratio, 3.0) << c.summary;
  // Park-Martin's X under the eye-inverted hypothesis is the true X.
  ASSERT_TRUE(c.checked[1].X.has_value());
  const double tol = GetParam() ? 5e-3 : 3e-4;  // exact: eye-log interpolation error
  EXPECT_LT(lie::rotation_error(c.checked[1].X->so3(), s.X.so3()), tol);
  const Error e = convention_error(c);
  EXPECT_EQ(e.code, ErrorCode::kInconsistent);
  EXPECT_THAT(e.message, HasSubstr("--invert-eye"));
  EXPECT_THAT(e.message, HasSubstr("--invert-hand"));
  // With --invert-eye already given, the advice is to drop it.
  EXPECT_THAT(convention_error(c, false, true).message, HasSubstr("drop --invert-eye"));
}

TEST_P(Conventions, InvertedHandLogIsDetected) {
  const sim::SimulationResult& s = simulated(GetParam());
  const ConventionCheck c = check_stream_conventions(inverted(to_stream(s.hand)), to_stream(s.eye),
                                                     s.options.time_offset);
  ASSERT_TRUE(c.mistake) << c.summary;
  EXPECT_GT(c.checked[0].ratio, 50.0) << c.summary;
  EXPECT_LE(c.checked[2].ratio, 3.0) << c.summary;
  // The hand-inverted hypothesis recovers the true X ...
  ASSERT_TRUE(c.checked[2].X.has_value());
  const double tol = GetParam() ? 5e-3 : 3e-4;  // exact: eye-log interpolation error
  EXPECT_LT(lie::rotation_error(c.checked[2].X->so3(), s.X.so3()), tol);
  // ... and the eye-inverted one (its dual) fits as well, with X = W^-1: the residuals cannot
  // tell which log is inverted, so the error names both flags.
  EXPECT_LE(c.checked[1].ratio, 3.0) << c.summary;
  ASSERT_TRUE(c.checked[1].X.has_value());
  EXPECT_LT(lie::rotation_error(c.checked[1].X->so3(), s.W.inverse().so3()), tol);
  EXPECT_THAT(convention_error(c).message, HasSubstr("--invert-hand"));
  EXPECT_THAT(convention_error(c, true, false).message, HasSubstr("drop --invert-hand"));
}

TEST_P(Conventions, BothInvertedOrSwappedAreNotDetectable) {
  const sim::SimulationResult& s = simulated(GetParam());
  // Both inverted: the dual problem fits exactly (X' = W^-1).
  const ConventionCheck both = check_stream_conventions(
      inverted(to_stream(s.hand)), inverted(to_stream(s.eye)), s.options.time_offset, all());
  EXPECT_TRUE(both.consistent) << both.summary;
  EXPECT_FALSE(both.mistake);
  ASSERT_TRUE(both.checked[0].X.has_value());
  const double tol = GetParam() ? 5e-3 : 3e-4;  // exact: eye-log interpolation error
  EXPECT_LT(lie::rotation_error(both.checked[0].X->so3(), s.W.inverse().so3()), tol);
  // Swapped: P = W^-1 Q X^-1 fits exactly with X^-1 (the offset changes sign).
  const ConventionCheck swapped =
      check_stream_conventions(to_stream(s.eye), to_stream(s.hand), -s.options.time_offset, all());
  EXPECT_TRUE(swapped.consistent) << swapped.summary;
  EXPECT_FALSE(swapped.mistake);
  ASSERT_TRUE(swapped.checked[0].X.has_value());
  EXPECT_LT(lie::rotation_error(swapped.checked[0].X->so3(), s.X.inverse().so3()), tol);
}

TEST_P(Conventions, AutoRecoversXFromAnInvertedEyeLog) {
  if (!GetParam()) GTEST_SKIP() << "the noisy logs suffice for the full pipeline";
  const sim::SimulationResult& s = simulated(GetParam());
  const PoseStream hand = to_stream(s.hand);
  const PoseStream eye = inverted(to_stream(s.eye));
  const ConventionCheck c = check_stream_conventions(hand, eye, s.options.time_offset);
  ASSERT_TRUE(c.mistake && c.invert_eye && !c.invert_hand) << c.summary;
  // What `--conventions auto` does: apply the chosen inversion and calibrate.
  Result<Calibration> r = calibrate::calibrate(hand, c.invert_eye ? inverted(eye) : eye);
  ASSERT_TRUE(r.ok()) << r.error().message;
  EXPECT_LT(lie::rotation_error(r.value().X.so3(), s.X.so3()), 2e-3);
  EXPECT_LT((r.value().X.translation() - s.X.translation()).norm(), 5e-3);
}

INSTANTIATE_TEST_SUITE_P(NoiseFreeAndNoisy, Conventions, ::testing::Values(false, true),
                         [](const auto& info) { return info.param ? "noisy" : "exact"; });

TEST(Conventions, PairedPosesInvertedEyeDetected) {
  const sim::SimulationResult& s = simulated(true);
  // Paired absolute poses (axxb solve --hand --eye): every 5th noisy eye pose with the exact
  // hand pose at its capture time, P = W^-1 Q_true X^-1.
  std::vector<Se3d> P, Q, Qi;
  for (std::size_t k = 0; k < s.eye.stamps.size(); k += 5) {
    P.push_back(s.W.inverse() * s.eye.true_poses[k] * s.X.inverse());
    Q.push_back(s.eye.poses[k]);
    Qi.push_back(s.eye.poses[k].inverse());
  }
  const ConventionCheck ok = check_pose_conventions(P, Q);
  EXPECT_TRUE(ok.consistent) << ok.summary;
  EXPECT_FALSE(ok.mistake);
  const ConventionCheck bad = check_pose_conventions(P, Qi);
  ASSERT_TRUE(bad.mistake) << bad.summary;
  EXPECT_TRUE(bad.invert_eye);
  EXPECT_LT(lie::rotation_error(bad.checked[1].X->so3(), s.X.so3()), 5e-3);
}

TEST(Conventions, HandRotatingWhileTheEyeDoesNotIsUnrelated) {
  const sim::SimulationResult& s = simulated(true);
  // The eye log keeps its translations but never rotates: no X relates its motions to the
  // hand's (A X = X B keeps the rotation angle). Inverting a log cannot fix that.
  PoseStream eye = to_stream(s.eye);
  for (Se3d& Q : eye.pose) Q = Se3d(lie::So3d(), Q.translation());
  const ConventionCheck c = check_stream_conventions(to_stream(s.hand), eye, s.options.time_offset);
  EXPECT_TRUE(c.unrelated) << c.summary;
  EXPECT_FALSE(c.mistake);
  EXPECT_GT(c.hand_angle_deg, 1.0);
  EXPECT_LT(c.eye_angle_deg, 1e-9);
  const Error e = unrelated_error(c);
  EXPECT_EQ(e.code, ErrorCode::kInconsistent);
  EXPECT_THAT(e.message, HasSubstr("cannot be related by any X"));
  // Correct logs are not unrelated.
  EXPECT_FALSE(check_stream_conventions(to_stream(s.hand), to_stream(s.eye), s.options.time_offset)
                   .unrelated);
}

// Prints every hypothesis (the figures of docs/robustness.md) and checks the verdicts.
void print(const char* what, const ConventionCheck& c) {
  std::printf("%s: %zu motions, noise (median angle disagreement) %.4g deg, expected %.4g deg\n",
              what, c.motions, c.noise_rotation_deg, c.expected_residual_deg);
  for (const ConventionHypothesis& h : c.checked) {
    if (h.X) {
      std::printf("  %-14s median %.4g deg  rms %.4g deg  ratio %.4g\n",
                  hypothesis_name(h.invert_hand, h.invert_eye), h.rotation_median_deg,
                  h.rotation_rms_deg, h.ratio);
    }
  }
}

PoseStream read_stream(const std::string& name) {
  const io::PoseLog log =
      io::read_pose_file(std::string(AXXB_DATA_DIR) + "/robot_arm_real/" + name);
  PoseStream s;
  s.t = log.stamps;
  s.pose = log.poses;
  return s;
}

// The ETH robot-arm logs (data/robot_arm_real): as given they pass; with the eye log inverted
// (the mistake the ETH tool cannot see) the check finds it.
TEST(Conventions, RealRobotArmLogs) {
  const PoseStream hand = read_stream("hand.tum"), eye = read_stream("eye.tum");
  Result<invariants::TimeAlignment> a = invariants::estimate_time_offset(hand, eye);
  ASSERT_TRUE(a.ok()) << a.error().message;
  const double tau = a.value().offset;
  const ConventionCheck ok = check_stream_conventions(hand, eye, tau, all());
  print("robot_arm_real as given", ok);
  EXPECT_TRUE(ok.consistent) << ok.summary;
  EXPECT_FALSE(ok.mistake || ok.unrelated);
  const ConventionCheck bad = check_stream_conventions(hand, inverted(eye), tau);
  print("robot_arm_real, eye log inverted", bad);
  EXPECT_TRUE(bad.mistake) << bad.summary;
  EXPECT_TRUE(bad.invert_eye);
  const ConventionCheck bad_hand = check_stream_conventions(inverted(hand), eye, tau);
  print("robot_arm_real, hand log inverted", bad_hand);
  EXPECT_TRUE(bad_hand.mistake) << bad_hand.summary;
}

TEST(Conventions, SimulatedFigures) {
  for (bool noisy : {false, true}) {
    const sim::SimulationResult& s = simulated(noisy);
    const double tau = s.options.time_offset;
    const PoseStream hand = to_stream(s.hand), eye = to_stream(s.eye);
    const char* n = noisy ? "simulated 1 mrad / 1 mm" : "simulated noise-free";
    const ConventionCheck a = check_stream_conventions(hand, eye, tau, all());
    const ConventionCheck b = check_stream_conventions(hand, inverted(eye), tau, all());
    std::printf("%s\n", n);
    print("  as given", a);
    print("  eye log inverted", b);
    EXPECT_TRUE(a.consistent && !a.mistake);
    EXPECT_TRUE(b.mistake);
  }
}

TEST(Conventions, MotionsWithoutRotationAreDegenerate) {
  const sim::SimulationResult& s = simulated(false);
  PoseStream hand = to_stream(s.hand), eye = to_stream(s.eye);
  for (Se3d& P : hand.pose) P = Se3d(lie::So3d(), P.translation());
  for (Se3d& Q : eye.pose) Q = Se3d(lie::So3d(), Q.translation());
  const ConventionCheck c = check_stream_conventions(hand, eye, s.options.time_offset);
  EXPECT_TRUE(c.degenerate) << c.summary;
  EXPECT_FALSE(c.mistake || c.unrelated);
  ASSERT_TRUE(c.checked[0].error.has_value());
  EXPECT_EQ(c.checked[0].error->code, ErrorCode::kDegenerateMotion);
  EXPECT_THAT(c.checked[0].error->message, HasSubstr("pure translations"));
}

TEST(Conventions, InconclusiveAndBadInput) {
  const sim::SimulationResult& s = simulated(false);
  // Two poses give one motion: too few to check, never a mistake.
  const std::vector<Se3d> P(s.hand.poses.begin(), s.hand.poses.begin() + 2);
  const std::vector<Se3d> Q(s.eye.poses.begin(), s.eye.poses.begin() + 2);
  const ConventionCheck c = check_pose_conventions(P, Q);
  EXPECT_FALSE(c.mistake);
  EXPECT_THAT(c.summary, HasSubstr("inconclusive"));
  EXPECT_FALSE(c.degenerate);  // too few motions is not degenerate motion
  EXPECT_THROW(convention_error(c), InvalidArgument);
  EXPECT_THROW(unrelated_error(c), InvalidArgument);
  EXPECT_THROW(check_pose_conventions(P, {Q[0]}), InvalidArgument);
  ConventionOptions o;
  o.window = 0;
  EXPECT_THROW(check_stream_conventions(to_stream(s.hand), to_stream(s.eye), 0.12, o),
               InvalidArgument);
  EXPECT_EQ(parse_convention_mode("auto"), ConventionMode::kAuto);
  EXPECT_STREQ(to_string(ConventionMode::kCheck), "check");
  EXPECT_THROW(parse_convention_mode("on"), InvalidArgument);
  EXPECT_STREQ(hypothesis_name(false, true), "eye inverted");
}

}  // namespace
}  // namespace axxb::calibrate
