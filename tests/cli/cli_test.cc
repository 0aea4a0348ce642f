// End-to-end tests of the `axxb` executable: help, exit codes, the stderr format of errors and
// warnings, --out (atomic, checked before the work, never clobbered, through symbolic links),
// `axxb stats` JSON, and reading endless, binary, BOM, CR-only and nanosecond-stamped inputs.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "cli_run.h"

namespace axxb_test {
namespace {

using ::testing::HasSubstr;
using ::testing::StartsWith;

TEST(Cli, HelpListsSubcommands) {
  Scratch s;
  const CliRun r = s.run("--help");
  EXPECT_EQ(r.code, 0);
  EXPECT_THAT(r.out, HasSubstr("stats"));
  EXPECT_THAT(r.out, HasSubstr("Exit codes"));
  const CliRun sub = s.run("stats --help");
  EXPECT_EQ(sub.code, 0);
  EXPECT_THAT(sub.out, HasSubstr("--smooth-weights"));
  EXPECT_THAT(sub.out, HasSubstr("--out"));
  const CliRun v = s.run("--version");
  EXPECT_EQ(v.code, 0);
  EXPECT_THAT(v.out, StartsWith("axxb "));
}

TEST(Cli, UsageErrorsExitTwo) {
  Scratch s;
  const CliRun none = s.run("");
  EXPECT_EQ(none.code, 2);
  EXPECT_THAT(none.err, HasSubstr("Usage"));
  const CliRun unknown = s.run("frobnicate");
  EXPECT_EQ(unknown.code, 2);
  EXPECT_THAT(unknown.err, StartsWith("axxb: error: unknown command 'frobnicate' (commands: "));
  const CliRun missing_arg = s.run("stats");
  EXPECT_EQ(missing_arg.code, 2);
  EXPECT_THAT(missing_arg.err, StartsWith("axxb: error: FILE is required"));
  const CliRun bad_opt = s.run("stats x.tum --no-such-option");
  EXPECT_EQ(bad_opt.code, 2);
  EXPECT_THAT(bad_opt.err, StartsWith("axxb: error: "));
  spit(s.path("p.tum"), kSmallTum);
  const CliRun bad_format = s.run("stats " + s.path("p.tum") + " --input-format yaml");
  EXPECT_EQ(bad_format.code, 2);
  EXPECT_EQ(bad_format.err,
            "axxb: error: unknown pose format 'yaml': use auto, tum (or csv), xyzquat, kitti or "
            "matrix\n");
}

TEST(Cli, StatsPrintsJson) {
  Scratch s;
  spit(s.path("p.tum"), kSmallTum);
  const CliRun r = s.run("stats " + s.path("p.tum"));
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(r.err, "");
  const nlohmann::json j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["n"], 5);
  EXPECT_EQ(j["format"], "tum");
  EXPECT_TRUE(j["converged"].get<bool>());
  EXPECT_GE(j["iterations"].get<int>(), 1);
  ASSERT_EQ(j["mean"].size(), 4u);
  ASSERT_EQ(j["covariance"].size(), 6u);
  for (const auto& row : j["covariance"]) ASSERT_EQ(row.size(), 6u);
  // Symmetric design: the rotations and the translations cancel.
  for (int i = 0; i < 3; ++i) {
    for (int k = 0; k < 4; ++k) {
      EXPECT_NEAR(j["mean"][i][k].get<double>(), i == k ? 1.0 : 0.0, 1e-12);
    }
  }
  EXPECT_EQ(j["mean"][3], nlohmann::json::parse("[0.0, 0.0, 0.0, 1.0]"));
  // Sigma_{omega_z omega_z} = (2 * 0.1^2) / 5 (two samples rotate by +-0.1 rad about z).
  EXPECT_NEAR(j["covariance"][2][2].get<double>(), 0.004, 1e-12);
  EXPECT_TRUE(j["warnings"].empty());
  EXPECT_EQ(j["mean_pose"]["quaternion_xyzw"].size(), 4u);
  EXPECT_EQ(j["mean_pose"]["translation"].size(), 3u);
}

TEST(Cli, ParseErrorsNameFileAndLine) {
  Scratch s;
  spit(s.path("bad.tum"), "# header comment\n0 0 0 0 0 0 0 1\n1 0 abc 0 0 0 0 1\n");
  const CliRun r = s.run("stats " + s.path("bad.tum"));
  EXPECT_EQ(r.code, 2);
  EXPECT_EQ(r.out, "");
  EXPECT_EQ(r.err, "axxb: error: " + s.path("bad.tum") + ":3: 'abc' in column 3 is not a number\n");

  spit(s.path("mixed.txt"), "0 0 0 0 0 0 0 1\r\n1 0 0 0 0 0 1\r\n");
  const CliRun m = s.run("stats " + s.path("mixed.txt"));
  EXPECT_EQ(m.code, 2);
  EXPECT_EQ(m.err,
            "axxb: error: " + s.path("mixed.txt") +
                ":2: 7 columns, but the first data row (line 1) has 8: mixed column counts\n");

  spit(s.path("nan.tum"), "0 0 0 0 0 0 0 1\n1 0 0 NaN 0 0 0 1\n");
  EXPECT_EQ(s.run("stats " + s.path("nan.tum")).err,
            "axxb: error: " + s.path("nan.tum") +
                ":2: column 4 is 'NaN': NaN and infinite values are not allowed\n");

  spit(s.path("zero.tum"), "0 0 0 0 0 0 0 1\n1 0 0 0 0 0 0 0\n");
  EXPECT_EQ(s.run("stats " + s.path("zero.tum")).err,
            "axxb: error: " + s.path("zero.tum") + ":2: zero quaternion (qx qy qz qw all 0)\n");

  spit(s.path("refl.txt"), "1 0 0 0 0 1 0 0 0 0 -1 0\n");
  const CliRun refl = s.run("stats " + s.path("refl.txt"));
  EXPECT_EQ(refl.code, 2);
  EXPECT_THAT(refl.err, StartsWith("axxb: error: " + s.path("refl.txt") +
                                   ":1: rotation matrix has det -1 <= 0"));

  spit(s.path("empty.tum"), "");
  const CliRun e = s.run("stats " + s.path("empty.tum"));
  EXPECT_EQ(e.code, 2);
  EXPECT_EQ(e.err, "axxb: error: " + s.path("empty.tum") + ": no poses (empty file)\n");

  const CliRun missing = s.run("stats " + s.path("missing.tum"));
  EXPECT_EQ(missing.code, 2);
  EXPECT_EQ(missing.err,
            "axxb: error: " + s.path("missing.tum") + ": cannot open: No such file or directory\n");

  const CliRun dir = s.run("stats " + s.dir());
  EXPECT_EQ(dir.code, 2);
  EXPECT_EQ(dir.err, "axxb: error: " + s.dir() + ": is a directory, not a pose file\n");
}

TEST(Cli, WarningsGoToStderrAndJson) {
  Scratch s;
  // Quaternions 3% long, rows out of order, one duplicated stamp: all repaired with warnings.
  spit(s.path("messy.csv"),
       "t,x,y,z,qx,qy,qz,qw\r\n"
       "0.2, 0, 0, 0, 0, 0, 0, 1.03\r\n"
       "0.1, 0, 0, 0, 0, 0, 0, 1\r\n"
       "0.1, 0, 0, 5, 0, 0, 0, 1\r\n"
       "0.3, 0, 0, 0, 0, 0, 0, 1\r\n");
  const CliRun r = s.run("stats " + s.path("messy.csv"));
  ASSERT_EQ(r.code, 0) << r.err;
  const std::string f = s.path("messy.csv");
  EXPECT_EQ(r.err,
            "axxb: warning: " + f +
                ": 1 quaternion(s) off unit length by up to 0.03 (< 10%) were normalized\n"
                "axxb: warning: " +
                f +
                ": 1 row(s) had a stamp earlier than the row before; rows were sorted by time\n"
                "axxb: warning: " +
                f +
                ": 1 row(s) repeated an earlier row's stamp exactly and were dropped (the first "
                "row of each stamp is kept)\n");
  const nlohmann::json j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["n"], 3);
  EXPECT_EQ(j["warnings"].size(), 3u);
  // The duplicate at t = 0.1 with z = 5 was dropped: the mean translation stays 0.
  EXPECT_NEAR(j["mean"][2][3].get<double>(), 0.0, 1e-15);

