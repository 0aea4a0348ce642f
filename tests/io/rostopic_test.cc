// Tests of the ROS-facing inputs of axxb::io: the quaternion column order, JPL quaternions
// (ReadOptions), and the `rostopic echo -p /tf` CSV reader (axxb/io/rostopic.h).
#include "axxb/io/rostopic.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <string>

#include "axxb/io/io.h"

namespace {

using axxb::io::ParseError;
using axxb::io::PoseLog;
using axxb::io::ReadOptions;
using ::testing::HasSubstr;

// A rotation of 0.9 rad about a skewed axis: q = (x y z w) Hamilton.
const double kQ[4] = {0.3 * 0.4349655341112302, 0.5 * 0.4349655341112302, -0.7 * 0.4349655341112302,
                      0.9004471023526769};

std::string temp_file(const std::string& name, const std::string& text) {
  const std::string path = ::testing::TempDir() + "/" + name;
  std::ofstream(path, std::ios::binary) << text;
  return path;
}

TEST(QuaternionOptions, WxyzOrderReadsTheSamePose) {
  char xyzw[256], wxyz[256];
  std::snprintf(xyzw, sizeof xyzw, "1 2 3 %.17g %.17g %.17g %.17g\n", kQ[0], kQ[1], kQ[2], kQ[3]);
  std::snprintf(wxyz, sizeof wxyz, "1 2 3 %.17g %.17g %.17g %.17g\n", kQ[3], kQ[0], kQ[1], kQ[2]);
  const PoseLog a = axxb::io::parse_pose_text(xyzw, "a");
  ReadOptions o;
  o.quaternion_order = axxb::io::QuaternionOrder::kWxyz;
  const PoseLog b = axxb::io::parse_pose_text(wxyz, "b", o);
  EXPECT_LT((a.poses[0].matrix() - b.poses[0].matrix()).norm(), 1e-15);
  // Read in the wrong order the same numbers are a different rotation.
  const PoseLog c = axxb::io::parse_pose_text(wxyz, "c");
  EXPECT_GT((a.poses[0].rotation() - c.poses[0].rotation()).norm(), 0.1);
  EXPECT_EQ(axxb::io::parse_quaternion_order("wxyz"), axxb::io::QuaternionOrder::kWxyz);
  EXPECT_THROW(axxb::io::parse_quaternion_order("wzyx"), axxb::InvalidArgument);
}

TEST(QuaternionOptions, JplIsTheTransposedRotation) {
  char line[256];
  std::snprintf(line, sizeof line, "0 1 2 3 %.17g %.17g %.17g %.17g\n", kQ[0], kQ[1], kQ[2], kQ[3]);
  const PoseLog h = axxb::io::parse_pose_text(line, "h");
  ReadOptions o;
  o.jpl = true;
  const PoseLog j = axxb::io::parse_pose_text(line, "j", o);
  EXPECT_LT((j.poses[0].rotation() - h.poses[0].rotation().transpose()).norm(), 1e-15);
  EXPECT_EQ(j.poses[0].translation(), h.poses[0].translation());
}

// rostopic echo -p /tf: %time, then 11 fields per transform.
const char* kHeader =
    "%time,field.transforms0.header.seq,field.transforms0.header.stamp,"
    "field.transforms0.header.frame_id,field.transforms0.child_frame_id,"
    "field.transforms0.transform.translation.x,field.transforms0.transform.translation.y,"
    "field.transforms0.transform.translation.z,field.transforms0.transform.rotation.x,"
    "field.transforms0.transform.rotation.y,field.transforms0.transform.rotation.z,"
    "field.transforms0.transform.rotation.w\n";

TEST(RostopicCsv, SelectsTheFramePairFromMessagesWithSeveralTransforms) {
  const std::string text =
      std::string(kHeader) +
      "1700000000200000000,1,1700000000100000000,/base_link,tool0,0.1,0.2,0.3,0,0,0,1,"
      "2,1700000000100000000,map,odom,5,5,5,0,0,0,1\n"
      "1700000000300000000,2,1700000000250000000,base_link,tool0,0.4,0.5,0.6,0,0,1,0\n"
      "1700000000400000000,3,0,base_link,tool0,0.7,0.8,0.9,0,0,0,1\n";
  const std::string path = temp_file("tf.csv", text);
  EXPECT_TRUE(axxb::io::is_rostopic_csv(path));
  const PoseLog log = axxb::io::read_rostopic_tf_csv(path, "base_link", "tool0");
  ASSERT_EQ(log.poses.size(), 3u);
  ASSERT_TRUE(log.has_stamps);
  EXPECT_DOUBLE_EQ(log.stamps[0], 1700000000.1);
  EXPECT_DOUBLE_EQ(log.stamps[1], 1700000000.25);
  EXPECT_DOUBLE_EQ(log.stamps[2], 1700000000.4);  // stamp 0: %time
  EXPECT_NEAR(log.poses[1].translation().y(), 0.5, 1e-15);
  EXPECT_NEAR(log.poses[1].so3().angle(), M_PI, 1e-12);  // q = (0 0 1 0): pi about z
  EXPECT_EQ(log.lines[1], 3);
  // Another pair of the same file.
  EXPECT_EQ(axxb::io::read_rostopic_tf_csv(path, "map", "odom").poses.size(), 1u);
}

TEST(RostopicCsv, ErrorsNameTheLineOrTheFramesHeld) {
  const std::string path = temp_file(
      "tf_bad.csv", std::string(kHeader) + "1,1,1,base,tool0,0,0,0,0,0,0,1\n1,2,3,base\n");
  try {
    axxb::io::read_rostopic_tf_csv(path, "base", "tool0");
    FAIL() << "no error";
  } catch (const ParseError& e) {
    EXPECT_EQ(e.line(), 3);
    EXPECT_THAT(e.reason(), HasSubstr("11 per transform"));
  }
  const std::string ok =
      temp_file("tf_ok.csv", std::string(kHeader) + "1,1,1,base,tool0,0,0,0,0,0,0,1\n");
  try {
    axxb::io::read_rostopic_tf_csv(ok, "tool0", "base");
    FAIL() << "no error";
  } catch (const ParseError& e) {
    EXPECT_THAT(e.reason(), HasSubstr("no transform tool0:base (the file holds base:tool0)"));
  }
  const std::string bad_quat =
      temp_file("tf_q.csv", std::string(kHeader) +
                                "1,1,1,base,tool0,0,0,0,0,0,0,1\n2,1,2,base,tool0,0,0,0,0,0,0,0\n");
  try {
    axxb::io::read_rostopic_tf_csv(bad_quat, "base", "tool0");
    FAIL() << "no error";
  } catch (const ParseError& e) {
    EXPECT_EQ(e.line(), 3);  // the CSV line, not the row of the TUM text
  }
  EXPECT_THROW(axxb::io::read_rostopic_tf_csv(temp_file("tf_h.csv", "t,x,y\n1,2,3\n"), "a", "b"),
               ParseError);
  EXPECT_THROW(axxb::io::parse_frame_pair("base"), axxb::InvalidArgument);
  EXPECT_THROW(axxb::io::parse_frame_pair("base:"), axxb::InvalidArgument);
  EXPECT_EQ(axxb::io::parse_frame_pair("base:tool0").second, "tool0");
}

}  // namespace
