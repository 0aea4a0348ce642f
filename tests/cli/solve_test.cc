// End-to-end tests of `axxb solve` and `axxb methods`: exact recovery through files for every
// method, the Batch method on shuffled sets, the pair modes, and the exit codes of bad input (2)
// and of data that cannot be answered (1).
#include <gtest/gtest.h>

#include <algorithm>
#include <nlohmann/json.hpp>
#include <random>
#include <string>
#include <vector>

#include "axxb/lie/se3.h"
#include "cli_run.h"

namespace {

using axxb::Vector6d;
using axxb::lie::Se3d;
using axxb_test::CliRun;
using axxb_test::Scratch;

Vector6d normal6(std::mt19937_64& rng, double sr, double st) {
  std::normal_distribution<double> n(0.0, 1.0);
  Vector6d x;
  for (int i = 0; i < 3; ++i) x(i) = sr * n(rng);
  for (int i = 3; i < 6; ++i) x(i) = st * n(rng);
  return x;
}

Se3d random_x(std::mt19937_64& rng) { return Se3d::exp(normal6(rng, 1.0, 0.3)); }

// 7-column file: tx ty tz qx qy qz qw, 17 significant digits.
std::string pose_text(const std::vector<Se3d>& H) {
  std::string s;
  char buf[512];
  for (const Se3d& h : H) {
    const Eigen::Quaterniond q = h.so3().quaternion();
    const Eigen::Vector3d& t = h.translation();
    std::snprintf(buf, sizeof buf, "%.17g %.17g %.17g %.17g %.17g %.17g %.17g\n", t.x(), t.y(),
                  t.z(), q.x(), q.y(), q.z(), q.w());
    s += buf;
  }
  return s;
}

Se3d x_of(const CliRun& r) {
  const nlohmann::json j = nlohmann::json::parse(r.out);
  Eigen::Matrix4d M;
  for (int i = 0; i < 4; ++i)
    for (int k = 0; k < 4; ++k) M(i, k) = j.at("X").at("matrix").at(i).at(k).get<double>();
  return Se3d::from_matrix(M);
}

double rotation_error(const Se3d& a, const Se3d& b) {
  return (a.so3().inverse() * b.so3()).angle();
}
double translation_error(const Se3d& a, const Se3d& b) {
  return (a.translation() - b.translation()).norm() / a.translation().norm();
}

// Motions with the docs/math.md 6 spread (stds k (1, 2, 3) rad about a mean exp(0.8 n, 0.3 u)).
std::vector<Se3d> spread_motions(std::mt19937_64& rng, int n, double k) {
  Vector6d m;
  m << 0.8, 0, 0, 0.3, 0.1, 0;
  const Se3d M = Se3d::exp(m);
  std::normal_distribution<double> g(0.0, 1.0);
  std::vector<Se3d> A;
  for (int i = 0; i < n; ++i) {
    Vector6d x;
    for (int j = 0; j < 3; ++j) x(j) = k * (j + 1) * g(rng);
    for (int j = 0; j < 3; ++j) x(3 + j) = 0.3 * k * (j + 1) * g(rng);
    A.push_back(M * Se3d::exp(x));
  }
  return A;
}

std::vector<Se3d> conjugate(const std::vector<Se3d>& A, const Se3d& X) {
  std::vector<Se3d> B;
  for (const Se3d& a : A) B.push_back(X.inverse() * a * X);
  return B;
}

TEST(CliSolve, UnorderedBatchRecoversXFromShuffledSets) {
  Scratch s;
  std::mt19937_64 rng(11);
  const Se3d X = random_x(rng);
  std::vector<Se3d> A = spread_motions(rng, 300, 0.15);
  std::vector<Se3d> B = conjugate(A, X);
  std::shuffle(B.begin(), B.end(), rng);
  axxb_test::spit(s.path("A.txt"), pose_text(A));
  axxb_test::spit(s.path("B.txt"), pose_text(B));
  const CliRun r =
      s.run("solve --a " + s.path("A.txt") + " --b " + s.path("B.txt") + " --unordered");
  ASSERT_EQ(r.code, 0) << r.err;
  const Se3d Xe = x_of(r);
  EXPECT_LE(rotation_error(X, Xe), 1e-10);
  EXPECT_LE(translation_error(X, Xe), 1e-10);
  const nlohmann::json j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j.at("method"), "batch");
  EXPECT_GT(j.at("diagnostics").at("candidate_margin").get<double>(), 2.0);
  EXPECT_EQ(j.at("X").at("quaternion_xyzw").size(), 4u);
  EXPECT_EQ(j.at("X").at("translation").size(), 3u);