  const CliRun q = s.run("--quiet stats " + s.path("messy.csv"));
  EXPECT_EQ(q.code, 0);
  EXPECT_EQ(q.err, "");
  const CliRun q2 = s.run("stats " + s.path("messy.csv") + " -q");
  EXPECT_EQ(q2.err, "");
}

TEST(Cli, OutFileIsWrittenAtomicallyAndCheckedFirst) {
  Scratch s;
  spit(s.path("p.tum"), kSmallTum);
  const CliRun r = s.run("stats " + s.path("p.tum") + " --out " + s.path("r.json"));
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(r.out, "");
  EXPECT_EQ(nlohmann::json::parse(slurp(s.path("r.json")))["n"], 5);

  // Unwritable output: exit 2 before reading the input (the input is missing too, and the
  // output error is the one reported).
  const CliRun bad = s.run("stats " + s.path("missing.tum") + " --out " + s.path("no/dir/r.json"));
  EXPECT_EQ(bad.code, 2);
  EXPECT_THAT(bad.err,
              StartsWith("axxb: error: " + s.path("no/dir/r.json") + ": output directory"));
  const CliRun isdir = s.run("stats " + s.path("p.tum") + " --out " + s.dir());
  EXPECT_EQ(isdir.code, 2);
  EXPECT_EQ(isdir.err, "axxb: error: " + s.dir() + ": output path is a directory\n");

  // Failures never clobber an existing output file.
  spit(s.path("keep.json"), "precious");
  spit(s.path("bad.tum"), "0 0 0 0 0 0 0 1\n1 2\n");
  EXPECT_EQ(s.run("stats " + s.path("bad.tum") + " --out " + s.path("keep.json")).code, 2);
  EXPECT_EQ(slurp(s.path("keep.json")), "precious");
}

