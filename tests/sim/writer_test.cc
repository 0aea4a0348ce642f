// Tests of write_simulation: TUM files that re-read to the same poses, and truth.json.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "axxb/sim/simulate.h"
#ifdef AXXB_SIM_TEST_HAVE_IO
#include <cerrno>

#include "axxb/io/file.h"
#include "axxb/io/pose_io.h"
#endif

namespace axxb::sim {
namespace {

using lie::Se3d;

// A TUM reader independent of axxb::io: '#' lines skipped, 8 numbers per line.
struct TumFile {
  std::vector<double> stamps;
  std::vector<Se3d> poses;
  std::vector<double> qw;
  std::vector<std::size_t> token_lengths;
};

TumFile read_tum(const std::filesystem::path& path) {
  std::ifstream f(path);
  TumFile out;
  std::string line;
  while (std::getline(f, line)) {
    if (line.empty() || line[0] == '#') continue;
    std::istringstream in(line);
    std::string tok;
    double v[8];
    for (double& x : v) {
      in >> tok;
      x = std::stod(tok);
      out.token_lengths.push_back(tok.size());
    }
    EXPECT_FALSE(in >> tok) << "extra token in " << line;
    const Eigen::Quaterniond q(v[7], v[4], v[5], v[6]);
    out.stamps.push_back(v[0]);
    out.poses.emplace_back(lie::So3d::from_quaternion(q, 1e-12), Eigen::Vector3d(v[1], v[2], v[3]));
    out.qw.push_back(v[7]);
  }
  return out;
}

std::filesystem::path temp_dir(const std::string& name) {
  const std::filesystem::path d = std::filesystem::temp_directory_path() /
                                  ("axxb_sim_test_" + std::to_string(::getpid()) + "_" + name);
  std::filesystem::remove_all(d);
  return d;
}

SimulationOptions messy() {
  SimulationOptions o;
  o.hand.duration = o.eye.duration = 10;
  o.seed = 5;
  o.hand.jitter_std = 1e-3;
  o.eye.dropout_probability = 0.05;
  o.eye.outlier_fraction = 0.02;
  o.eye.gaps = {{2.0, 3.0}};
  o.drift_ppm = 50;
  o.time_offset = -1.25;
  return o;
}

TEST(Writer, TumFilesReReadToTheSamePoses) {
  const auto r = simulate(messy());
  ASSERT_TRUE(r.ok());
  const std::filesystem::path dir = temp_dir("tum") / "nested";
  write_simulation(*r, dir.string());
  for (const auto& [file, stream] :
       {std::pair{"hand.tum", &r->hand}, std::pair{"eye.tum", &r->eye}}) {
    const TumFile t = read_tum(dir / file);
    ASSERT_EQ(t.stamps.size(), stream->stamps.size()) << file;
    for (std::size_t i = 0; i < t.stamps.size(); ++i) {
      ASSERT_EQ(t.stamps[i], stream->stamps[i]);  // 17 significant digits round-trip exactly
      ASSERT_LT((t.poses[i].matrix() - stream->poses[i].matrix()).cwiseAbs().maxCoeff(), 1e-12);
      ASSERT_GE(t.qw[i], 0.0);
    }
#ifdef AXXB_SIM_TEST_HAVE_IO
    const io::PoseLog log = io::read_pose_file((dir / file).string());
    ASSERT_TRUE(log.has_stamps);
    ASSERT_EQ(log.stamps, stream->stamps) << file;
    EXPECT_TRUE(log.warnings.empty()) << log.warnings.front();
    for (std::size_t i = 0; i < log.poses.size(); ++i) {
      ASSERT_LT((log.poses[i].matrix() - stream->poses[i].matrix()).cwiseAbs().maxCoeff(), 1e-12);
    }
#endif
  }
  std::filesystem::remove_all(dir.parent_path());
}

TEST(Writer, TruthJsonHoldsTheTruthAndEveryOption) {
  SimulationOptions o = messy();
  o.motion.kind = MotionKind::kSingleAxis;
  const auto r = simulate(o);
  ASSERT_TRUE(r.ok());
  const std::filesystem::path dir = temp_dir("json");
  write_simulation(*r, dir.string());
  std::ifstream f(dir / "truth.json");
  const nlohmann::json j = nlohmann::json::parse(f);
  EXPECT_EQ(j.dump(2) + "\n", truth_json(*r));
  for (const auto& [key, H] : {std::pair{"X", &r->X}, std::pair{"W", &r->W}}) {
    const nlohmann::json& p = j.at(key);
    for (int a = 0; a < 4; ++a) {
      for (int b = 0; b < 4; ++b) {
        EXPECT_EQ(p.at("matrix").at(a).at(b).get<double>(), H->matrix()(a, b));
      }
    }
    for (int a = 0; a < 3; ++a)
      EXPECT_EQ(p.at("translation").at(a).get<double>(), H->translation()(a));
    const Eigen::Quaterniond q(
        p.at("quaternion_xyzw").at(3).get<double>(), p.at("quaternion_xyzw").at(0).get<double>(),
        p.at("quaternion_xyzw").at(1).get<double>(), p.at("quaternion_xyzw").at(2).get<double>());
    EXPECT_GE(q.w(), 0.0);
    EXPECT_LT((q.toRotationMatrix() - H->rotation()).norm(), 1e-15);
  }
  EXPECT_EQ(j.at("time_offset").get<double>(), -1.25);
  EXPECT_DOUBLE_EQ(j.at("drift").get<double>(), 50e-6);
  EXPECT_EQ(j.at("drift_ppm").get<double>(), 50);
  EXPECT_EQ(j.at("drift_reference_time").get<double>(), r->eye.stamps.front());
  EXPECT_EQ(j.at("seed").get<std::uint64_t>(), 5u);
  EXPECT_EQ(j.at("rates").at("hand_hz").get<double>(), 100);
  EXPECT_EQ(j.at("rates").at("eye_hz").get<double>(), 30);
  EXPECT_EQ(j.at("noise").at("eye").at("rotation").get<double>(), 1e-3);
  const nlohmann::json& opt = j.at("options");
  EXPECT_EQ(opt.at("hand").at("jitter_std").get<double>(), 1e-3);
  EXPECT_EQ(opt.at("eye").at("dropout_probability").get<double>(), 0.05);
  EXPECT_EQ(opt.at("eye").at("gaps").at(0).at(1).get<double>(), 3.0);
  EXPECT_EQ(opt.at("motion").at("kind").get<std::string>(), "single_axis");
  EXPECT_EQ(opt.at("integrator").at("relative_tolerance").get<double>(), 1e-12);
  EXPECT_EQ(j.at("streams").at("eye").at("outlier_indices").get<std::vector<std::size_t>>(),
            r->eye.outlier_indices);
  EXPECT_EQ(j.at("streams").at("eye").at("samples").get<std::size_t>(), r->eye.stamps.size());
  EXPECT_EQ(j.at("profile").at("terms").size(), r->options.profile->terms.size());
  std::filesystem::remove_all(dir);
}

TEST(Writer, RefusesAPathItCannotCreate) {
  const auto r = simulate(messy());
  ASSERT_TRUE(r.ok());
  const std::filesystem::path dir = temp_dir("file");
  std::filesystem::create_directories(dir);
  std::ofstream(dir / "plain") << "x";
  EXPECT_THROW(write_simulation(*r, (dir / "plain").string()), InvalidArgument);
  EXPECT_THROW(write_simulation(*r, (dir / "plain" / "sub").string()), InvalidArgument);
  std::filesystem::remove_all(dir);
}

#ifdef AXXB_SIM_TEST_HAVE_IO
std::string slurp(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

// A re-run whose write fails midway (here: eye.tum hits a full disk, injected through io's test
// seam) leaves the previous hand.tum, eye.tum and truth.json as they were, and no temporary.
TEST(Writer, AFailedRerunLeavesThePreviousSetWhole) {
  const auto first = simulate(messy());
  SimulationOptions o = messy();
  o.seed = 6;
  const auto second = simulate(o);
  ASSERT_TRUE(first.ok() && second.ok());
  const std::filesystem::path dir = temp_dir("set");
  write_simulation(*first, dir.string());
  const std::string hand = slurp(dir / "hand.tum"), eye = slurp(dir / "eye.tum"),
                    truth = slurp(dir / "truth.json");
  io::test_seams::set_before_write([](const std::string& target) {
    return target.size() >= 7 && target.compare(target.size() - 7, 7, "eye.tum") == 0 ? ENOSPC : 0;
  });
  EXPECT_THROW(write_simulation(*second, dir.string()), InvalidArgument);
  io::test_seams::set_before_write(nullptr);
  EXPECT_EQ(slurp(dir / "hand.tum"), hand);
  EXPECT_EQ(slurp(dir / "eye.tum"), eye);
  EXPECT_EQ(slurp(dir / "truth.json"), truth);
  EXPECT_EQ(std::distance(std::filesystem::directory_iterator(dir),
                          std::filesystem::directory_iterator()),
            3);
  write_simulation(*second, dir.string());
  EXPECT_EQ(slurp(dir / "truth.json"), truth_json(*second));
  std::filesystem::remove_all(dir);
}
#endif

}  // namespace
}  // namespace axxb::sim
