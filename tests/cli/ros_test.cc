// End-to-end tests of the OpenCV / ROS user's path in the CLI (docs/coming_from_opencv.md,
// docs/setups.md): the result formats that drop into ROS tools (easy_handeye, ros2, ros1, urdf),
// --setup eye-in-hand|eye-to-hand on exact data, the --pairs auto default on data/usda_ds1, and
// --bag (ROS 1 bags read directly) on the small bags of tests/io/data/.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "axxb/lie/se3.h"
#include "cli_run.h"

namespace {

using axxb::Vector6d;
using axxb::lie::Se3d;
using axxb::lie::So3d;
using axxb_test::CliRun;
using axxb_test::Scratch;
using axxb_test::spit;
using ::testing::HasSubstr;

const std::string kUsda = std::string(AXXB_SOURCE_DIR) + "/data/usda_ds1/";

// Exact data are recovered to rounding through 17-digit files.
constexpr double kExactTol = 1e-9;
// OpenCV's own regression test on this data accepts 1 deg / 50 mm (data/usda_ds1/README.md).
constexpr double kUsdaRotTolDeg = 1.0;
constexpr double kUsdaTransTolM = 0.050;

Se3d random_pose(std::mt19937_64& rng, double sr, double st) {
  std::normal_distribution<double> n(0.0, 1.0);
  Vector6d x;
  for (int i = 0; i < 6; ++i) x(i) = (i < 3 ? sr : st) * n(rng);
  return Se3d::exp(x);
}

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

Se3d pose_of(const nlohmann::json& p) {
  Eigen::Matrix4d M;
  for (int i = 0; i < 4; ++i)
    for (int k = 0; k < 4; ++k) M(i, k) = p.at("matrix").at(i).at(k).get<double>();
  return Se3d::from_matrix(M);
}

double rot_err(const Se3d& a, const Se3d& b) { return (a.so3().inverse() * b.so3()).angle(); }
double trans_err(const Se3d& a, const Se3d& b) {
  return (a.translation() - b.translation()).norm() / a.translation().norm();
}

// Eye-in-hand exact logs: P = T_base_gripper, Q = T_target_camera = W P X. Writes P.txt, Q.txt.
Se3d write_eye_in_hand(const Scratch& s, const Se3d& X, int n = 12) {
  std::mt19937_64 rng(11);
  const Se3d W = random_pose(rng, 0.8, 1.0);
  std::vector<Se3d> P, Q;
  for (int i = 0; i < n; ++i) {
    P.push_back(random_pose(rng, 0.6, 0.5));
    Q.push_back(W * P.back() * X);
  }
  spit(s.path("P.txt"), pose_text(P));
  spit(s.path("Q.txt"), pose_text(Q));
  return W;
}

std::vector<double> numbers_after(const std::string& text, const std::string& key, int count) {
  std::istringstream in(text.substr(text.find(key) + key.size()));
  std::vector<double> v(count);
  for (double& x : v) in >> x;
  return v;
}

Eigen::Matrix3d from_rpy(double r, double p, double y) {
  return (Eigen::AngleAxisd(y, Eigen::Vector3d::UnitZ()) *
          Eigen::AngleAxisd(p, Eigen::Vector3d::UnitY()) *
          Eigen::AngleAxisd(r, Eigen::Vector3d::UnitX()))
      .toRotationMatrix();
}

std::vector<double> rpy_of(const std::string& urdf) {
  const std::string key = "rpy=\"";
  std::istringstream in(urdf.substr(urdf.find(key) + key.size()));
  std::vector<double> v(3);
  for (double& x : v) in >> x;
  return v;
}

TEST(CliRos, Ros2AndRos1LinesCarryX) {
  Scratch s;
  std::mt19937_64 rng(1);
  const Se3d X = random_pose(rng, 1.0, 0.3);
  write_eye_in_hand(s, X);
  const std::string solve = "solve --hand " + s.path("P.txt") + " --eye " + s.path("Q.txt") +
                            " --parent-frame tool0 --child-frame camera_link --format ";
  const CliRun r2 = s.run(solve + "ros2");
  ASSERT_EQ(r2.code, 0) << r2.err;
  EXPECT_THAT(r2.out, HasSubstr("ros2 run tf2_ros static_transform_publisher --x "));
  EXPECT_THAT(r2.out, HasSubstr(" --frame-id tool0 --child-frame-id camera_link\n"));
  const Eigen::Quaterniond q = X.so3().quaternion();
  const char* names[] = {"--x ", "--y ", "--z ", "--qx ", "--qy ", "--qz ", "--qw "};
  const double want[] = {
      X.translation().x(), X.translation().y(), X.translation().z(), q.x(), q.y(), q.z(), q.w()};
  const double sign = numbers_after(r2.out, "--qw ", 1)[0] * q.w() < 0 ? -1 : 1;
  for (int k = 0; k < 7; ++k) {
    EXPECT_NEAR(numbers_after(r2.out, names[k], 1)[0], (k < 3 ? 1 : sign) * want[k], kExactTol)
        << names[k];
  }
  const CliRun r1 = s.run(solve + "ros1");
  ASSERT_EQ(r1.code, 0) << r1.err;
  const std::vector<double> v = numbers_after(" " + r1.out, " ", 7);
  for (int k = 0; k < 7; ++k) EXPECT_NEAR(v[k], (k < 3 ? 1 : sign) * want[k], kExactTol) << k;
  EXPECT_THAT(r1.out, HasSubstr(" tool0 camera_link\n"));
  // ros: the same line as ros1, with a warning naming ros2.
  const CliRun r = s.run(solve + "ros");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(r.out, r1.out);
  EXPECT_THAT(r.err, HasSubstr("use --format ros2"));
}

TEST(CliRos, UrdfRpyRoundTrip) {
  Scratch s;
  std::mt19937_64 rng(2);
  // A generic rotation, and one at pitch = +90 deg (gimbal lock: roll and yaw not separable).
  const Se3d generic = random_pose(rng, 1.0, 0.3);
  const Se3d locked(
      So3d::exp(Eigen::Vector3d(0, M_PI / 2, 0)) * So3d::exp(Eigen::Vector3d(0.3, 0, 0)),
      Eigen::Vector3d(0.1, -0.2, 0.3));
  for (const Se3d& X : {generic, locked}) {
    write_eye_in_hand(s, X);
    const CliRun r = s.run("solve --hand " + s.path("P.txt") + " --eye " + s.path("Q.txt") +
                           " --format urdf --parent-frame tool0 --child-frame cam");
    ASSERT_EQ(r.code, 0) << r.err;
    EXPECT_THAT(r.out, HasSubstr("<joint name=\"tool0_to_cam\" type=\"fixed\">"));
    EXPECT_THAT(r.out, HasSubstr("<parent link=\"tool0\"/>"));
    EXPECT_THAT(r.out, HasSubstr("<child link=\"cam\"/>"));
    const std::vector<double> rpy = rpy_of(r.out);
    const Eigen::Matrix3d R = from_rpy(rpy[0], rpy[1], rpy[2]);
    EXPECT_LT((R - X.rotation()).norm(), 1e-8) << r.out;
    const std::vector<double> xyz = numbers_after(r.out, "xyz=\"", 3);
    for (int k = 0; k < 3; ++k) EXPECT_NEAR(xyz[k], X.translation()(k), kExactTol);
  }
}

TEST(CliRos, EasyHandeyeYamlKeysAndFrames) {
  Scratch s;
  std::mt19937_64 rng(3);
  const Se3d X = random_pose(rng, 1.0, 0.3);
  write_eye_in_hand(s, X);
  const std::string solve = "solve --hand " + s.path("P.txt") + " --eye " + s.path("Q.txt") +
                            " --format easy_handeye --parent-frame tool0 --child-frame cam"
                            " --robot-base-frame base --tracking-marker-frame board";
  const CliRun r = s.run(solve);
  ASSERT_EQ(r.code, 0) << r.err;
  for (const char* line :
       {"parameters:\n", "  eye_on_hand: true\n", "  robot_base_frame: \"base\"\n",
        "  robot_effector_frame: \"tool0\"\n", "  tracking_base_frame: \"cam\"\n",
        "  tracking_marker_frame: \"board\"\n", "  namespace: \"easy_handeye_eye_on_hand\"\n",
        "transformation:\n", "  qw: "}) {
    EXPECT_THAT(r.out, HasSubstr(line));
  }
  EXPECT_NEAR(numbers_after(r.out, "  x: ", 1)[0], X.translation().x(), kExactTol);
  EXPECT_NEAR(numbers_after(r.out, "  z: ", 1)[0], X.translation().z(), kExactTol);
  // Eye on base: the transformation's parent is the robot base (--parent-frame). These logs are
  // eye-in-hand ones, which as eye-to-hand fit nothing (the verdict refuses them): --force, since
  // only the YAML's frames are checked here.
  const CliRun b =
      s.run(solve + " --setup eye-to-hand --robot-effector-frame ee --conventions off --force");
  ASSERT_EQ(b.code, 0) << b.err;
  EXPECT_THAT(b.out, HasSubstr("  eye_on_hand: false\n"));
  EXPECT_THAT(b.out, HasSubstr("  robot_base_frame: \"tool0\"\n"));
  EXPECT_THAT(b.out, HasSubstr("  robot_effector_frame: \"ee\"\n"));
  // yaml is the JSON result itself, rendered as YAML.
  const CliRun y =
      s.run("solve --hand " + s.path("P.txt") + " --eye " + s.path("Q.txt") + " --format yaml");
  ASSERT_EQ(y.code, 0) << y.err;
  EXPECT_EQ(y.out.rfind("X:\n  matrix:\n", 0), 0u) << "the answer leads:\n" << y.out;
  EXPECT_THAT(y.out, HasSubstr("setup: \"eye-in-hand\"\n"));
}

TEST(CliRos, EyeInHandAndEyeToHandExact) {
  Scratch s;
  std::mt19937_64 rng(4);
  const Se3d X = random_pose(rng, 1.0, 0.3);
  const Se3d W = write_eye_in_hand(s, X);
  const CliRun in = s.run("solve --hand " + s.path("P.txt") + " --eye " + s.path("Q.txt") +
                          " --setup eye-in-hand");
  ASSERT_EQ(in.code, 0) << in.err;
  const nlohmann::json ji = nlohmann::json::parse(in.out);
  EXPECT_LT(rot_err(pose_of(ji["X"]), X), kExactTol);
  EXPECT_LT(trans_err(pose_of(ji["X"]), X), kExactTol);
  EXPECT_LT(rot_err(pose_of(ji["T_target_base"]), W), kExactTol);
  EXPECT_LT(trans_err(pose_of(ji["T_target_base"]), W), kExactTol);

  // Eye-to-hand: camera fixed at T_base_camera, marker at T_gripper_marker on the gripper; the
  // eye log is the camera pose in the marker frame, T_marker_camera.
  const Se3d base_camera = random_pose(rng, 1.0, 1.0);
  const Se3d gripper_marker = random_pose(rng, 0.5, 0.1);
  std::vector<Se3d> P, Q;
  for (int i = 0; i < 12; ++i) {
    P.push_back(random_pose(rng, 0.6, 0.5));
    Q.push_back((base_camera.inverse() * P.back() * gripper_marker).inverse());
  }
  spit(s.path("P2.txt"), pose_text(P));
  spit(s.path("Q2.txt"), pose_text(Q));
  for (const char* method : {"park-martin", "ml", "daniilidis", "tsai-lenz"}) {
    const CliRun to = s.run("solve --hand " + s.path("P2.txt") + " --eye " + s.path("Q2.txt") +
                            " --setup eye-to-hand --method " + method);
    ASSERT_EQ(to.code, 0) << method << to.err;
    const nlohmann::json jt = nlohmann::json::parse(to.out);
    EXPECT_EQ(jt["setup"], "eye-to-hand");
    EXPECT_LT(rot_err(pose_of(jt["X"]), base_camera), kExactTol) << method;
    EXPECT_LT(trans_err(pose_of(jt["X"]), base_camera), kExactTol) << method;
    EXPECT_LT(rot_err(pose_of(jt["T_gripper_marker"]), gripper_marker), kExactTol) << method;
    EXPECT_LT(trans_err(pose_of(jt["T_gripper_marker"]), gripper_marker), kExactTol) << method;
  }
  // The same logs as eye-in-hand fit only with one log inverted: the convention check says so.
  const CliRun wrong = s.run("solve --hand " + s.path("P2.txt") + " --eye " + s.path("Q2.txt"));
  EXPECT_EQ(wrong.code, 1) << wrong.out;
  EXPECT_THAT(wrong.err, HasSubstr("--invert-"));
  // --setup needs absolute poses.
  const CliRun motions =
      s.run("solve --a " + s.path("P2.txt") + " --b " + s.path("Q2.txt") + " --setup eye-to-hand");
  EXPECT_EQ(motions.code, 2);
  EXPECT_THAT(motions.err, HasSubstr("--setup applies to --hand/--eye"));
}

double max_abs_diff(const nlohmann::json& a, const nlohmann::json& b) {
  double d = 0;
  for (int i = 0; i < 4; ++i)
    for (int k = 0; k < 4; ++k)
      d = std::max(d, std::abs(a["matrix"][i][k].get<double>() - b["matrix"][i][k].get<double>()));
  return d;
}

// calibrate --setup eye-to-hand on simulated stamped logs (`axxb simulate`: 1e-3 rad / 1e-3 m
// pose noise, 900 eye poses): the user's hand log T_base_gripper is the inverse of the simulated
// hand log, so the solver sees the simulated logs and must return X = T_base_camera and
// T_gripper_marker = W^-1. The noise gives errors ~1e-4; 2e-3 is far below a wrong frame.
TEST(CliRos, CalibrateEyeToHand) {
  constexpr double kSimTol = 2e-3;
  Scratch s;
  const std::string dir = s.path("sim");
  ASSERT_EQ(s.run("simulate --quiet --duration 30 --out " + dir).code, 0);
  ASSERT_EQ(s.run("convert --invert " + dir + "/hand.tum " + s.path("hand_inv.tum")).code, 0);
  const CliRun r = s.run("calibrate --quiet --hand " + s.path("hand_inv.tum") + " --eye " + dir +
                         "/eye.tum --setup eye-to-hand");
  ASSERT_EQ(r.code, 0) << r.err;
  const nlohmann::json j = nlohmann::json::parse(r.out);
  const nlohmann::json truth = nlohmann::json::parse(axxb_test::slurp(dir + "/truth.json"));
  EXPECT_EQ(j["setup"], "eye-to-hand");
  EXPECT_LT(max_abs_diff(j["X"], truth["X"]), kSimTol);
  nlohmann::json w_inv;
  w_inv["matrix"] = nlohmann::json::array();
  const Eigen::Matrix4d Wi = pose_of(truth["W"]).inverse().matrix();
  for (int i = 0; i < 4; ++i) w_inv["matrix"].push_back({Wi(i, 0), Wi(i, 1), Wi(i, 2), Wi(i, 3)});
  EXPECT_LT(max_abs_diff(j["T_gripper_marker"], w_inv), kSimTol);
  // The same logs as eye-in-hand: one log fits only inverted, and the check refuses them.
  const CliRun wrong =
      s.run("calibrate --quiet --hand " + s.path("hand_inv.tum") + " --eye " + dir + "/eye.tum");
  EXPECT_EQ(wrong.code, 1);
}

// The hand log as `rostopic echo -p /tf` CSV (two transforms per message, the hand one second)
// and the eye log with JPL quaternions in w x y z order: the flags that read them recover X.
TEST(CliRos, RostopicCsvAndQuaternionOptionsSolveExactly) {
  Scratch s;
  std::mt19937_64 rng(9);
  const Se3d X = random_pose(rng, 1.0, 0.3);
  const Se3d W = random_pose(rng, 0.8, 1.0);
  std::string csv =
      "%time,field.transforms0.header.seq,field.transforms0.header.stamp,"
      "field.transforms0.header.frame_id,field.transforms0.child_frame_id,"
      "field.transforms0.transform.translation.x,field.transforms0.transform.translation.y,"
      "field.transforms0.transform.translation.z,field.transforms0.transform.rotation.x,"
      "field.transforms0.transform.rotation.y,field.transforms0.transform.rotation.z,"
      "field.transforms0.transform.rotation.w\n";
  std::string eye;
  char buf[640];
  for (int i = 0; i < 12; ++i) {
    const Se3d P = random_pose(rng, 0.6, 0.5), Q = W * P * X;
    const Eigen::Quaterniond p = P.so3().quaternion(), q = Q.so3().quaternion();
    const long long ns = 1700000000000000000LL + 100000000LL * i;
    std::snprintf(buf, sizeof buf,
                  "%lld,%d,%lld,map,odom,0,0,0,0,0,0,1,%d,%lld,/base_link,tool0,%.17g,%.17g,%.17g,"
                  "%.17g,%.17g,%.17g,%.17g\n",
                  ns, i, ns, i, ns, P.translation().x(), P.translation().y(), P.translation().z(),
                  p.x(), p.y(), p.z(), p.w());
    csv += buf;
    // JPL numbers of Q's rotation: the conjugate of its Hamilton quaternion; w first.
    std::snprintf(buf, sizeof buf, "%.17g %.17g %.17g %.17g %.17g %.17g %.17g\n",
                  Q.translation().x(), Q.translation().y(), Q.translation().z(), q.w(), -q.x(),
                  -q.y(), -q.z());
    eye += buf;
  }
  spit(s.path("tf.csv"), csv);
  spit(s.path("eye.txt"), eye);
  const std::string args = "solve --hand " + s.path("tf.csv") + " --eye " + s.path("eye.txt");
  const CliRun r =
      s.run(args + " --hand-frame base_link:tool0 --eye-quaternion-order wxyz --eye-jpl");
  ASSERT_EQ(r.code, 0) << r.err;
  const Se3d got = pose_of(nlohmann::json::parse(r.out)["X"]);
  EXPECT_LT(rot_err(got, X), kExactTol);
  EXPECT_LT(trans_err(got, X), kExactTol);
  // Without the JPL flag the eye rotations are transposed: no X relates the logs.
  EXPECT_EQ(s.run(args + " --hand-frame base_link:tool0 --eye-quaternion-order wxyz").code, 1);
  const CliRun no_frame = s.run(args + " --eye-quaternion-order wxyz --eye-jpl");
  EXPECT_EQ(no_frame.code, 2);
  EXPECT_THAT(no_frame.err, HasSubstr("choose the transform with --hand-frame PARENT:CHILD"));
  const CliRun wrong = s.run(args + " --hand-frame tool0:base_link --eye-quaternion-order wxyz");
  EXPECT_EQ(wrong.code, 2);
  EXPECT_THAT(wrong.err, HasSubstr("base_link:tool0, map:odom"));
  // convert writes the selected transform as TUM (stamps in s).
  const CliRun c =
      s.run("convert " + s.path("tf.csv") + " " + s.path("hand.tum") + " --frame base_link:tool0");
  ASSERT_EQ(c.code, 0) << c.err;
  EXPECT_THAT(axxb_test::slurp(s.path("hand.tum")), HasSubstr("1700000000.1 "));
}

// --pairs auto on 250 poses: 31125 pairs, over the 20000 motions of methods that form them, so
// tsai-lenz gets the window K = 100 (sum_{d=1..100} (250 - d) = 19950 motions); park-martin
// never forms them and keeps all pairs.
TEST(CliRos, AutoPairsFallBackToAWindow) {
  Scratch s;
  std::mt19937_64 rng(5);
  const Se3d X = random_pose(rng, 1.0, 0.3);
  write_eye_in_hand(s, X, 250);
  const std::string args = "solve --hand " + s.path("P.txt") + " --eye " + s.path("Q.txt");
  const CliRun w = s.run(args + " --method tsai-lenz");
  ASSERT_EQ(w.code, 0) << w.err;
  const nlohmann::json jw = nlohmann::json::parse(w.out);
  EXPECT_EQ(jw["pairs"], "window");
  EXPECT_EQ(jw["n_pairs"], 19950);
  EXPECT_LT(rot_err(pose_of(jw["X"]), X), kExactTol);
  const CliRun a = s.run(args + " --method park-martin");
  ASSERT_EQ(a.code, 0) << a.err;
  const nlohmann::json ja = nlohmann::json::parse(a.out);
  EXPECT_EQ(ja["pairs"], "all");
  EXPECT_EQ(ja["n_pairs"], 31125);
}

// X_hand_eye of data/usda_ds1/reference_tabb_rwhe.txt (Tabb's published result, axxb frames).
Se3d usda_reference() {
  std::ifstream in(kUsda + "reference_tabb_rwhe.txt");
  std::string name;
  for (std::string line; std::getline(in, line);) {
    std::istringstream l(line);
    double t[3], q[4];
    if (l >> name && name == "X_hand_eye" &&
        l >> t[0] >> t[1] >> t[2] >> q[0] >> q[1] >> q[2] >> q[3]) {
      return Se3d(So3d::from_quaternion(Eigen::Quaterniond(q[3], q[0], q[1], q[2])),
                  Eigen::Vector3d(t[0], t[1], t[2]));
    }
  }
  ADD_FAILURE() << "no X_hand_eye in the reference file";
  return Se3d();
}

TEST(CliRos, UsdaDefaultsLandNearTheReference) {
  Scratch s;
  const Se3d ref = usda_reference();
  for (const char* method : {"park-martin", "daniilidis", "andreff", "ml"}) {
    const CliRun r =
        s.run("solve --hand " + kUsda + "hand.tum --eye " + kUsda + "eye.tum --method " + method);
    ASSERT_EQ(r.code, 0) << method << r.err;
    const nlohmann::json j = nlohmann::json::parse(r.out);
    EXPECT_EQ(j["pairs"], "all") << method;
    const Se3d X = pose_of(j["X"]);
    const double rot = rot_err(X, ref) * 180 / M_PI;
    const double trans = (X.translation() - ref.translation()).norm();
    std::printf("usda_ds1 solve --method %-12s %.3f deg %.1f mm\n", method, rot, 1000 * trans);
    EXPECT_LT(rot, kUsdaRotTolDeg) << method;
    EXPECT_LT(trans, kUsdaTransTolM) << method;
  }
}

// The eye log given inverted: the rotation test passes it on this data (1.12 x the noise), the
// translation test refuses it (docs/robustness.md), and auto inverts it back.
TEST(CliRos, UsdaInvertedEyeIsRefusedByTheTranslationTest) {
  Scratch s;
  const std::string args =
      "solve --hand " + kUsda + "hand.tum --eye " + kUsda + "eye.tum --invert-eye";
  const CliRun bad = s.run(args);
  EXPECT_EQ(bad.code, 1);
  EXPECT_THAT(bad.err, HasSubstr("per-pose translation residual RMS"));
  EXPECT_THAT(bad.err, HasSubstr("drop --invert-eye"));
  const CliRun fixed = s.run(args + " --conventions auto");
  ASSERT_EQ(fixed.code, 0) << fixed.err;
  const nlohmann::json j = nlohmann::json::parse(fixed.out);
  EXPECT_EQ(j["conventions"]["translation_check"]["inverted"], "eye");
  EXPECT_EQ(j["conventions"]["eye"], "as-is");  // --invert-eye undone
  const Se3d X = pose_of(j["X"]);
  EXPECT_LT(rot_err(X, usda_reference()) * 180 / M_PI, kUsdaRotTolDeg);
  EXPECT_LT((X.translation() - usda_reference().translation()).norm(), kUsdaTransTolM);
}

const std::string kBags = std::string(AXXB_SOURCE_DIR) + "/tests/io/data/";

// convert --bag: the topic and the tf chain of tests/io/data/make_bags.py's bags as TUM rows.
TEST(CliRos, ConvertBagWritesTheSourceAsTum) {
  Scratch s;
  const CliRun topic = s.run("convert --bag " + kBags + "tiny_lz4.bag /camera/pose -");
  ASSERT_EQ(topic.code, 0) << topic.err;
  EXPECT_THAT(topic.out, HasSubstr("(ROS 1 bag, source /camera/pose)"));
  EXPECT_THAT(topic.out, HasSubstr("\n100.000000007 0 0 0 0 0 0 1\n"));
  const CliRun chain = s.run("convert --bag " + kBags + "tiny_bz2.bag base_link:tool0 -");
  ASSERT_EQ(chain.code, 0) << chain.err;
  EXPECT_THAT(chain.out, HasSubstr("\n103.000000007 0 0 0.8 0 0 0 1\n"));
  const CliRun inverted =
      s.run("convert --bag " + kBags + "tiny_none.bag base_link:tool0 - --invert");
  EXPECT_THAT(inverted.out, HasSubstr("\n103.000000007 -0 -0 -0.8 0 0 0 1\n"));
}

// --bag refusals exit 2 with the project's `axxb: error: FILE: reason`.
TEST(CliRos, BagRefusals) {
  Scratch s;
  const std::string bag = kBags + "tiny_none.bag";
  CliRun r = s.run("convert --bag " + bag + " /nope " + s.path("o.tum"));
  EXPECT_EQ(r.code, 2);
  EXPECT_THAT(r.err, HasSubstr("axxb: error: " + bag + ": '/nope' is not a topic of the bag"));
  r = s.run("calibrate --bag " + bag + " --hand base_link:camera --eye /camera/pose");
  EXPECT_EQ(r.code, 2);
  EXPECT_THAT(r.err, HasSubstr("its tf edges: base_link:flange, flange:tool0"));
  r = s.run("calibrate --bag " + s.path("none.bag") + " --hand a:b --eye /camera/pose");
  EXPECT_EQ(r.code, 2);
  EXPECT_THAT(r.err, HasSubstr("none.bag: cannot open"));
  r = s.run("calibrate --bag " + bag +
            " --hand base_link:tool0 --eye /camera/pose --hand-frame a:b");
  EXPECT_EQ(r.code, 2);
  EXPECT_THAT(r.err, HasSubstr("--hand-frame is for rostopic CSV"));
  r = s.run("convert --bag " + bag + " /camera/pose " + bag);
  EXPECT_EQ(r.code, 2);
  EXPECT_THAT(r.err, HasSubstr("output is the same file as input"));
}

}  // namespace