  // Another order of A gives the same X, and a subset of a different size is still solved.
  std::shuffle(A.begin(), A.end(), rng);
  axxb_test::spit(s.path("A2.txt"), pose_text(A));
  const CliRun r2 =
      s.run("solve --a " + s.path("A2.txt") + " --b " + s.path("B.txt") + " --unordered");
  ASSERT_EQ(r2.code, 0) << r2.err;
  EXPECT_LE(rotation_error(Xe, x_of(r2)), 1e-12);
  EXPECT_LE(translation_error(Xe, x_of(r2)), 1e-12);
  A.resize(270);
  axxb_test::spit(s.path("A3.txt"), pose_text(A));
  const CliRun r3 =
      s.run("solve --a " + s.path("A3.txt") + " --b " + s.path("B.txt") + " --unordered --refine");
  ASSERT_EQ(r3.code, 0) << r3.err;
  // 30 of the 300 B motions have no partner: their absence perturbs the statistics like noise
  // (about sqrt(0.1 / 270) relative, ~1e-2 rad here); a wrong candidate would be ~pi away.
  EXPECT_LE(rotation_error(X, x_of(r3)), 3e-2);
  EXPECT_EQ(nlohmann::json::parse(r3.out).at("covariance").size(), 6u);
}

TEST(CliSolve, EveryPairedMethodIsExactThroughFiles) {
  Scratch s;
  std::mt19937_64 rng(5);
  const Se3d X = random_x(rng);
  std::vector<Se3d> A;
  for (int i = 0; i < 30; ++i) A.push_back(Se3d::exp(normal6(rng, 0.8, 0.3)));
  axxb_test::spit(s.path("A.txt"), pose_text(A));
  axxb_test::spit(s.path("B.txt"), pose_text(conjugate(A, X)));
  const CliRun list = s.run("methods --json");
  ASSERT_EQ(list.code, 0) << list.err;
  int methods = 0;
  for (const nlohmann::json& m : nlohmann::json::parse(list.out)) {
    if (!m.at("correspondence").get<bool>()) continue;
    const std::string name = m.at("name");
    const CliRun r =
        s.run("solve --a " + s.path("A.txt") + " --b " + s.path("B.txt") + " --method " + name);
    ASSERT_EQ(r.code, 0) << name << ": " << r.err;
    const Se3d Xe = x_of(r);
    // The files carry 17 digits, so the closed forms are exact to rounding; the iterative
    // methods stop at their solver tolerances.
    EXPECT_LE(rotation_error(X, Xe), 1e-8) << name;
    EXPECT_LE(translation_error(X, Xe), 1e-8) << name;
    ++methods;
  }
  EXPECT_GE(methods, 10);
}

TEST(CliSolve, GlobalMethodsEndToEndWithTheirCertificates) {
  // heller-global and zhao-linf through the CLI: exact to CSDP's tolerance, stdout holding
  // only the JSON (CSDP prints nothing), the certificate in the diagnostics.
  Scratch s;
  std::mt19937_64 rng(11);
  const Se3d X = random_x(rng);
  std::vector<Se3d> A;
  for (int i = 0; i < 15; ++i) A.push_back(Se3d::exp(normal6(rng, 0.8, 0.3)));
  axxb_test::spit(s.path("A.txt"), pose_text(A));
  axxb_test::spit(s.path("B.txt"), pose_text(conjugate(A, X)));
  for (const std::string name : {"heller-global", "zhao-linf"}) {
    const CliRun r =
        s.run("solve --a " + s.path("A.txt") + " --b " + s.path("B.txt") + " --method " + name);
    ASSERT_EQ(r.code, 0) << name << ": " << r.err;
    EXPECT_LE(rotation_error(X, x_of(r)), 1e-6) << name;
    EXPECT_LE(translation_error(X, x_of(r)), 1e-6) << name;
    const nlohmann::json d = nlohmann::json::parse(r.out).at("diagnostics");
    if (name == "heller-global") {
      EXPECT_EQ(d.at("relaxation_tight").get<double>(), 1.0);
      EXPECT_LE(d.at("rank_ratio").get<double>(), 1e-5);
      EXPECT_LE(std::abs(d.at("sdp_relative_gap").get<double>()), 1e-6);
    } else {
      EXPECT_LE(std::abs(d.at("delta").get<double>()), 1e-6);
      EXPECT_LE(std::abs(d.at("duality_gap").get<double>()), 1e-6);
    }
  }
}