// Uniformly spread rotations have no meaningful mean: exit 1 with the reason, and --out is
// left alone.
TEST(Cli, TooSpreadDataExitsOne) {
  Scratch s;
  // The 24 rotations of the cube group: their matrix mean is exactly 0.
  std::string text;
  const int perms[6][3] = {{0, 1, 2}, {0, 2, 1}, {1, 0, 2}, {1, 2, 0}, {2, 0, 1}, {2, 1, 0}};
  for (const auto& p : perms) {
    for (int signs = 0; signs < 8; ++signs) {
      double R[3][3] = {};
      for (int i = 0; i < 3; ++i) R[i][p[i]] = (signs >> i) & 1 ? -1.0 : 1.0;
      const double det = R[0][0] * (R[1][1] * R[2][2] - R[1][2] * R[2][1]) -
                         R[0][1] * (R[1][0] * R[2][2] - R[1][2] * R[2][0]) +
                         R[0][2] * (R[1][0] * R[2][1] - R[1][1] * R[2][0]);
      if (det < 0) continue;
      for (int i = 0; i < 3; ++i) {
        for (int k = 0; k < 3; ++k) text += std::to_string(R[i][k]) + " ";
        text += "0 ";
      }
      text += "\n";
    }
  }
  spit(s.path("cube.txt"), text);
  spit(s.path("keep.json"), "precious");
  const CliRun r = s.run("stats " + s.path("cube.txt") + " --out " + s.path("keep.json"));
  EXPECT_EQ(r.code, 1);
  EXPECT_THAT(r.err, StartsWith("axxb: error: " + s.path("cube.txt") + ": too_spread: "));
  EXPECT_EQ(r.out, "");
  EXPECT_EQ(slurp(s.path("keep.json")), "precious");
}

