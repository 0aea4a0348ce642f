// The verdict through the `axxb` binary (docs/trust.md): logs that cannot determine X, written by
// `axxb simulate` at pose noise 0, 1e-5 and 1e-3 and edited here, exit 1 naming the problem;
// good logs exit 0 with "verdict": {"ok": true}; --force answers with "ok": false; --report
// writes the HTML with the verdict first also for a refusal. The library's own corpus is
// tests/calibrate/verdict_test.cc.
#include <gtest/gtest.h>

#include <functional>
#include <nlohmann/json.hpp>
#include <string>

#include "axxb/io/pose_io.h"
#include "cli_run.h"

namespace {

using axxb::lie::Se3d;
using axxb_test::CliRun;
using axxb_test::Scratch;

bool has(const std::string& s, const std::string& part) {
  return s.find(part) != std::string::npos;
}

const char* const kNoise[] = {"0", "1e-5", "1e-3"};

class CliVerdict : public ::testing::Test {
 protected:
  // `axxb simulate` into DIR (30 s, seed 3) with the given noise and extra options.
  void simulate(const std::string& dir, const std::string& noise, const std::string& extra = "") {
    const CliRun r =
        s_.run("simulate --out " + s_.path(dir) + " --duration 30 --seed 3 --rot-noise " + noise +
               " --trans-noise " + noise + " " + extra);
    ASSERT_EQ(r.code, 0) << r.err;
  }
  // Rewrites DIR/NAME.tum with every pose mapped by f.
  void edit(const std::string& dir, const std::string& name,
            const std::function<Se3d(const Se3d&)>& f) {
    const std::string p = s_.path(dir) + "/" + name + ".tum";
    axxb::io::PoseLog log = axxb::io::read_pose_file(p);
    for (Se3d& h : log.poses) h = f(h);
    axxb::io::write_tum_file(p, log.stamps, log.poses);
  }
  CliRun calibrate(const std::string& dir, const std::string& extra = "") const {
    return s_.run("calibrate --hand " + s_.path(dir) + "/hand.tum --eye " + s_.path(dir) +
                  "/eye.tum " + extra);
  }
  Scratch s_;
};

TEST_F(CliVerdict, GoodLogsPass) {
  for (const std::string n : kNoise) {
    simulate("good" + n, n);
    const CliRun r = calibrate("good" + n);
    ASSERT_EQ(r.code, 0) << n << ": " << r.err;
    const nlohmann::json j = nlohmann::json::parse(r.out);
    EXPECT_TRUE(j.at("verdict").at("ok").get<bool>()) << n;
    EXPECT_GE(j.at("verdict").at("checks").size(), 10u);
  }
}

TEST_F(CliVerdict, DegenerateLogsExit1NamingTheProblem) {
  for (const std::string n : kNoise) {
    simulate("still" + n, n,
             "--min-rot-amplitude 1e-5 --max-rot-amplitude 2e-5 --min-trans-amplitude 1e-5 "
             "--max-trans-amplitude 2e-5");
    CliRun r = calibrate("still" + n);
    EXPECT_EQ(r.code, 1) << n << ": " << r.out;
    EXPECT_TRUE(has(r.err, "excitation") || has(r.err, "weak correlation")) << r.err;

    simulate("axis" + n, n, "--motion single_axis --axis 0 0 1");
    r = calibrate("axis" + n);
    EXPECT_EQ(r.code, 1) << n << ": " << r.out;
    EXPECT_TRUE(has(r.err, "rotation_axes") || has(r.err, "parallel")) << r.err;

    simulate("mm" + n, n);
    edit("mm" + n, "hand", [](const Se3d& p) { return Se3d(p.so3(), 1000 * p.translation()); });
    r = calibrate("mm" + n);
    EXPECT_EQ(r.code, 1) << n << ": " << r.out;
    EXPECT_TRUE(has(r.err, "units: ") && has(r.err, "hand in mm, eye in m")) << r.err;

    simulate("inv" + n, n);
    edit("inv" + n, "eye", [](const Se3d& p) { return p.inverse(); });
    r = calibrate("inv" + n);
    EXPECT_EQ(r.code, 1) << n << ": " << r.out;
    EXPECT_TRUE(has(r.err, "--invert-eye")) << r.err;
  }
}

TEST_F(CliVerdict, ForceAnswersWithTheFailedChecksAndTheReportShowsThem) {
  simulate("axis", "1e-3", "--motion single_axis --axis 0 0 1");
  const CliRun refused = calibrate("axis", "--report " + s_.path("refused.html"));
  EXPECT_EQ(refused.code, 1);
  const std::string html = axxb_test::slurp(s_.path("refused.html"));
  EXPECT_TRUE(has(html, "id=\"verdict-refused\"")) << "no report for the refusal";
  EXPECT_LT(html.find("<h2>Verdict</h2>"), html.find("<h2>Estimate</h2>"));

  const CliRun forced = calibrate("axis", "--force");
  ASSERT_EQ(forced.code, 0) << forced.err;
  const nlohmann::json j = nlohmann::json::parse(forced.out);
  EXPECT_FALSE(j.at("verdict").at("ok").get<bool>());
  EXPECT_TRUE(has(forced.err, "axxb: warning: --force: rotation_axes")) << forced.err;
}

}  // namespace
