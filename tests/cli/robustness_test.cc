// End-to-end robustness tests through the `axxb` binary: the convention check of `axxb
// calibrate` and `axxb solve --hand --eye` (an inverted eye or hand log fails with exit 1
// naming the flag, --conventions auto recovers X, correct logs pass untouched, off skips the
// check), and degenerate motion (pure translations, rotation about one axis, too little
// rotation, the hand rotating while the eye does not) exiting 1 with an explanation, for both
// subcommands. The logs are written here from closed-form trajectories (axxb::lie only).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "axxb/lie/se3.h"
#include "cli_run.h"

namespace {

using axxb::Vector6d;
using axxb::lie::Se3d;
using axxb_test::CliRun;
using axxb_test::Scratch;

// Amplitudes (rad, m) of the exponential coordinates of the hand pose P(t) = P0 exp(xi(t)),
// xi_i(t) = amp_i sin(f_i t + phase_i), with incommensurate frequencies.
struct Motion {
  Vector6d amp;
};

Motion general() {
  Motion m;
  m.amp << 0.6, 0.5, 0.7, 0.3, 0.2, 0.25;
  return m;
}

const Se3d& P0() {
  static const Se3d p = [] {
    Vector6d x;
    x << 0.3, -0.2, 0.5, 0.4, 0.1, 0.6;
    return Se3d::exp(x);
  }();
  return p;
}
const Se3d& X_true() {
  static const Se3d x = [] {
    Vector6d v;
    v << 0.4, 1.1, -0.7, 0.05, -0.12, 0.08;
    return Se3d::exp(v);
  }();
  return x;
}
const Se3d& W_true() {
  static const Se3d w = [] {
    Vector6d v;
    v << -1.2, 0.3, 0.9, 1.5, -0.4, 0.7;
    return Se3d::exp(v);
  }();
  return w;
}

// Three sinusoids per component with incommensurate frequencies, so that no time shift makes
// the motion repeat (the time alignment refuses periodic motion as ambiguous).
Se3d hand_pose(double t, const Motion& m) {
  static const double f[6] = {0.71, 1.13, 0.93, 0.57, 1.37, 0.83};
  Vector6d xi;
  for (int i = 0; i < 6; ++i) {
    xi(i) = m.amp(i) * (std::sin(f[i] * t + 0.9 * i) + 0.6 * std::sin(2.3 * f[i] * t + 1.7 * i) +
                        0.4 * std::sin(0.37 * f[i] * t * (1 + 0.01 * t) + 0.3 * i));
  }
  return P0() * Se3d::exp(xi);
}

std::string tum_line(double t, const Se3d& H) {
  const Eigen::Quaterniond q = H.so3().quaternion();
  const Eigen::Vector3d& p = H.translation();
  char buf[512];
  std::snprintf(buf, sizeof buf, "%.17g %.17g %.17g %.17g %.17g %.17g %.17g %.17g\n", t, p.x(),
                p.y(), p.z(), q.x(), q.y(), q.z(), q.w());
  return buf;
}

// Hand log at 100 Hz and eye log at 25 Hz over 30 s, Q(s) = W P(s + tau) X with tau = 0.12 s
// (eye capture instants on hand stamps, so the interpolation is exact). `eye_rotates = false`
// keeps only the eye translations.
struct Logs {
  std::string hand, eye, eye_inverted, hand_inverted;
};
Logs make_logs(const Motion& m, bool eye_rotates = true) {
  Logs l;
  for (int k = 0; k <= 3000; ++k) {
    const double t = 0.01 * k;
    const Se3d P = hand_pose(t, m);
    l.hand += tum_line(t, P);
    l.hand_inverted += tum_line(t, P.inverse());
  }
  for (int k = 0; k * 4 + 12 <= 3000; ++k) {
    const double s = 0.04 * k;
    Se3d Q = W_true() * hand_pose(0.01 * (4 * k + 12), m) * X_true();
    if (!eye_rotates) Q = Se3d(axxb::lie::So3d(), Q.translation());
    l.eye += tum_line(s, Q);
    l.eye_inverted += tum_line(s, Q.inverse());
  }
  return l;
}

double rotation_error(const Se3d& a, const Se3d& b) {
  return (a.so3().inverse() * b.so3()).angle();
}

Se3d x_of(const nlohmann::json& j) {
  Eigen::Matrix4d M;
  for (int i = 0; i < 4; ++i)
    for (int k = 0; k < 4; ++k) M(i, k) = j.at("X").at("matrix").at(i).at(k).get<double>();
  return Se3d::from_matrix(M, 1e-9);
}

bool has(const std::string& s, const std::string& what) {
  return s.find(what) != std::string::npos;
}

class CliConventions : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    const Logs l = make_logs(general());
    s_ = new Scratch;
    axxb_test::spit(s_->path("hand.tum"), l.hand);
    axxb_test::spit(s_->path("eye.tum"), l.eye);
    axxb_test::spit(s_->path("eye_inv.tum"), l.eye_inverted);
    axxb_test::spit(s_->path("hand_inv.tum"), l.hand_inverted);
  }
  static void TearDownTestSuite() { delete s_; }
  static std::string p(const std::string& n) { return s_->path(n); }
  static CliRun run(const std::string& args) { return s_->run(args); }
  static Scratch* s_;
};
Scratch* CliConventions::s_ = nullptr;