TEST(Cli, FormatOverrideAndInvert) {
  Scratch s;
  spit(s.path("p.txt"), "1 2 3 0 0 0 1\n");
  const CliRun ok = s.run("stats " + s.path("p.txt") + " --input-format xyzquat --invert");
  ASSERT_EQ(ok.code, 0) << ok.err;
  const nlohmann::json j = nlohmann::json::parse(ok.out);
  EXPECT_EQ(j["mean"][0][3], -1.0);
  EXPECT_EQ(j["mean"][1][3], -2.0);
  const CliRun wrong = s.run("stats " + s.path("p.txt") + " --input-format tum");
  EXPECT_EQ(wrong.code, 2);
  EXPECT_EQ(wrong.err, "axxb: error: " + s.path("p.txt") + ":1: 7 columns, but format tum has 8\n");
}

TEST(Cli, SmoothWeightsOnConcentratedDataChangeNothing) {
  Scratch s;
  spit(s.path("p.tum"), kSmallTum);
  const nlohmann::json a = nlohmann::json::parse(s.run("stats " + s.path("p.tum")).out);
  const nlohmann::json b =
      nlohmann::json::parse(s.run("stats " + s.path("p.tum") + " --smooth-weights").out);
  EXPECT_EQ(a["mean"], b["mean"]);
  EXPECT_EQ(a["covariance"], b["covariance"]);
  EXPECT_TRUE(b["smooth_weights"].get<bool>());
}

TEST(Cli, ConvertRoundTripsThroughEveryFormat) {
  Scratch s;
  spit(s.path("in.csv"),
       "t,x,y,z,qx,qy,qz,qw\r\n"
       "0.2, 1, 2, 3, 0.1, 0.2, 0.3, 0.9273618495495703\r\n"
       "0.1, -1, 0.5, 2, -0.5, 0.5, 0.5, 0.5\r\n"
       "0.3, 0, 0, 1, 0, 0, 0, 1\r\n");
  const CliRun a = s.run("--quiet stats " + s.path("in.csv"));
  ASSERT_EQ(a.code, 0) << a.err;
  const nlohmann::json ja = nlohmann::json::parse(a.out);
  std::string prev = s.path("in.csv");
  for (const std::string to : {"tum", "kitti", "matrix", "xyzquat"}) {
    const std::string next = s.path("out." + to);
    const CliRun c = s.run("--quiet convert " + prev + " " + next + " --to " + to);
    ASSERT_EQ(c.code, 0) << c.err;
    const CliRun b = s.run("stats " + next);
    ASSERT_EQ(b.code, 0) << b.err;
    const nlohmann::json jb = nlohmann::json::parse(b.out);
    EXPECT_EQ(jb["format"], to);
    for (int i = 0; i < 4; ++i) {
      for (int k = 0; k < 4; ++k) {
        EXPECT_NEAR(ja["mean"][i][k].get<double>(), jb["mean"][i][k].get<double>(), 1e-14) << to;
      }
    }
    prev = next;
  }
  // Back to TUM from an unstamped file needs a rate.
  const CliRun no_rate = s.run("convert " + prev + " " + s.path("x.tum"));
  EXPECT_EQ(no_rate.code, 2);
  EXPECT_THAT(no_rate.err, HasSubstr("has no stamps (format xyzquat); give --rate HZ"));
  const CliRun rate = s.run("convert " + prev + " - --rate 4");
  EXPECT_EQ(rate.code, 0);
  EXPECT_THAT(rate.out, HasSubstr("\n0.25 "));
  // The sorted order of the CSV survives: the first pose is the t = 0.1 row.
  EXPECT_THAT(slurp(s.path("out.tum")), HasSubstr("\n0.1 -1 0.5 2 "));
}

TEST(Cli, StatsReadsStandardInput) {
  Scratch s;
  spit(s.path("p.tum"), kSmallTum);
  const CliRun r = s.run("stats - < " + s.path("p.tum"));
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(nlohmann::json::parse(r.out)["n"], 5);
  spit(s.path("bad.tum"), "0 0 0 0 0 0 0 1\n1 2\n");
  const CliRun bad = s.run("stats - < " + s.path("bad.tum"));
  EXPECT_EQ(bad.code, 2);
  EXPECT_THAT(bad.err, StartsWith("axxb: error: <stdin>:2: 2 columns"));
}

