// End-to-end tests of what `axxb` refuses before any work and what it never loses: an output
// that is an input (or another output), write errors on standard output, option values out of
// their range or implying an oversized grid, and output of non-UTF-8 file names
// (docs/robustness.md, "Outputs and options").
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "cli_run.h"

namespace axxb_test {
namespace {

using ::testing::HasSubstr;
using ::testing::StartsWith;

const std::string kArm = std::string(AXXB_SOURCE_DIR) + "/data/robot_arm_real/";

// Runs `axxb ARGS` where ARGS carries its own stdout redirection; stderr is captured.
CliRun run_redirected(const Scratch& s, const std::string& args) {
  const std::string err = s.path(".stderr");
  const std::string cmd = std::string(AXXB_CLI) + " " + args + " 2>" + err + " </dev/null";
  const int status = std::system(cmd.c_str());
  CliRun r;
  r.code = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
  r.err = slurp(err);
  std::remove(err.c_str());
  return r;
}

TEST(CliGuard, OutputEqualToAnInputIsRefusedAndTheInputKept) {
  Scratch s;
  const std::string h = s.path("h.tum"), e = s.path("e.tum");
  spit(h, kSmallTum);
  spit(e, kSmallTum);
  ASSERT_EQ(::symlink(h.c_str(), s.path("link.tum").c_str()), 0);
  ASSERT_EQ(::link(h.c_str(), s.path("hard.tum").c_str()), 0);
  const std::string dotted = s.dir() + "/./h.tum";
  const std::vector<std::string> cases = {
      "stats " + h + " --out " + h,
      "stats " + h + " --out " + dotted,
      "stats " + s.path("link.tum") + " --out " + h,
      "stats " + h + " --out " + s.path("link.tum"),
      "stats " + s.path("hard.tum") + " --out " + h,
      "stats - --out " + h + " <" + h,
      "convert " + h + " " + h + " --to kitti",
      "convert " + h + " " + dotted,
      "calibrate --hand " + h + " --eye " + e + " --out " + e,
      "calibrate --hand " + h + " --eye " + e + " --report " + h,
      "align --hand " + h + " --eye " + e + " --write-aligned " + e,
      "align --hand " + h + " --eye " + e + " --out " + s.path("hard.tum"),
      "solve --a " + h + " --b " + e + " --out " + h,
      "solve --hand " + h + " --eye " + e + " --out " + e,
  };
  for (const std::string& args : cases) {
    const CliRun r = s.run(args);
    EXPECT_EQ(r.code, 2) << args << "\n" << r.err;
    EXPECT_THAT(r.err, StartsWith("axxb: error: ")) << args;
    EXPECT_THAT(r.err, HasSubstr("output is the same file as input")) << args;
    EXPECT_EQ(slurp(h), kSmallTum) << args;
    EXPECT_EQ(slurp(e), kSmallTum) << args;
  }
  // Appending stdout to an input is caught as well (fd 1 is that file).
  const CliRun append = run_redirected(s, "stats " + h + " >>" + h);
  EXPECT_EQ(append.code, 2) << append.err;
  EXPECT_THAT(append.err, HasSubstr("<stdout> (--out): output is the same file as input"));
  EXPECT_EQ(slurp(h), kSmallTum);
}

TEST(CliGuard, TwoOutputsOfOneFileAreRefused) {
  Scratch s;
  spit(s.path("h.tum"), kSmallTum);
  // P does not exist yet: compared by directory and name.
  const std::string p = s.path("r.out"), q = s.dir() + "/./r.out";
  const CliRun r = s.run("calibrate --hand " + s.path("h.tum") + " --eye " + s.path("h.tum") +
                         " --out " + p + " --report " + q);
  EXPECT_EQ(r.code, 2);
  EXPECT_EQ(r.err, "axxb: error: " + q + " (--report): output is the same file as output " + p +
                       " (--out); writing it would destroy the other output\n");
  const CliRun a = s.run("align --hand " + s.path("h.tum") + " --eye " + s.path("h.tum") +
                         " --out " + p + " --write-aligned " + p);
  EXPECT_EQ(a.code, 2);
  EXPECT_THAT(a.err, HasSubstr("output is the same file as output"));
}

TEST(CliGuard, StdoutWriteErrorsExitTwo) {
  Scratch s;
  spit(s.path("h.tum"), kSmallTum);
  const std::string h = s.path("h.tum");
  for (const std::string& args :
       {"stats " + h + " >/dev/full", "convert " + h + " - >/dev/full",
        "stats " + h + " --format yaml >/dev/full", std::string("methods >/dev/full"),
        std::string("methods --json >/dev/full")}) {
    const CliRun r = run_redirected(s, args);
    EXPECT_EQ(r.code, 2) << args;
    EXPECT_EQ(r.err, "axxb: error: <stdout>: cannot write: No space left on device\n") << args;
  }
  const CliRun closed = run_redirected(s, "stats " + h + " >&-");
  EXPECT_EQ(closed.code, 2);
  EXPECT_EQ(closed.err, "axxb: error: <stdout>: cannot write: Bad file descriptor\n");
  const CliRun closed_methods = run_redirected(s, "methods >&-");
  EXPECT_EQ(closed_methods.code, 2);
  EXPECT_THAT(closed_methods.err, HasSubstr("<stdout>: cannot write"));
  // Nothing written to stdout: a closed stdout is no error, and --out is written in full.
  const CliRun to_file = run_redirected(s, "stats " + h + " --out " + s.path("r.json") + " >&-");
  EXPECT_EQ(to_file.code, 0) << to_file.err;
  EXPECT_EQ(nlohmann::json::parse(slurp(s.path("r.json")))["n"], 5);
}

struct BadOption {
  std::string args;
  std::string message;  // a substring of the error: the option and the accepted range
};

TEST(CliGuard, OptionValuesOutsideTheirRangeExitTwoNamingOption) {
  Scratch s;
  spit(s.path("h.tum"), kSmallTum);
  spit(s.path("m.txt"), "0 0 0 0 0 0 1\n0 0 0 0 0 0 1\n");
  const std::string h = s.path("h.tum"), m = s.path("m.txt"), out = " --out " + s.path("sim");
  const std::string cal = "calibrate --hand " + h + " --eye " + h;
  const std::string ali = "align --hand " + h + " --eye " + h;
  const std::vector<BadOption> cases = {
      {cal + " --max-offset nan", "--max-offset: must be a finite number in (0, 1e+09], got nan"},
      {cal + " --max-offset -1", "--max-offset: must be a finite number in (0, 1e+09]"},
      {cal + " --window 0", "--window: must be a finite number in (0, 1e+09]"},
      {cal + " --alignment-window inf", "--alignment-window: must be a finite number"},
      {ali + " --max-offset nan", "--max-offset: must be a finite number in (0, 1e+09]"},
      {ali + " --step -0.1", "--step: must be a finite number in (0, 1e+09]"},
      {ali + " --drift --max-drift 1e6", "--max-drift: must be a finite number in (0, 99999]"},
      {ali + " --max-drift 100", "--max-drift needs --drift"},
      {"simulate" + out + " --seed -1", "--seed: must be an integer in [0, 18446744073709551615]"},
      {"simulate" + out + " --seed 1e23", "--seed: must be an integer in [0, 1844674407370955"},
      {"simulate" + out + " --seed 18446744073709551616", "--seed: must be an integer"},
      {"simulate" + out + " --X '1e200 0 0 0 0 0 1'",
       "--X translation: must be a finite number in [-1e+06, 1e+06], got 1e+200"},
      {"simulate" + out + " --tau 1e300", "--time-offset: must be a finite number in [-1e+10"},
      {"simulate" + out + " --hand-dropout 1.5",
       "--hand-dropout: must be a finite number in [0, 1]"},
      {"simulate" + out + " --eye-rate nan",
       "--eye-rate: must be a finite number in [1e-06, 1e+09]"},
      {"simulate" + out + " --rot-noise -1", "--rot-noise: must be a finite number in [0, 3.14"},
      {"simulate" + out + " --gap hand:nan:3", "--gap START: must be a finite number"},
      {"simulate" + out + " --axis 0,0,0 --motion single_axis", "--axis must not be 0 0 0"},
      {"simulate" + out + " --rtol 0", "--rtol: must be a finite number in [1e-15, 1]"},
      {"convert " + m + " " + s.path("o.tum") + " --rate inf",
       "--rate: must be a finite number in [1e-06, 1e+09], got inf"},
      {"convert " + m + " " + s.path("o.tum") + " --rate 1e-320",
       "--rate: must be a finite number in [1e-06, 1e+09], got '1e-320'"},
      {"convert " + h + " " + s.path("o.tum") + " --rate 10",
       "--rate applies only when IN has no stamps"},
      {"solve --hand " + h + " --eye " + h + " --pairs vq --vq-clusters -1",
       "--vq-clusters: must be an integer in [1, 1000000], got '-1'"},
      {"solve --hand " + h + " --eye " + h + " --vq-clusters 5",
       "--vq-clusters applies only with --pairs vq"},
      {"solve --a " + m + " --b " + m + " --unordered --noise-a -1 -1",
       "--noise-a sigma_rot: must be a finite number in [0, 3.14"},
      {"solve --a " + m + " --b " + m + " --unordered --noise-b 0.1 nan",
       "--noise-b sigma_trans: must be a finite number in [0, 1e+06]"},
      {"solve --a " + m + " --b " + m + " --method ml --sigma 0 1", "--sigma sigma_rot"},
      {"solve --a " + m + " --b " + m + " --method ''", "--method: must name a solver"},
      {"solve --a " + m + " --b " + m + " --pairs all", "--pairs applies to --hand/--eye"},
      {"solve --a " + m + " --b " + m + " --method horaud-nonlinear --loss huber",
       "--loss applies to --method ml"},
      {"solve --hand " + h + " --eye " + h + " --unordered --pairs all",
       "--pairs applies to paired logs"},
      {"stats " + h + " --format ros --parent-frame 'a\nb'",
       "--parent-frame: must be a non-empty frame name without spaces or control characters"},
      {"stats " + h + " --format ros --child-frame 'a b'", "--child-frame: must be a non-empty"},
      {"stats " + h + " --format ros --child-frame ''", "--child-frame: must be a non-empty"},
  };
  for (const BadOption& c : cases) {
    const CliRun r = s.run(c.args);
    EXPECT_EQ(r.code, 2) << c.args << "\n" << r.err;
    EXPECT_THAT(r.err, StartsWith("axxb: error: ")) << c.args;
    EXPECT_THAT(r.err, HasSubstr(c.message)) << c.args;
    EXPECT_EQ(r.out, "") << c.args;
  }
}

TEST(CliGuard, GridsAndCountsAreBoundedBeforeTheWork) {
  Scratch s;
  const std::string arm = "--hand " + kArm + "hand.tum --eye " + kArm + "eye.tum";
  // The logs span 56.8 s: a 1 us step is a 5.7e7-point grid (it reached 6.3 GB), 1 ns never
  // ended. Both are refused at once.
  for (const char* step : {"1e-6", "1e-9"}) {
    const CliRun r = s.run("align " + arm + " --step " + step);
    EXPECT_EQ(r.code, 2) << r.err;
    EXPECT_THAT(r.err,
                HasSubstr("--step " + std::string(step == std::string("1e-6") ? "1e-06" : "1e-09") +
                          ": the logs span 56.8084 s"));
    EXPECT_THAT(r.err, HasSubstr("(at most 1e+07); use --step >= 5.68084e-06"));
  }
  const CliRun drift = s.run("align " + arm + " --drift --max-drift 99999 --step 0.001");
  EXPECT_EQ(drift.code, 2);
  EXPECT_THAT(drift.err, HasSubstr("drift candidates (at most 2001)"));

  const std::string out = " --out " + s.path("sim");
  const std::vector<BadOption> cases = {
      {"simulate" + out + " --sinusoids 100000", "--sinusoids: must be an integer in [1, 1000]"},
      {"simulate" + out + " --hand-rate 1e6",
       "--hand-rate 1e+06 Hz x --duration 60 s = 6e+07 "
       "samples (at most 1e+07)"},
      {"simulate" + out + " --max-freq 1e5", "--max-freq 100000 Hz x --duration 60 s"},
      {"simulate" + out + " --eye-random-gaps 100001", "--eye-random-gaps: must be an integer"},
  };
  for (const BadOption& c : cases) {
    const CliRun r = s.run(c.args);
    EXPECT_EQ(r.code, 2) << c.args << "\n" << r.err;
    EXPECT_THAT(r.err, HasSubstr(c.message)) << c.args;
  }

  // --pairs selected on N paired poses forms N (N - 1) / 2 motions: 5000 poses give 1.25e7.
  std::string many;
  for (int i = 0; i < 5000; ++i) many += std::to_string(i) + " 0 0 0 0 0 0 1\n";
  spit(s.path("many.tum"), many);
  const CliRun pairs = s.run("solve --hand " + s.path("many.tum") + " --eye " + s.path("many.tum") +
                             " --pairs selected --conventions off");
  EXPECT_EQ(pairs.code, 2) << pairs.err;
  EXPECT_THAT(pairs.err, HasSubstr("--pairs selected on 5000 poses forms 12497500 motions (at "
                                   "most 10000000)"));
}

TEST(CliGuard, MaxDriftWidensTheDriftSearch) {
  Scratch s;
  const std::string arm = "align --hand " + kArm + "hand.tum --eye " + kArm + "eye.tum --drift";
  // The robot-arm clocks drift by about -1030 ppm, outside the default +-500 ppm; the advice
  // names the option that widens it.
  const CliRun narrow = s.run(arm);
  EXPECT_EQ(narrow.code, 1);
  EXPECT_THAT(narrow.err, HasSubstr("outside the searched +-500 ppm"));
  EXPECT_THAT(narrow.err, HasSubstr("widen --max-drift (ppm)"));
  const CliRun wide = s.run(arm + " --max-drift 2000");
  ASSERT_EQ(wide.code, 0) << wide.err;
  const nlohmann::json j = nlohmann::json::parse(wide.out);
  EXPECT_EQ(j["max_drift_ppm"], 2000);
  EXPECT_NEAR(j["drift_ppm"].get<double>(), -1030, 100);
}

TEST(CliGuard, NonUtf8FileNamesPrintAsReplacementCharacters) {
  Scratch s;
  const std::string name = s.path("h\xff.tum");
  spit(name, kSmallTum);
  for (const char* format : {"json", "yaml"}) {
    const CliRun r = s.run("stats " + name + " --format " + std::string(format));
    ASSERT_EQ(r.code, 0) << r.err;
    EXPECT_THAT(r.out, HasSubstr("h\xef\xbf\xbd.tum"));  // U+FFFD
  }
  // calibrate's JSON comes from axxb::report (it crashed after the whole calibration).
  spit(s.path("e\xfe.tum"), slurp(kArm + "eye.tum"));
  spit(s.path("p\xfe.tum"), slurp(kArm + "hand.tum"));
  const CliRun c =
      s.run("calibrate --quiet --hand " + s.path("p\xfe.tum") + " --eye " + s.path("e\xfe.tum"));
  ASSERT_EQ(c.code, 0) << c.err;
  const nlohmann::json j = nlohmann::json::parse(c.out);
  EXPECT_THAT(j["hand"].get<std::string>(), HasSubstr("p\xef\xbf\xbd.tum"));
  std::remove(s.path("e\xfe.tum").c_str());
  std::remove(s.path("p\xfe.tum").c_str());
}

}  // namespace
}  // namespace axxb_test