TEST_F(CliConventions, CalibrateCorrectLogsPassUntouched) {
  const CliRun r = run("calibrate --hand " + p("hand.tum") + " --eye " + p("eye.tum"));
  ASSERT_EQ(r.code, 0) << r.err;
  const nlohmann::json j = nlohmann::json::parse(r.out);
  const nlohmann::json& c = j.at("conventions");
  EXPECT_EQ(c.at("mode"), "check");
  EXPECT_EQ(c.at("hand"), "as-is");
  EXPECT_EQ(c.at("eye"), "as-is");
  EXPECT_FALSE(c.at("changed_by_auto").get<bool>());
  ASSERT_EQ(c.at("checked").size(), 1u);  // the alternatives are not fitted when the logs fit
  EXPECT_EQ(c.at("checked")[0].at("hypothesis"), "as-is");
  EXPECT_LT(rotation_error(x_of(j), X_true()), 1e-6);
}

TEST_F(CliConventions, CalibrateInvertedEyeLogFailsNamingTheFlag) {
  const CliRun r = run("calibrate --hand " + p("hand.tum") + " --eye " + p("eye_inv.tum"));
  EXPECT_EQ(r.code, 1) << r.out;
  EXPECT_TRUE(has(r.err, "axxb: error: calibrate: inconsistent: one log is stored inverted"))
      << r.err;
  EXPECT_TRUE(has(r.err, "use --invert-eye")) << r.err;
  EXPECT_TRUE(has(r.err, "--invert-hand")) << r.err;
  EXPECT_TRUE(r.out.empty());
  // The flag it names fixes it.
  const CliRun f =
      run("calibrate --hand " + p("hand.tum") + " --eye " + p("eye_inv.tum") + " --invert-eye");
  ASSERT_EQ(f.code, 0) << f.err;
  EXPECT_LT(rotation_error(x_of(nlohmann::json::parse(f.out)), X_true()), 1e-6);
}

TEST_F(CliConventions, CalibrateInvertedHandLogFailsNamingTheFlag) {
  const CliRun r = run("calibrate --hand " + p("hand_inv.tum") + " --eye " + p("eye.tum"));
  EXPECT_EQ(r.code, 1) << r.out;
  EXPECT_TRUE(has(r.err, "use --invert-hand")) << r.err;
  const CliRun f =
      run("calibrate --hand " + p("hand_inv.tum") + " --eye " + p("eye.tum") + " --invert-hand");
  ASSERT_EQ(f.code, 0) << f.err;
  EXPECT_LT(rotation_error(x_of(nlohmann::json::parse(f.out)), X_true()), 1e-6);
  // A flag given by mistake is named too: "drop --invert-eye".
  const CliRun g =
      run("calibrate --hand " + p("hand.tum") + " --eye " + p("eye.tum") + " --invert-eye");
  EXPECT_EQ(g.code, 1);
  EXPECT_TRUE(has(g.err, "drop --invert-eye")) << g.err;
}

TEST_F(CliConventions, CalibrateAutoRecoversXAndSaysWhatItDid) {
  const CliRun r = run("calibrate --hand " + p("hand.tum") + " --eye " + p("eye_inv.tum") +
                       " --conventions auto");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_TRUE(has(r.err, "axxb: warning: --conventions auto: the eye log")) << r.err;
  const nlohmann::json j = nlohmann::json::parse(r.out);
  const nlohmann::json& c = j.at("conventions");
  EXPECT_EQ(c.at("mode"), "auto");
  EXPECT_EQ(c.at("eye"), "inverted");
  EXPECT_EQ(c.at("hand"), "as-is");
  EXPECT_TRUE(c.at("changed_by_auto").get<bool>());
  ASSERT_EQ(c.at("checked").size(), 3u);
  EXPECT_GT(c.at("checked")[0].at("ratio_to_noise").get<double>(), 3.0);
  EXPECT_EQ(c.at("checked")[1].at("hypothesis"), "eye inverted");
  EXPECT_LT(rotation_error(x_of(j), X_true()), 1e-6);
  // off: no check, no "checked" entries.
  const CliRun o =
      run("calibrate --hand " + p("hand.tum") + " --eye " + p("eye.tum") + " --conventions off");
  ASSERT_EQ(o.code, 0) << o.err;
  EXPECT_EQ(nlohmann::json::parse(o.out).at("conventions").at("checked").size(), 0u);
  EXPECT_EQ(
      run("calibrate --hand " + p("hand.tum") + " --eye " + p("eye.tum") + " --conventions maybe")
          .code,
      2);
}