TEST(Cli, ResultFormats) {
  Scratch s;
  spit(s.path("p.tum"), kSmallTum);
  const CliRun y = s.run("stats " + s.path("p.tum") + " --format yaml");
  ASSERT_EQ(y.code, 0) << y.err;
  EXPECT_THAT(y.out, HasSubstr("\nn: 5\n"));
  EXPECT_THAT(y.out, HasSubstr("\nmean:\n  - [1.0, "));
  EXPECT_THAT(y.out, HasSubstr("\nmean_pose:\n  matrix:\n    - ["));
  EXPECT_THAT(y.out, HasSubstr("\nwarnings: []\n"));
  const CliRun yf = s.run("stats " + s.path("p.tum") + " --format yaml --out " + s.path("r.yaml"));
  ASSERT_EQ(yf.code, 0);
  EXPECT_EQ(slurp(s.path("r.yaml")), y.out);
  // stats has no X: ros output is refused, and a bad format name is a usage error.
  const CliRun ros = s.run("stats " + s.path("p.tum") + " --format ros");
  EXPECT_EQ(ros.code, 2);
  EXPECT_THAT(ros.err, HasSubstr("--format ros1 needs a result with an \"X\" pose"));
  EXPECT_EQ(s.run("stats " + s.path("p.tum") + " --format xml").code, 2);
}

// Every registered subcommand (whoever added it) answers --help with exit 0.
TEST(Cli, EverySubcommandHasHelp) {
  Scratch s;
  const CliRun r = s.run("--help");
  ASSERT_EQ(r.code, 0) << r.err;
  const std::string::size_type at = r.out.find("Subcommands:\n");
  ASSERT_NE(at, std::string::npos);
  std::istringstream lines(r.out.substr(at + 13));
  std::string line;
  int count = 0;
  while (std::getline(lines, line)) {
    std::istringstream words(line);
    std::string name;
    if (!(words >> name) || line.rfind("  ", 0) != 0 || line.rfind("   ", 0) == 0) continue;
    const CliRun h = s.run(name + " --help");
    EXPECT_EQ(h.code, 0) << name << ": " << h.err;
    EXPECT_THAT(h.out, HasSubstr("Usage: axxb " + name)) << name;
    ++count;
  }
  EXPECT_GE(count, 2);  // at least stats and convert
}

}  // namespace
}  // namespace axxb_test

