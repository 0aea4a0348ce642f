// The verdict of `axxb solve --hand --eye` (docs/trust.md, "The checks of axxb solve"): logs
// written by `axxb simulate` at pose noise 0, 1e-5 and 1e-3 (2 Hz, synchronous) that cannot
// determine X exit 1 naming the problem; data/usda_ds1 passes with the default methods;
// --force answers with "ok": false. The library's corpus is tests/solvers/verdict_test.cc.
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
const std::string kUsda = std::string(AXXB_SOURCE_DIR) + "/data/usda_ds1/";

class CliSolveVerdict : public ::testing::Test {
 protected:
  void simulate(const std::string& dir, const std::string& noise, const std::string& extra = "") {
    const CliRun r = s_.run("simulate --out " + s_.path(dir) +
                            " --duration 30 --seed 3 --hand-rate 2 --eye-rate 2 --tau 0 "
                            "--rot-noise " +
                            noise + " --trans-noise " + noise + " " + extra);
    ASSERT_EQ(r.code, 0) << r.err;
  }
  void edit(const std::string& dir, const std::string& name,
            const std::function<Se3d(const Se3d&)>& f) {
    const std::string p = s_.path(dir) + "/" + name + ".tum";
    axxb::io::PoseLog log = axxb::io::read_pose_file(p);
    for (Se3d& h : log.poses) h = f(h);
    axxb::io::write_tum_file(p, log.stamps, log.poses);
  }
  CliRun solve(const std::string& dir, const std::string& extra = "") const {
    return s_.run("solve --hand " + s_.path(dir) + "/hand.tum --eye " + s_.path(dir) +
                  "/eye.tum --pairs all " + extra);
  }
  Scratch s_;
};

TEST_F(CliSolveVerdict, DegenerateLogsExit1NamingTheProblem) {
  for (const std::string n : kNoise) {
    simulate("still" + n, n,
             "--min-rot-amplitude 1e-9 --max-rot-amplitude 2e-9 --min-trans-amplitude 1e-5 "
             "--max-trans-amplitude 2e-5");
    CliRun r = solve("still" + n);
    EXPECT_EQ(r.code, 1) << n << ": " << r.out;
    EXPECT_TRUE(has(r.err, "excitation") || has(r.err, "pure translations") ||
                has(r.err, "too little rotation") || has(r.err, "unrelated") ||
                has(r.err, "rotation_axes"))
        << r.err;

    simulate("axis" + n, n, "--motion single_axis --axis 0 0 1");
    r = solve("axis" + n);
    EXPECT_EQ(r.code, 1) << n << ": " << r.out;
    EXPECT_TRUE(has(r.err, "rotation_axes") || has(r.err, "parallel")) << r.err;

    simulate("mm" + n, n);
    edit("mm" + n, "hand", [](const Se3d& p) { return Se3d(p.so3(), 1000 * p.translation()); });
    r = solve("mm" + n);
    EXPECT_EQ(r.code, 1) << n << ": " << r.out;
    EXPECT_TRUE(has(r.err, "units: ") && has(r.err, "hand in mm, eye in m")) << r.err;
  }
}

TEST_F(CliSolveVerdict, UsdaPassesAndItsInvertedEyeLogIsRefused) {
  for (const std::string m : {"park-martin", "andreff", "daniilidis", "ml"}) {
    const CliRun r = s_.run("solve --hand " + kUsda + "hand.tum --eye " + kUsda +
                            "eye.tum --pairs all --method " + m);
    ASSERT_EQ(r.code, 0) << m << ": " << r.err;
    const nlohmann::json j = nlohmann::json::parse(r.out);
    EXPECT_TRUE(j.at("verdict").at("ok").get<bool>()) << m;
    EXPECT_GE(j.at("verdict").at("checks").size(), 8u);
  }
  for (const std::string conv : {"check", "off"}) {
    const CliRun r = s_.run("solve --hand " + kUsda + "hand.tum --eye " + kUsda +
                            "eye.tum --invert-eye --pairs all --conventions " + conv);
    EXPECT_EQ(r.code, 1) << conv << ": " << r.out;
    EXPECT_TRUE(has(r.err, "invert") || has(r.err, "fit_translation")) << r.err;
  }
}

TEST_F(CliSolveVerdict, ForceAnswersWithTheFailedChecks) {
  simulate("axis", "1e-3", "--motion single_axis --axis 0 0 1");
  const CliRun r = solve("axis", "--force");
  ASSERT_EQ(r.code, 0) << r.err;
  const nlohmann::json j = nlohmann::json::parse(r.out);
  EXPECT_FALSE(j.at("verdict").at("ok").get<bool>());
  EXPECT_TRUE(has(r.err, "axxb: warning: --force: rotation_axes")) << r.err;
}

}  // namespace
