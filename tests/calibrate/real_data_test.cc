// axxb::calibrate on the real ETH robot-arm logs (data/robot_arm_real, README.md there): X and
// tau against the ETH tool's reference, and residual RMS against the ETH result scored with the
// same residual (Q_k vs W P(s_k + tau) X, W averaged).
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <iostream>
#include <sstream>
#include <string>

#include "axxb/calibrate/calibrate.h"
#include "axxb/io/pose_io.h"
#include "axxb/lie/metrics.h"

namespace axxb::calibrate {
namespace {

using lie::Se3d;

PoseStream read_stream(const std::string& name) {
  const io::PoseLog log =
      io::read_pose_file(std::string(AXXB_DATA_DIR) + "/robot_arm_real/" + name);
  PoseStream s;
  s.t = log.stamps;
  s.pose = log.poses;
  return s;
}

// The ETH reference X from reference_eth_tool.txt ("X tx ty tz qx qy qz qw" and "tau t").
struct Reference {
  Se3d X;
  double tau = 0;
};
Reference read_reference() {
  std::ifstream f(std::string(AXXB_DATA_DIR) + "/robot_arm_real/reference_eth_tool.txt");
  Reference r;
  std::string line;
  while (std::getline(f, line)) {
    std::istringstream in(line);
    std::string key;
    in >> key;
    if (key == "X") {
      double t[3], q[4];
      in >> t[0] >> t[1] >> t[2] >> q[0] >> q[1] >> q[2] >> q[3];
      const Eigen::Quaterniond qq(q[3], q[0], q[1], q[2]);
      r.X = Se3d(lie::So3d::unchecked(qq.normalized().toRotationMatrix()),
                 Eigen::Vector3d(t[0], t[1], t[2]));
    } else if (key == "tau") {
      in >> r.tau;
    }
  }
  return r;
}

TEST(CalibrateRealData, RobotArmMatchesTheReferenceAndBeatsItsResidual) {
  const PoseStream hand = read_stream("hand.tum"), eye = read_stream("eye.tum");
  const Reference ref = read_reference();
  ASSERT_EQ(ref.tau, -0.0345);
  Result<Calibration> r = calibrate(hand, eye);
  ASSERT_TRUE(r.ok()) << r.error().message;
  const Calibration& c = *r;
  // Real logs that determine X pass every check of the verdict, warnings included, but the
  // halves warning: the two halves of this recording disagree by d2 ~ 17 under the
  // correlation-robust covariances (docs/uncertainty.md), just above its limit 16.8 (the 99 %
  // point), so the warning still fires here. When the sigmas are honest it must flip.
  ASSERT_TRUE(c.halves.has_value());
  for (const Check& k : c.verdict.checks)
    EXPECT_EQ(k.ok, k.name != "halves") << k.name << ": " << k.message;
  const double rot_deg = lie::rotation_error(ref.X.so3(), c.X.so3()) * 180 / kPi;
  const double dt = (ref.X.translation() - c.X.translation()).norm();
  const ResidualStats eth = score(hand, eye, ref.X, ref.tau).value();
  const ResidualStats ours_avg = score(hand, eye, c.X, c.time_offset).value();
  const ResidualStats ours_ref = score(hand, eye, c.X, c.time_offset, c.W).value();
  std::cout.precision(5);
  std::cout << "[ measured ] robot_arm_real: tau " << c.time_offset << " s (std "
            << c.time_offset_std << ", alignment " << c.diagnostics.alignment.offset
            << "), X - ref: " << rot_deg << " deg, " << dt * 1000
            << " mm; t_X = " << c.X.translation().transpose()
            << ", q_X = " << c.X.so3().quaternion().coeffs().transpose() << "\n"
            << "[ measured ] route " << axxb::calibrate::to_string(c.diagnostics.initial_route)
            << " (batch "
            << (c.diagnostics.batch.ok() ? "ok"
                                         : axxb::calibrate::describe(c.diagnostics.batch.error))
            << "), inliers " << c.inliers << "/" << c.correspondences << ", sigma "
            << c.sigma_rotation << " rad / " << c.sigma_translation << " m, "
            << c.diagnostics.total_seconds << " s\n"
            << "[ measured ] residual RMS over all " << eth.count << " correspondences:\n"
            << "             ETH X, tau -0.0345, W averaged: " << eth.translation_rms * 1000
            << " mm / " << eth.rotation_rms_deg << " deg\n"
            << "             axxb, W averaged:               " << ours_avg.translation_rms * 1000
            << " mm / " << ours_avg.rotation_rms_deg << " deg ("
            << 100 * (1 - ours_avg.translation_rms / eth.translation_rms) << " % / "
            << 100 * (1 - ours_avg.rotation_rms_deg / eth.rotation_rms_deg) << " % below)\n"
            << "             axxb, W refined:                " << ours_ref.translation_rms * 1000
            << " mm / " << ours_ref.rotation_rms_deg << " deg ("
            << 100 * (1 - ours_ref.translation_rms / eth.translation_rms) << " % / "
            << 100 * (1 - ours_ref.rotation_rms_deg / eth.rotation_rms_deg) << " % below)\n"
            << "             axxb inliers only, W refined:   " << c.residuals.translation_rms * 1000
            << " mm / " << c.residuals.rotation_rms_deg << " deg\n";
  // The README's figure for the ETH X with the same residual.
  EXPECT_NEAR(eth.translation_rms, 11.90e-3, 0.05e-3);
  EXPECT_NEAR(eth.rotation_rms_deg, 0.671, 0.005);
  // X near the reference (a fraction of a degree, 1-2 cm) and tau near -0.03 s.
  EXPECT_LE(rot_deg, 1.0);
  EXPECT_LE(dt, 0.02);
  EXPECT_NEAR(c.time_offset, -0.03, 0.02);
  // Required: residual RMS (rotation and translation, each) at least 8 % below the ETH result
  // scored with the same residual (measured: 9.5 % / 8.7 %).
  EXPECT_LE(ours_avg.translation_rms, 0.92 * eth.translation_rms);
  EXPECT_LE(ours_avg.rotation_rms_deg, 0.92 * eth.rotation_rms_deg);
  // Not the dual solution (W^-1 is ~90 deg about z with |t| ~ 0.69 m).
  EXPECT_LE(c.X.translation().norm(), 0.1);
}

}  // namespace
}  // namespace axxb::calibrate