namespace axxb_test {
namespace {

using ::testing::HasSubstr;

// Runs a shell pipeline whose last stage is `axxb ARGS` (ARGS as in Scratch::run). `timeout`
// and `ulimit -v` turn a reader that hangs or swallows an endless stream into a test failure
// (exit 124, or "out of memory") instead of a stuck or swapping machine.
// AddressSanitizer reserves terabytes of shadow address space and cannot start under
// `ulimit -v`; its own allocator limits then bound the memory instead.
#if defined(__SANITIZE_ADDRESS__)
constexpr const char* kMemoryLimit = "";
#else
constexpr const char* kMemoryLimit = "ulimit -v 4000000; ";
#endif

CliRun run_piped(const Scratch& s, const std::string& producer, const std::string& args) {
  return s.run_after(std::string(kMemoryLimit) + producer + " | timeout 20 ", args);
}

// Endless or binary inputs stop at their first bad line with the usual error, in bounded
// memory, instead of being read whole ("out of memory", exit 3).
TEST(CliReading, EndlessAndBinaryInputsStopAtTheFirstBadLine) {
  Scratch s;
  const CliRun yes = run_piped(s, "yes", "stats -");
  EXPECT_EQ(yes.code, 2);
  EXPECT_EQ(yes.err,
            "axxb: error: <stdin>:2: 'y' in column 1 is not a number (only one header line is "
            "allowed; line 1 was one)\n");
  const CliRun zero = run_piped(s, "cat /dev/zero", "stats -");
  EXPECT_EQ(zero.code, 2);
  EXPECT_EQ(zero.err, "axxb: error: <stdin>:1: binary data (a NUL byte): not a text pose file\n");
  const CliRun dev_zero = run_piped(s, "true", "stats /dev/zero");
  EXPECT_EQ(dev_zero.code, 2);
  EXPECT_EQ(dev_zero.err,
            "axxb: error: /dev/zero:1: binary data (a NUL byte): not a text pose file\n");
  const CliRun urandom = run_piped(s, "true", "stats /dev/urandom");
  EXPECT_EQ(urandom.code, 2);
  EXPECT_THAT(urandom.err, ::testing::StartsWith("axxb: error: /dev/urandom:"));
  // An endless stream of valid poses is refused at the first bad line too.
  const CliRun bad_tail = run_piped(
      s, "(echo 0 0 0 0 0 0 0 1; echo 1 0 0 0 0 0 0 1; echo 2 0 oops 0 0 0 0 1; yes)", "stats -");
  EXPECT_EQ(bad_tail.code, 2);
  EXPECT_EQ(bad_tail.err, "axxb: error: <stdin>:3: 'oops' in column 3 is not a number\n");
}

TEST(CliReading, ByteOrderMarkAndCarriageReturns) {
  Scratch s;
  spit(s.path("bom.csv"),
       "\xEF\xBB\xBF"
       "0,0,0,0,0,0,0,1\n1,0.1,0,0,0,0,0,1\n");
  const CliRun bom = s.run("stats " + s.path("bom.csv"));
  ASSERT_EQ(bom.code, 0) << bom.err;
  EXPECT_EQ(nlohmann::json::parse(bom.out)["n"], 2);
  spit(s.path("mac.tum"), "# old Mac\r0 0 0 0 0 0 0 1\r1 0.1 0 0 0 0 0 1\r");
  const CliRun mac = s.run("stats " + s.path("mac.tum"));
  ASSERT_EQ(mac.code, 0) << mac.err;
  EXPECT_EQ(nlohmann::json::parse(mac.out)["n"], 2);
}

// The TUM text of `text` with every stamp multiplied by `factor` (exactly representable
// products stay exact; the rest round once).
std::string scale_stamps(const std::string& text, double factor) {
  std::istringstream in(text);
  std::string line, out;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '#') {
      out += line + "\n";
      continue;
    }
    const size_t sp = line.find(' ');
    char buf[40];
    std::snprintf(buf, sizeof buf, "%.17g", std::stod(line.substr(0, sp)) * factor);
    out += buf + line.substr(sp) + "\n";
  }
  return out;
}

std::vector<double> x_matrix(const std::string& json) {
  // The parsed document is named: a range-for over parse(json).at(...) would iterate a
  // reference into a temporary destroyed before the loop body (AddressSanitizer caught it).
  const nlohmann::json doc = nlohmann::json::parse(json);
  std::vector<double> m;
  for (const auto& row : doc.at("X").at("matrix"))
    for (const auto& v : row) m.push_back(v.get<double>());
  return m;
}