TEST(CliSolve, AbsolutePosesWithEachPairMode) {
  Scratch s;
  std::mt19937_64 rng(9);
  const Se3d X = random_x(rng), W = random_x(rng);
  std::vector<Se3d> P, Q;
  for (int i = 0; i < 25; ++i) {
    P.push_back(Se3d::exp(normal6(rng, 1.0, 0.5)));
    Q.push_back(W * P.back() * X);
  }
  axxb_test::spit(s.path("P.txt"), pose_text(P));
  axxb_test::spit(s.path("Q.txt"), pose_text(Q));
  for (const char* mode : {"consecutive", "all", "selected"}) {
    const CliRun r =
        s.run("solve --hand " + s.path("P.txt") + " --eye " + s.path("Q.txt") + " --pairs " + mode);
    ASSERT_EQ(r.code, 0) << mode << ": " << r.err;
    EXPECT_LE(rotation_error(X, x_of(r)), 1e-9) << mode;
    EXPECT_LE(translation_error(X, x_of(r)), 1e-9) << mode;
  }
}

TEST(CliSolve, DegenerateMotionExitsOneAndSaysWhatIsUnobservable) {
  Scratch s;
  std::mt19937_64 rng(3);
  const Se3d X = random_x(rng);
  std::vector<Se3d> A;
  for (int i = 0; i < 20; ++i) {  // every rotation about z: R_X about z and t_X along z are free
    Vector6d x = normal6(rng, 0.0, 0.3);
    x(2) = 0.3 + 0.05 * i;
    A.push_back(Se3d::exp(x));
  }
  axxb_test::spit(s.path("A.txt"), pose_text(A));
  axxb_test::spit(s.path("B.txt"), pose_text(conjugate(A, X)));
  const CliRun r =
      s.run("solve --a " + s.path("A.txt") + " --b " + s.path("B.txt") + " --method park-martin");
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.err.find("axxb: error: "), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("degenerate_motion"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("parallel"), std::string::npos) << r.err;
  EXPECT_TRUE(r.out.empty());
}

TEST(CliSolve, SymmetricSetsAreRefusedUnlessForced) {
  Scratch s;
  std::mt19937_64 rng(21);
  const Se3d X = random_x(rng);
  std::vector<Se3d> A;
  for (int i = 0; i < 100; ++i) {  // {A_i, A_i^-1}: mean I, unidentifiable (docs/math.md 6)
    const Se3d a = Se3d::exp(normal6(rng, 0.3, 0.1));
    A.push_back(a);
    A.push_back(a.inverse());
  }
  std::vector<Se3d> B = conjugate(A, X);
  std::shuffle(B.begin(), B.end(), rng);
  axxb_test::spit(s.path("A.txt"), pose_text(A));
  axxb_test::spit(s.path("B.txt"), pose_text(B));
  const std::string args =
      "solve --a " + s.path("A.txt") + " --b " + s.path("B.txt") + " --unordered";
  const CliRun r = s.run(args);
  EXPECT_EQ(r.code, 1) << r.out;
  EXPECT_NE(r.err.find("axxb: error: "), std::string::npos);
  const CliRun f = s.run(args + " --force");
  ASSERT_EQ(f.code, 0) << f.err;
  EXPECT_TRUE(nlohmann::json::parse(f.out).at("diagnostics").at("forced").get<bool>());
  EXPECT_NE(f.err.find("axxb: warning: --force"), std::string::npos) << f.err;
}

TEST(CliSolve, BadInputExitsTwo) {
  Scratch s;
  std::mt19937_64 rng(4);
  std::vector<Se3d> A;
  for (int i = 0; i < 12; ++i) A.push_back(Se3d::exp(normal6(rng, 0.8, 0.3)));
  axxb_test::spit(s.path("A.txt"), pose_text(A));
  A.pop_back();
  axxb_test::spit(s.path("B.txt"), pose_text(A));
  const std::string ab = " --a " + s.path("A.txt") + " --b " + s.path("B.txt");
  const CliRun sizes = s.run("solve" + ab);  // 12 vs 11 rows, paired
  EXPECT_EQ(sizes.code, 2);
  EXPECT_NE(sizes.err.find("--unordered"), std::string::npos) << sizes.err;
  EXPECT_EQ(s.run("solve" + ab + " --unordered --method park-martin").code, 2);
  EXPECT_EQ(s.run("solve" + ab + " --method batch").code, 2);
  EXPECT_EQ(s.run("solve" + ab + " --method no-such-method").code, 2);
  EXPECT_EQ(s.run("solve --a " + s.path("A.txt")).code, 2);
  EXPECT_EQ(s.run("solve" + ab + " --hand " + s.path("A.txt")).code, 2);
  EXPECT_EQ(s.run("solve" + ab + " --pairs sometimes").code, 2);
}

}  // namespace
