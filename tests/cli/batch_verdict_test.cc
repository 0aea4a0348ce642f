// End-to-end tests of `axxb solve --unordered --method batch` and its verdict (docs/trust.md,
// "Batch"): the nearly isotropic sets of docs/math.md 6 are refused (exit 1, naming the failed
// check and what to record), --force answers with "verdict": {"ok": false}, and a clearly
// anisotropic spread is accepted with every check in the output. The data are the batch tests'
// generator (tests/batch/batch_data.h, header-only on axxb::lie).
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "axxb/lie/se3.h"
#include "batch/batch_data.h"
#include "cli_run.h"

namespace {

using axxb::lie::Se3d;
using axxb_test::CliRun;
using axxb_test::Scratch;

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

Se3d x_of(const nlohmann::json& j) {
  Eigen::Matrix4d M;
  for (int i = 0; i < 4; ++i)
    for (int k = 0; k < 4; ++k) M(i, k) = j.at("X").at("matrix").at(i).at(k).get<double>();
  return Se3d::from_matrix(M);
}

std::string write_sets(Scratch& s, const axxb::testing::BatchData& d, const std::string& tag) {
  axxb_test::spit(s.path(tag + "A.txt"), pose_text(d.A));
  axxb_test::spit(s.path(tag + "B.txt"), pose_text(d.B));
  return "solve --a " + s.path(tag + "A.txt") + " --b " + s.path(tag + "B.txt") +
         " --unordered --method batch";
}

// The nearly isotropic case of docs/math.md 6: eigenvalues ~0.038 rad^2 (k = 0.195, stds (1, 1,
// 1)), n = 3000, B the shuffled A with noise. The sample's axes are not the spread's
// (spread_anisotropy), whatever the noise: exit 1 with the check and its advice; --force gives the
// answer with ok false.
TEST(CliBatchVerdict, NearlyIsotropicSetsRefusedAtAnyNoise) {
  Scratch s;
  for (double noise : {1e-5, 1e-3}) {
    axxb::testing::BatchDataSpec spec;
    spec.n = 3000;
    spec.k = 0.195;
    spec.stds_shape = Eigen::Vector3d(1, 1, 1);
    spec.noise_B = noise;
    const auto d = axxb::testing::make_batch_data(spec, 1400);
    const std::string args = write_sets(s, d, "iso");
    const CliRun r = s.run(args);
    EXPECT_EQ(r.code, 1) << "noise " << noise << ": " << r.out;
    EXPECT_NE(r.err.find("axxb: error: "), std::string::npos) << r.err;
    EXPECT_NE(r.err.find("spread_anisotropy"), std::string::npos) << r.err;
    EXPECT_NE(r.err.find("clearly different rotation spreads"), std::string::npos) << r.err;
    EXPECT_TRUE(r.out.empty()) << r.out;

    const CliRun f = s.run(args + " --force");
    ASSERT_EQ(f.code, 0) << f.err;
    const nlohmann::json j = nlohmann::json::parse(f.out);
    EXPECT_FALSE(j.at("verdict").at("ok").get<bool>());
    EXPECT_TRUE(j.at("diagnostics").at("forced").get<bool>());
    bool named = false;
    for (const auto& c : j.at("verdict").at("checks")) {
      if (c.at("name") == "spread_anisotropy") {
        named = true;
        EXPECT_FALSE(c.at("ok").get<bool>());
        EXPECT_LT(c.at("value").get<double>(), c.at("limit").get<double>());
        EXPECT_FALSE(c.at("advice").get<std::string>().empty());
      }
    }
    EXPECT_TRUE(named) << f.out;
    EXPECT_NE(f.err.find("axxb: warning: --force"), std::string::npos) << f.err;
  }
}

// A clearly anisotropic spread (stds (1, 2, 3) k) with the same size and noise: exit 0, every
// check passes and is printed, and X is right.
TEST(CliBatchVerdict, AnisotropicSetsAccepted) {
  Scratch s;
  for (double noise : {1e-5, 1e-3}) {
    axxb::testing::BatchDataSpec spec;
    spec.n = 3000;
    spec.k = 0.195;
    spec.noise_B = noise;
    const auto d = axxb::testing::make_batch_data(spec, 1500);
    const CliRun r = s.run(write_sets(s, d, "aniso"));
    ASSERT_EQ(r.code, 0) << r.err;
    const nlohmann::json j = nlohmann::json::parse(r.out);
    EXPECT_TRUE(j.at("verdict").at("ok").get<bool>());
    std::vector<std::string> names;
    for (const auto& c : j.at("verdict").at("checks")) names.push_back(c.at("name"));
    ASSERT_GE(names.size(), 3u);
    EXPECT_EQ(names[0], "predicted_rotation_error");
    EXPECT_EQ(names[1], "spread_anisotropy");
    EXPECT_EQ(names[2], "candidate_margin");
    EXPECT_LT((d.X.so3().inverse() * x_of(j).so3()).angle(), 0.01);
    EXPECT_LE(j.at("diagnostics").at("predicted_rotation_error_bound_c").get<double>(), 0.05);
  }
}

}  // namespace