// Nanosecond stamps (the hand log alone, or both) are detected, converted, and calibrate gives
// the X of the seconds logs; before, it ran out of time and memory on the ns span.
TEST(CliReading, NanosecondLogsCalibrateAsSeconds) {
  Scratch s;
  const std::string dir = s.path("sim");
  ASSERT_EQ(s.run("simulate --out " + dir + " --duration 20 --seed 3").code, 0);
  const std::string hand = slurp(dir + "/hand.tum"), eye = slurp(dir + "/eye.tum");
  for (const char* f : {"hand.tum", "eye.tum", "truth.json"}) std::remove((dir + "/" + f).c_str());
  ::rmdir(dir.c_str());
  spit(s.path("hand.tum"), hand);
  spit(s.path("eye.tum"), eye);
  spit(s.path("hand_ns.tum"), scale_stamps(hand, 1e9));
  spit(s.path("eye_ns.tum"), scale_stamps(eye, 1e9));
  const CliRun sec =
      s.run("calibrate --hand " + s.path("hand.tum") + " --eye " + s.path("eye.tum"));
  ASSERT_EQ(sec.code, 0) << sec.err;
  const std::vector<double> X = x_matrix(sec.out);
  // The answer leads the result, then its time offset (the other keys follow sorted).
  EXPECT_EQ(sec.out.rfind("{\n  \"X\": {", 0), 0u) << sec.out.substr(0, 200);
  EXPECT_LT(sec.out.find("\n  \"time_offset\": "), sec.out.find("\n  \"W\": ")) << sec.out;
  for (const std::string& args :
       {"--hand " + s.path("hand_ns.tum") + " --eye " + s.path("eye_ns.tum"),
        "--hand " + s.path("hand_ns.tum") + " --eye " + s.path("eye.tum"),
        "--hand " + s.path("hand_ns.tum") + " --eye " + s.path("eye_ns.tum") + " --time-unit ns",
        "--hand " + s.path("hand_ns.tum") + " --hand-time-unit ns --eye " + s.path("eye.tum")}) {
    const CliRun ns = run_piped(s, "true", "calibrate " + args);
    ASSERT_EQ(ns.code, 0) << args << "\n" << ns.err;
    const std::vector<double> Xn = x_matrix(ns.out);
    for (size_t i = 0; i < X.size(); ++i)
      EXPECT_NEAR(Xn[i], X[i], 1e-9 * (1 + std::abs(X[i]))) << args;
    const bool auto_unit = args.find("time-unit") == std::string::npos;
    EXPECT_EQ(ns.err.find("stamps read as nanoseconds") != std::string::npos, auto_unit) << ns.err;
  }
  // Seconds read as ns on purpose: a bad unit is the user's; an unknown one is refused.
  const CliRun bad = s.run("stats " + s.path("hand.tum") + " --time-unit hours");
  EXPECT_EQ(bad.code, 2);
  EXPECT_THAT(bad.err, HasSubstr("--time-unit"));
  // Every subcommand reading stamps has the options.
  for (const char* sub : {"calibrate", "align", "solve"}) {
    const CliRun h = s.run(std::string(sub) + " --help");
    EXPECT_THAT(h.out, HasSubstr("--hand-time-unit")) << sub;
    EXPECT_THAT(h.out, HasSubstr("--eye-time-unit")) << sub;
    EXPECT_THAT(h.out, HasSubstr("--time-unit")) << sub;
  }
  for (const char* sub : {"stats", "convert"}) {
    EXPECT_THAT(s.run(std::string(sub) + " --help").out, HasSubstr("--time-unit")) << sub;
  }
}

TEST(CliReading, StampsOfNoPlausibleUnitAreRefused) {
  Scratch s;
  std::string text;
  for (int i = 0; i < 10; ++i) text += std::to_string(i) + "0000000000 0 0 0 0 0 0 1\n";
  spit(s.path("slow.tum"), text);
  const CliRun r = s.run("stats " + s.path("slow.tum"));
  EXPECT_EQ(r.code, 2);
  EXPECT_THAT(r.err, HasSubstr(s.path("slow.tum") + ": cannot tell the time unit of the stamps"));
  EXPECT_THAT(r.err, HasSubstr("--time-unit"));
  EXPECT_EQ(s.run("stats " + s.path("slow.tum") + " --time-unit ns").code, 0);
}

// --out through a symbolic link replaces the file it points to and keeps the link; a legal
// 252-byte name is written.
TEST(CliWriting, OutThroughASymlinkAndALongName) {
  Scratch s;
  spit(s.path("p.tum"), "0 0 0 0 0 0 0 1\n1 0.1 0 0 0 0 0 1\n");
  spit(s.path("real.json"), "old");
  ASSERT_EQ(::symlink("real.json", s.path("link.json").c_str()), 0);
  const CliRun r = s.run("stats " + s.path("p.tum") + " --out " + s.path("link.json"));
  ASSERT_EQ(r.code, 0) << r.err;
  char target[64] = {};
  ASSERT_GT(::readlink(s.path("link.json").c_str(), target, sizeof target - 1), 0);
  EXPECT_STREQ(target, "real.json");
  EXPECT_EQ(nlohmann::json::parse(slurp(s.path("real.json")))["n"], 2);
  const std::string long_name = s.path(std::string(252, 'r'));
  const CliRun l = s.run("stats " + s.path("p.tum") + " --out " + long_name);
  ASSERT_EQ(l.code, 0) << l.err;
  EXPECT_EQ(nlohmann::json::parse(slurp(long_name))["n"], 2);
}

}  // namespace
}  // namespace axxb_test