// `axxb solve --hand --eye`: paired absolute poses (every 4th hand pose with its eye pose).
TEST_F(CliConventions, SolvePairedPosesInvertedEye) {
  std::string P, Q, Qi;
  for (int k = 0; k < 40; ++k) {
    const Se3d H = hand_pose(0.7 * k, general());
    const Se3d E = W_true() * H * X_true();
    P += tum_line(k, H);
    Q += tum_line(k, E);
    Qi += tum_line(k, E.inverse());
  }
  axxb_test::spit(p("P.tum"), P);
  axxb_test::spit(p("Q.tum"), Q);
  axxb_test::spit(p("Qi.tum"), Qi);
  const CliRun ok = run("solve --hand " + p("P.tum") + " --eye " + p("Q.tum"));
  ASSERT_EQ(ok.code, 0) << ok.err;
  EXPECT_EQ(nlohmann::json::parse(ok.out).at("conventions").at("eye"), "as-is");
  const CliRun bad = run("solve --hand " + p("P.tum") + " --eye " + p("Qi.tum"));
  EXPECT_EQ(bad.code, 1);
  EXPECT_TRUE(has(bad.err, "use --invert-eye")) << bad.err;
  const CliRun fix =
      run("solve --hand " + p("P.tum") + " --eye " + p("Qi.tum") + " --conventions auto");
  ASSERT_EQ(fix.code, 0) << fix.err;
  const nlohmann::json j = nlohmann::json::parse(fix.out);
  EXPECT_EQ(j.at("conventions").at("eye"), "inverted");
  EXPECT_LT(rotation_error(x_of(j), X_true()), 1e-9);
}

// Degenerate motion: each case exits 1 with an explanation, for `axxb calibrate` (stamped logs)
// and `axxb solve --hand --eye` (paired poses).
struct Degenerate {
  const char* name;
  Motion motion;
  bool eye_rotates;
  std::vector<const char*> calibrate_words;  // one of these is in the message
  std::vector<const char*> solve_words;
};

class CliDegenerate : public ::testing::TestWithParam<Degenerate> {};

std::string found(const std::string& err, const std::vector<const char*>& words) {
  for (const char* w : words)
    if (has(err, w)) return w;
  return "";
}

TEST_P(CliDegenerate, CalibrateExitsOneWithAnExplanation) {
  const Degenerate& d = GetParam();
  Scratch s;
  const Logs l = make_logs(d.motion, d.eye_rotates);
  axxb_test::spit(s.path("hand.tum"), l.hand);
  axxb_test::spit(s.path("eye.tum"), l.eye);
  const CliRun r = s.run("calibrate --hand " + s.path("hand.tum") + " --eye " + s.path("eye.tum"));
  EXPECT_EQ(r.code, 1) << r.out;
  EXPECT_TRUE(has(r.err, "axxb: error: ")) << r.err;
  EXPECT_NE(found(r.err, d.calibrate_words), "") << r.err;
  EXPECT_TRUE(r.out.empty());
}

TEST_P(CliDegenerate, SolveExitsOneWithAnExplanation) {
  const Degenerate& d = GetParam();
  Scratch s;
  std::string P, Q;
  for (int k = 0; k < 40; ++k) {
    const Se3d H = hand_pose(0.7 * k, d.motion);
    Se3d E = W_true() * H * X_true();
    if (!d.eye_rotates) E = Se3d(axxb::lie::So3d(), E.translation());
    P += tum_line(k, H);
    Q += tum_line(k, E);
  }
  axxb_test::spit(s.path("P.tum"), P);
  axxb_test::spit(s.path("Q.tum"), Q);
  const CliRun r = s.run("solve --hand " + s.path("P.tum") + " --eye " + s.path("Q.tum"));
  EXPECT_EQ(r.code, 1) << r.out;
  EXPECT_TRUE(has(r.err, "axxb: error: ")) << r.err;
  EXPECT_NE(found(r.err, d.solve_words), "") << r.err;
  EXPECT_TRUE(r.out.empty());
}

Motion with(double r0, double r1, double r2) {
  Motion m = general();
  m.amp(0) = r0;
  m.amp(1) = r1;
  m.amp(2) = r2;
  return m;
}

INSTANTIATE_TEST_SUITE_P(
    Robustness, CliDegenerate,
    ::testing::Values(Degenerate{"PureTranslations",
                                 with(0, 0, 0),
                                 true,
                                 {"pure translations", "degenerate_motion"},
                                 {"pure translations"}},
                      Degenerate{"RotationAboutOneAxis",
                                 with(0, 0, 0.7),
                                 true,
                                 {"parallel", "degenerate_motion"},
                                 {"parallel"}},
                      Degenerate{"TooLittleRotation",
                                 with(5e-8, 4e-8, 6e-8),
                                 true,
                                 {"too little rotation", "pure translations", "degenerate_motion"},
                                 {"too little rotation", "pure translations"}},
                      Degenerate{"HandRotatesEyeDoesNot",
                                 general(),
                                 false,
                                 {"cannot be related by any X", "inconsistent", "ambiguous"},
                                 {"cannot be related by any X"}}),
    [](const auto& info) { return std::string(info.param.name); });

}  // namespace
