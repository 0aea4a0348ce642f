// Tests of the pose-log reader and writer (axxb/io/pose_io.h): every format, every separator,
// headers, comments, CRLF, every rejected input with its exact line number, stamp repairs and
// normalization warnings, and a round-trip property.
#include "axxb/io/pose_io.h"

#include <fcntl.h>
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <rapidcheck/gtest.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <charconv>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <fstream>
#include <random>
#include <string>
#include <vector>

#include "axxb/io/file.h"

namespace axxb::io {
namespace {

using ::testing::HasSubstr;
using namespace std::string_literals;

// Shortest round-trip text of a double.
std::string full_text(double x) {
  char buf[40];
  return std::string(buf, std::to_chars(buf, buf + sizeof buf, x).ptr);
}

// Rounding of the 17-digit text and of quaternion <-> matrix conversions: a few ulps.
constexpr double kRoundTrip = 1e-14;

lie::Se3d random_pose(std::mt19937_64& rng) {
  std::normal_distribution<double> g(0, 1);
  Vector6d xi;
  for (int k = 0; k < 6; ++k) xi(k) = 1.2 * g(rng);
  return lie::Se3d::exp(xi);
}

std::string error_of(const std::string& text, const ReadOptions& opt = {}) {
  try {
    parse_pose_text(text, "f.txt", opt);
  } catch (const ParseError& e) {
    return e.what();
  }
  return "no error";
}

int error_line(const std::string& text, const ReadOptions& opt = {}) {
  try {
    parse_pose_text(text, "f.txt", opt);
  } catch (const ParseError& e) {
    return e.line();
  }
  return -1;
}

double pose_distance(const lie::Se3d& a, const lie::Se3d& b) {
  return (a.matrix() - b.matrix()).cwiseAbs().maxCoeff();
}

const char* kTum3 =
    "0.0 1 2 3 0 0 0 1\n"
    "0.1 1 2 3.5 0 0 0.7071067811865476 0.7071067811865476\n"
    "0.2 -1 2e-3 +3 1 0 0 0\n";

TEST(PoseIo, ReadsTumEightColumns) {
  const PoseLog log = parse_pose_text(kTum3, "f.txt");
  ASSERT_EQ(log.poses.size(), 3u);
  EXPECT_EQ(log.format, PoseFormat::kTum8);
  EXPECT_TRUE(log.has_stamps);
  EXPECT_EQ(log.stamps, (std::vector<double>{0.0, 0.1, 0.2}));
  EXPECT_EQ(log.lines, (std::vector<int>{1, 2, 3}));
  EXPECT_EQ(log.poses[0].translation(), Eigen::Vector3d(1, 2, 3));
  EXPECT_EQ(log.poses[2].translation(), Eigen::Vector3d(-1, 2e-3, 3));  // '+' sign accepted
  // 90 degrees about z, and 180 degrees about x.
  EXPECT_LT((log.poses[1].rotation() -
             Eigen::Matrix3d(Eigen::AngleAxisd(kPi / 2, Eigen::Vector3d::UnitZ())))
                .norm(),
            kRoundTrip);
  EXPECT_LT(
      (log.poses[2].rotation() - Eigen::Vector3d(1, -1, -1).asDiagonal().toDenseMatrix()).norm(),
      kRoundTrip);
  EXPECT_TRUE(log.warnings.empty());
}

TEST(PoseIo, ReadsSevenColumnsWithoutStamps) {
  const PoseLog log = parse_pose_text("1 2 3 0 0 0 1\n4 5 6 0 0 1 0\n", "f.txt");
  ASSERT_EQ(log.poses.size(), 2u);
  EXPECT_EQ(log.format, PoseFormat::kXyzQuat7);
  EXPECT_FALSE(log.has_stamps);
  EXPECT_TRUE(log.stamps.empty());
  EXPECT_EQ(log.poses[1].translation(), Eigen::Vector3d(4, 5, 6));
}

TEST(PoseIo, ReadsKittiTwelveAndMatrixSixteen) {
  const std::string kitti = "0 -1 0 1  1 0 0 2  0 0 1 3\n1 0 0 0 0 1 0 0 0 0 1 0\n";
  const PoseLog k = parse_pose_text(kitti, "k.txt");
  EXPECT_EQ(k.format, PoseFormat::kKitti12);
  ASSERT_EQ(k.poses.size(), 2u);
  Eigen::Matrix4d M;
  M << 0, -1, 0, 1, 1, 0, 0, 2, 0, 0, 1, 3, 0, 0, 0, 1;
  EXPECT_EQ(k.poses[0].matrix(), M);
  const std::string mat = "0 -1 0 1 1 0 0 2 0 0 1 3 0 0 0 1\n";
  const PoseLog m = parse_pose_text(mat, "m.txt");
  EXPECT_EQ(m.format, PoseFormat::kMatrix16);
  EXPECT_EQ(m.poses[0].matrix(), M);
}

TEST(PoseIo, SeparatorsSpacesTabsCommas) {
  const std::string text =
      "0.5,1,2,3,0,0,0,1\n"
      "0.6, 1, 2, 3, 0, 0, 0, 1\n"
      "0.7\t1\t2\t3\t0\t0\t0\t1\n"
      "  0.8 ,\t1 ,2 , 3,0 ,0,0,1   \n";
  const PoseLog log = parse_pose_text(text, "f.csv");
  ASSERT_EQ(log.poses.size(), 4u);
  EXPECT_EQ(log.stamps, (std::vector<double>{0.5, 0.6, 0.7, 0.8}));
  for (const lie::Se3d& H : log.poses) EXPECT_EQ(H.translation(), Eigen::Vector3d(1, 2, 3));
}

TEST(PoseIo, HeaderCommentsBlankLinesAndCrlf) {
  const std::string text =
      "# a comment\r\n"
      "\r\n"
      "t,x,y,z,qx,qy,qz,qw\r\n"
      "   # indented comment\r\n"
      "1,0,0,0,0,0,0,1\r\n"
      "\t\r\n"
      "2,0,0,1,0,0,0,1\r\n"
      "3,0,0,2,0,0,0,1";  // no final line end
  const PoseLog log = parse_pose_text(text, "f.csv");
  ASSERT_EQ(log.poses.size(), 3u);
  EXPECT_EQ(log.lines, (std::vector<int>{5, 7, 8}));
  EXPECT_EQ(log.poses[2].translation(), Eigen::Vector3d(0, 0, 2));
  EXPECT_TRUE(log.warnings.empty());
}

TEST(PoseIo, OnlyOneHeaderLine) {
  const std::string text = "t x y z qx qy qz qw\ntimestamp again\n1 0 0 0 0 0 0 1\n";
  EXPECT_EQ(error_of(text),
            "f.txt:2: 'timestamp' in column 1 is not a number (only one header line is "
            "allowed; line 1 was one)");
  // A non-numeric line after the data starts is garbage, not a header.
  EXPECT_EQ(error_of("1 0 0 0 0 0 0 1\nx y\n"), "f.txt:2: 'x' in column 1 is not a number");
}

TEST(PoseIo, GarbageTokenNamesLineAndColumn) {
  const std::string text = "# c\n1 0 0 0 0 0 0 1\n2 0 0 0 0 0 abc 1\n";
  EXPECT_EQ(error_of(text), "f.txt:3: 'abc' in column 7 is not a number");
  EXPECT_EQ(error_of("1 0 0 0 0 0 0 1\n2 0 0 0x1 0 0 0 1\n"),
            "f.txt:2: '0x1' in column 4 is not a number");
  EXPECT_EQ(error_of("1 0 0 0 0 0 0 1\n2 0 0 1.5.2 0 0 0 1\n"),
            "f.txt:2: '1.5.2' in column 4 is not a number");
}

TEST(PoseIo, NanAndInfRejected) {
  EXPECT_EQ(error_of("1 0 0 0 0 0 0 1\n2 nan 0 0 0 0 0 1\n"),
            "f.txt:2: column 2 is 'nan': NaN and infinite values are not allowed");
  EXPECT_EQ(error_of("\n\n1 0 0 0 0 0 0 -inf\n"),
            "f.txt:3: column 8 is '-inf': NaN and infinite values are not allowed");
  EXPECT_EQ(error_line("1 0 0 0 0 0 0 1\n2 0 0 0 0 0 0 1\n3 1e999 0 0 0 0 0 1\n"), 3);
  EXPECT_THAT(error_of("3 1e999 0 0 0 0 0 1\n"), HasSubstr("out of the range of a double"));
}

// Found by tests/fuzz (fuzz_pose_auto): a rotation with a row (1, 1, 1)/sqrt(3) and a
// translation of 1.7e308 per axis is finite, but its inverse -R^T t overflowed to inf with
// --invert (and motions P_i^-1 P_j of such poses did too). Numbers above 1e150 are refused.
TEST(PoseIo, HugeNumbersRejectedBeforeTheyOverflow) {
  const std::string huge =
      "0.5773502691896258 -0.5773502691896258 -0.5773502691896258 1.7e+308 "
      "0.5773502691896258 0.7886751345948129 -0.21132486540518708 1.7e+308 "
      "0.5773502691896258 -0.21132486540518708 0.7886751345948129 1.7e+308\n";
  ReadOptions inv;
  inv.invert = true;
  EXPECT_EQ(error_of(huge, inv),
            "f.txt:1: '1.7e+308' in column 4 is too large (|x| > 1e150: poses made of it would "
            "overflow)");
  EXPECT_EQ(error_line("0 0 0 0 0 0 0 1\n-2e150 0 0 0 0 0 0 1\n"), 2);
  // 1e150 itself, and nanosecond stamps, are fine; the inverse stays finite.
  const PoseLog ok = parse_pose_text("1.7e18 1e150 -1e150 1e150 0.5 0.5 0.5 0.5\n", "f.txt", inv);
  EXPECT_TRUE(ok.poses[0].translation().allFinite());
  EXPECT_DOUBLE_EQ(ok.stamps[0], 1.7e9);  // a ns epoch stamp, now read as seconds
}

// Found by tests/fuzz (fuzz_format_name): a NUL in a format name cut the message short (what()
// is a C string), and control bytes went raw to the terminal. They are written as \xNN.
TEST(PoseIo, ControlBytesInMessagesAreEscaped) {
  try {
    parse_format_name(std::string("\x07\0k", 3));
    FAIL() << "no error";
  } catch (const InvalidArgument& e) {
    EXPECT_EQ(
        std::string(e.what()),
        "unknown pose format '\\x07\\x00k': use auto, tum (or csv), xyzquat, kitti or matrix");
  }
  EXPECT_EQ(error_of("1 0 0 0 0 0 0 1\n2 0 \x1b[2J 0 0 0 0 1\n"),
            "f.txt:2: '\\x1b[2J' in column 3 is not a number");
}

TEST(PoseIo, EmptyFieldsRejected) {
  EXPECT_EQ(error_of("1,,0,0,0,0,0,0,1\n"), "f.txt:1: empty field in column 2");
  EXPECT_EQ(error_of("1,0,0,0,0,0,0,1,\n"), "f.txt:1: empty field after the last comma");
  EXPECT_EQ(error_of(",1,0,0,0,0,0,0,1\n"), "f.txt:1: empty field in column 1");
}

TEST(PoseIo, QuaternionChecks) {
  EXPECT_EQ(error_of("1 0 0 0 0 0 0 1\n2 0 0 0 0 0 0 0\n"),
            "f.txt:2: zero quaternion (qx qy qz qw all 0)");
  EXPECT_THAT(error_of("1 0 0 0 0 0 0 1.1\n"), HasSubstr("f.txt:1: quaternion norm 1.1 is off 1"));
  EXPECT_EQ(error_line("1 0 0 0 0 0 0 1\n\n# x\n2 0 0 0 0 0 0 0.89\n"), 4);
  // Off by < 10 %: normalized, with one warning counting all of them.
  const PoseLog log =
      parse_pose_text("1 0 0 0 0 0 0 1.05\n2 0 0 0 0 0.6 0 0.8\n3 0 0 0 0 0 0 0.96\n", "f.txt");
  ASSERT_EQ(log.warnings.size(), 1u);
  EXPECT_THAT(log.warnings[0], HasSubstr("f.txt: 2 quaternion(s) off unit length by up to 0.05"));
  EXPECT_LT((log.poses[0].rotation() - Eigen::Matrix3d::Identity()).norm(), kRoundTrip);
  // Off by <= 1e-6: normalized silently (rounding in a file).
  EXPECT_TRUE(parse_pose_text("1 0 0 0 0 0 0 1.0000001\n", "f").warnings.empty());
}

TEST(PoseIo, MatrixChecks) {
  // Non-orthonormal (scaled), reflected, non-rigid bottom row.
  EXPECT_THAT(error_of("1 0 0 0 0 1 0 0 0 0 1 0\n2 0 0 0 0 1 0 0 0 0 1 0\n"),
              HasSubstr("f.txt:2: rotation matrix is not orthonormal"));
  EXPECT_THAT(error_of("1 0 0 0 0 1 0 0 0 0 -1 0\n"),
              HasSubstr("f.txt:1: rotation matrix has det"));
  EXPECT_EQ(error_of("1 0 0 0 0 1 0 0 0 0 1 0 0 0 0 1\n1 0 0 0 0 1 0 0 0 0 1 0 0.5 0 0 1\n"),
            "f.txt:2: not a rigid motion: bottom row (0.5 0 0 1) is not (0 0 0 1)");
  // Printed with 5 significant digits: accepted, projected onto SO(3), counted once.
  const double c = std::cos(0.3), s = std::sin(0.3);
  char line[256];
  std::snprintf(line, sizeof line, "%.4e %.4e 0 1 %.4e %.4e 0 2 0 0 1 3\n", c, -s, s, c);
  const PoseLog log = parse_pose_text(std::string(line) + line, "k.txt");
  ASSERT_EQ(log.poses.size(), 2u);
  const Eigen::Matrix3d R = log.poses[0].rotation();
  EXPECT_LT((R.transpose() * R - Eigen::Matrix3d::Identity()).norm(), 1e-15);
  EXPECT_NEAR(R(0, 0), c, 1e-4);
  ASSERT_EQ(log.warnings.size(), 1u);
  EXPECT_THAT(log.warnings[0], HasSubstr("k.txt: 2 rotation matri"));
}

TEST(PoseIo, ColumnCounts) {
  EXPECT_THAT(error_of("# x\n1 2 3 4 5\n"), HasSubstr("f.txt:2: 5 columns; expected 7"));
  EXPECT_EQ(error_of("1 0 0 0 0 0 0 1\n\n2 0 0 0 0 0 0 1\n0 0 0 0 0 0 1\n"),
            "f.txt:4: 7 columns, but the first data row (line 1) has 8: mixed column counts");
  EXPECT_THAT(error_of(std::string(17 * 2, ' ') + "1 2 3 4 5 6 7 8 9 10 11 12 13 14 15 16 17\n"),
              HasSubstr("f.txt:1: 17 columns"));
  ReadOptions forced;
  forced.format = PoseFormat::kXyzQuat7;
  EXPECT_EQ(error_of("1 0 0 0 0 0 0 1\n", forced), "f.txt:1: 8 columns, but format xyzquat has 7");
  const PoseLog log = parse_pose_text("1 0 0 0 0 0 1\n", "f.txt", forced);
  EXPECT_EQ(log.format, PoseFormat::kXyzQuat7);
}

TEST(PoseIo, NoPoses) {
  EXPECT_EQ(error_of(""), "f.txt: no poses (empty file)");
  EXPECT_EQ(error_of("\n \n\r\n"), "f.txt: no poses (only blank lines)");
  EXPECT_EQ(error_of("# a\n# b\n"), "f.txt: no poses (only comments)");
  EXPECT_EQ(error_of("# a\nt x y z qx qy qz qw\n"),
            "f.txt: no poses (only a header line at line 2)");
  EXPECT_EQ(error_line(""), 0);
  EXPECT_THAT(error_of("1 0 0 0 0 0 0 1\n",
                       [] {
                         ReadOptions o;
                         o.min_poses = 3;
                         return o;
                       }()),
              "f.txt: too few poses: 1, at least 3 needed");
}

TEST(PoseIo, BinaryDataRejected) {
  EXPECT_EQ(error_of(std::string("1 0 0 0 0 0 0 1\n\x01\x02\0\x03\n", 21)),
            "f.txt:2: binary data (a NUL byte): not a text pose file");
}

TEST(PoseIo, UnsortedAndDuplicateStampsRepaired) {
  const std::string text =
      "3 0 0 3 0 0 0 1\n"
      "1 0 0 1 0 0 0 1\n"
      "2 0 0 2 0 0 0 1\n"
      "2 0 0 9 0 0 0 1\n"  // duplicate of 2 (dropped, the first is kept)
      "4 0 0 4 0 0 0 1\n"
      "4 0 0 8 0 0 0 1\n"  // duplicate of 4
      "0.5 0 0 0.5 0 0 0 1\n";
  const PoseLog log = parse_pose_text(text, "f.tum");
  EXPECT_EQ(log.stamps, (std::vector<double>{0.5, 1, 2, 3, 4}));
  ASSERT_EQ(log.poses.size(), 5u);
  for (size_t i = 0; i < 5; ++i) EXPECT_EQ(log.poses[i].translation().z(), log.stamps[i]);
  EXPECT_EQ(log.lines, (std::vector<int>{7, 2, 3, 1, 5}));
  ASSERT_EQ(log.warnings.size(), 2u);
  EXPECT_THAT(log.warnings[0], HasSubstr("f.tum: 2 row(s) had a stamp earlier"));
  EXPECT_THAT(log.warnings[1], HasSubstr("f.tum: 2 row(s) repeated an earlier row's stamp"));

  ReadOptions strict;
  strict.repair_stamps = false;
  EXPECT_THAT(error_of(text, strict), HasSubstr("f.txt:2: stamp 1 is earlier than the previous "
                                                "row's 3 (line 1)"));
  EXPECT_EQ(error_of("1 0 0 0 0 0 0 1\n1 0 0 0 0 0 0 1\n", strict),
            "f.txt:2: stamp 1 repeats the stamp of line 1");
  // Near-equal stamps are distinct samples, not duplicates.
  EXPECT_EQ(
      parse_pose_text("1 0 0 0 0 0 0 1\n1.0000000000000002 0 0 0 0 0 0 1\n", "f").poses.size(), 2u);
}

TEST(PoseIo, InvertOption) {
  ReadOptions opt;
  opt.invert = true;
  const PoseLog log = parse_pose_text(kTum3, "f.txt", opt);
  const PoseLog plain = parse_pose_text(kTum3, "f.txt");
  for (size_t i = 0; i < log.poses.size(); ++i) {
    EXPECT_LT(pose_distance(log.poses[i] * plain.poses[i], lie::Se3d()), kRoundTrip);
  }
}

TEST(PoseIo, FormatNames) {
  EXPECT_EQ(parse_format_name("TUM"), PoseFormat::kTum8);
  EXPECT_EQ(parse_format_name("csv"), PoseFormat::kTum8);
  EXPECT_EQ(parse_format_name("kitti"), PoseFormat::kKitti12);
  EXPECT_EQ(parse_format_name("matrix"), PoseFormat::kMatrix16);
  EXPECT_EQ(parse_format_name("xyzquat"), PoseFormat::kXyzQuat7);
  EXPECT_EQ(parse_format_name("auto"), PoseFormat::kAuto);
  EXPECT_THROW(parse_format_name("yaml"), InvalidArgument);
  for (PoseFormat f : {PoseFormat::kTum8, PoseFormat::kKitti12, PoseFormat::kMatrix16,
                       PoseFormat::kXyzQuat7, PoseFormat::kAuto}) {
    EXPECT_EQ(parse_format_name(format_name(f)), f);
  }
}

TEST(PoseIo, ParseErrorIsInvalidArgumentWithFields) {
  try {
    parse_pose_text("1 0 0 0 0 0 0 1\n1 2\n", "dir/f.txt");
    FAIL();
  } catch (const InvalidArgument& e) {
    const auto* pe = dynamic_cast<const ParseError*>(&e);
    ASSERT_NE(pe, nullptr);
    EXPECT_EQ(pe->file(), "dir/f.txt");
    EXPECT_EQ(pe->line(), 2);
    EXPECT_EQ(pe->reason(),
              "2 columns, but the first data row (line 1) has 8: mixed column counts");
  }
}

TEST(PoseIo, WriterRoundTripsEveryFormat) {
  std::mt19937_64 rng(11);
  std::vector<lie::Se3d> poses;
  std::vector<double> stamps;
  for (int i = 0; i < 50; ++i) {
    poses.push_back(random_pose(rng));
    stamps.push_back(1487321563.1803279 + 0.0333 * i);
  }
  for (PoseFormat f :
       {PoseFormat::kTum8, PoseFormat::kXyzQuat7, PoseFormat::kKitti12, PoseFormat::kMatrix16}) {
    const std::string text = format_pose_text(poses, stamps, f, {"written by the test"});
    const PoseLog log = parse_pose_text(text, "rt");
    EXPECT_EQ(log.format, f);
    ASSERT_EQ(log.poses.size(), poses.size());
    if (f == PoseFormat::kTum8) {
      EXPECT_EQ(log.stamps, stamps);  // exact: shortest round trip
    }
    for (size_t i = 0; i < poses.size(); ++i) {
      EXPECT_LT(pose_distance(log.poses[i], poses[i]), kRoundTrip) << format_name(f) << " " << i;
      if (f == PoseFormat::kKitti12 || f == PoseFormat::kMatrix16) {
        EXPECT_EQ(log.poses[i].translation(), poses[i].translation());
      }
    }
    EXPECT_TRUE(log.warnings.empty());
  }
  EXPECT_THROW(format_pose_text(poses, {}, PoseFormat::kTum8), InvalidArgument);
}

TEST(PoseIo, ReadsFilesAndReportsMissingOnes) {
  const std::string dir = ::testing::TempDir();
  const std::string path = dir + "/axxb_io_poses.tum";
  write_tum_file(path, {0.0, 1.0}, {lie::Se3d(), lie::Se3d()});
  const PoseLog log = read_pose_file(path);
  EXPECT_EQ(log.poses.size(), 2u);
  try {
    read_pose_file(dir + "/does_not_exist.tum");
    FAIL();
  } catch (const ParseError& e) {
    EXPECT_EQ(std::string(e.what()),
              dir + "/does_not_exist.tum: cannot open: No such file or directory");
    EXPECT_EQ(e.line(), 0);
  }
  EXPECT_THAT(
      [&] {
        try {
          read_pose_file(dir);
        } catch (const ParseError& e) {
          return std::string(e.what());
        }
        return std::string();
      }(),
      HasSubstr("is a directory"));
  std::remove(path.c_str());
}

// The bundled real logs (ETH robot arm): raw CSV with ", " separators, and the TUM copies.
TEST(PoseIo, ReadsTheEthRobotArmLogs) {
  const std::string dir = std::string(AXXB_SOURCE_DIR) + "/data/robot_arm_real/";
  std::ifstream probe(dir + "hand_raw.csv");
  if (!probe) GTEST_SKIP() << "data/robot_arm_real not present";
  const PoseLog hand_raw = read_pose_file(dir + "hand_raw.csv");
  const PoseLog hand = read_pose_file(dir + "hand.tum");
  const PoseLog eye = read_pose_file(dir + "eye.tum");
  EXPECT_EQ(hand_raw.poses.size(), 2817u);
  EXPECT_EQ(hand.poses.size(), 2817u);
  EXPECT_EQ(eye.poses.size(), 1703u);
  EXPECT_EQ(hand_raw.stamps, hand.stamps);
  EXPECT_EQ(hand.lines.front(), 5);  // 4 comment lines first
  EXPECT_TRUE(hand.warnings.empty());
  EXPECT_DOUBLE_EQ(eye.stamps.front(), 1487321563.1803279);
}

TEST(PoseIo, LargeLogParses) {
  std::mt19937_64 rng(5);
  std::vector<lie::Se3d> poses;
  std::vector<double> stamps;
  for (int i = 0; i < 100000; ++i) {
    poses.push_back(random_pose(rng));
    stamps.push_back(0.01 * i);
  }
  const PoseLog log = parse_pose_text(format_pose_text(poses, stamps, PoseFormat::kTum8), "big");
  ASSERT_EQ(log.poses.size(), poses.size());
  EXPECT_LT(pose_distance(log.poses.back(), poses.back()), kRoundTrip);
}

// ---- Reading robustly: BOM, CR-only line ends, cut tokens, streaming, FIFOs, time units ----

// A UTF-8 byte-order mark is not part of the first line, in every format.
TEST(PoseIo, ByteOrderMarkIsSkippedInEveryFormat) {
  const lie::Se3d H = lie::Se3d::exp((Vector6d() << 0.1, -0.2, 0.3, 1, 2, 3).finished());
  const std::string bom = "\xEF\xBB\xBF";
  const std::vector<std::pair<std::string, std::string>> texts = {
      {"tum", format_pose_text({H, H}, {0, 1}, PoseFormat::kTum8)},
      {"csv", "0," + format_pose_line(H, PoseFormat::kXyzQuat7) + "\n1,0,0,0,0,0,0,1\n"},
      {"xyzquat", format_pose_text({H, H}, {}, PoseFormat::kXyzQuat7)},
      {"kitti", format_pose_text({H, H}, {}, PoseFormat::kKitti12)},
      {"matrix", format_pose_text({H, H}, {}, PoseFormat::kMatrix16)}};
  for (const auto& [name, text] : texts) {
    const PoseLog log = parse_pose_text(bom + text, "f.txt");
    ASSERT_EQ(log.poses.size(), 2u) << name;
    EXPECT_EQ(log.lines.front(), 1) << name;
    EXPECT_LT(pose_distance(log.poses.front(), H), kRoundTrip) << name;
  }
  // Through a file too, and a BOM alone is an empty file.
  const std::string path = ::testing::TempDir() + "/axxb_io_bom.tum";
  write_file_atomic(path, bom + texts[0].second);
  EXPECT_EQ(read_pose_file(path).poses.size(), 2u);
  EXPECT_EQ(error_of(bom), "f.txt: no poses (empty file)");
  std::remove(path.c_str());
}

TEST(PoseIo, LoneCarriageReturnsEndLines) {
  const PoseLog log = parse_pose_text("# mac\r0 0 0 0 0 0 0 1\r1 1 0 0 0 0 0 1\r", "f.txt");
  ASSERT_EQ(log.poses.size(), 2u);
  EXPECT_EQ(log.lines, (std::vector<int>{2, 3}));
  // Mixed ends: CR, CRLF, LF, each one line end; line numbers count them all.
  EXPECT_EQ(error_line("0 0 0 0 0 0 0 1\r1 0 0 0 0 0 0 1\r\n2 0 0 0 0 0 0 1\nx 1\r"), 4);
  EXPECT_EQ(parse_pose_text("0 0 0 0 0 0 0 1\r\r\n1 0 0 0 0 0 0 1", "f").lines,
            (std::vector<int>{1, 3}));
}

// A garbage token is quoted by its first 40 bytes and its length, not echoed whole.
TEST(PoseIo, LongTokensAreCutInMessages) {
  const std::string junk(1000000, 'z');
  const std::string e = error_of("0 0 0 0 0 0 0 1\n1 0 " + junk + " 0 0 0 0 1\n");
  EXPECT_EQ(
      e, "f.txt:2: '" + std::string(40, 'z') + "...' (1000000 bytes) in column 3 is not a number");
  const std::string h = error_of(junk + "\n" + junk + "\n");
  EXPECT_LT(h.size(), 200u);
  EXPECT_THAT(h, HasSubstr("(1000000 bytes) in column 1 is not a number"));
  // A UTF-8 sequence across the cut is not split.
  const std::string utf8 = std::string(39, 'a') + "\xC3\xA9" + std::string(10, 'b');
  EXPECT_THAT(error_of("0 " + utf8 + "\n"),
              HasSubstr("'" + std::string(39, 'a') + "...' (51 bytes)"));
  EXPECT_THROW(parse_format_name(junk), InvalidArgument);
  try {
    parse_format_name(junk);
  } catch (const InvalidArgument& x) {
    EXPECT_LT(std::string(x.what()).size(), 200u);
  }
}

TEST(PoseIo, OverlongLinesAndNulBytesAreRefusedAsTheyArrive) {
  EXPECT_EQ(error_of(std::string(5 << 20, ' ')),
            "f.txt:1: line longer than 4194304 bytes: not a pose file");
  EXPECT_EQ(error_of("# comment \0\n0 0 0 0 0 0 0 1\n"s),
            "f.txt:1: binary data (a NUL byte): not a text pose file");
  // /dev/zero never ends and has no line end: refused at its first bytes, in bounded memory.
  EXPECT_EQ(
      [] {
        try {
          read_pose_file("/dev/zero");
        } catch (const ParseError& e) {
          return std::string(e.what());
        }
        return std::string("no error");
      }(),
      "/dev/zero:1: binary data (a NUL byte): not a text pose file");
  try {
    read_pose_file("/dev/urandom");
    ADD_FAILURE() << "no error";
  } catch (const ParseError& e) {
    EXPECT_GE(e.line(), 1);
  }
}

// An endless stream of valid-looking lines stops at its first bad line: `yes` writes "y" lines,
// the first is taken as the header, the second is refused.
TEST(PoseIo, EndlessStreamStopsAtTheFirstBadLine) {
  int fds[2];
  ASSERT_EQ(::pipe(fds), 0);
  const pid_t child = ::fork();
  ASSERT_GE(child, 0);
  if (child == 0) {
    ::close(fds[0]);
    const std::string ys = [] {
      std::string s;
      for (int i = 0; i < 4096; ++i) s += "y\n";
      return s;
    }();
    while (::write(fds[1], ys.data(), ys.size()) > 0) {
    }
    _exit(0);  // EPIPE once the reader is gone
  }
  ::close(fds[1]);
  try {
    InputFile in(fds[0], "<yes>");
    read_pose_input(in);
    ADD_FAILURE() << "no error";
  } catch (const ParseError& e) {
    EXPECT_EQ(std::string(e.what()),
              "<yes>:2: 'y' in column 1 is not a number (only one header line is allowed; line 1 "
              "was one)");
  }
  ::close(fds[0]);
  ::kill(child, SIGKILL);
  ::waitpid(child, nullptr, 0);
}

// A named FIFO is opened once and read from that descriptor: a second open() would block
// until another writer came (forever, after the only writer wrote its data and closed).
TEST(PoseIo, ReadsANamedFifoOnce) {
  const std::string fifo = ::testing::TempDir() + "/axxb_io_fifo_" + std::to_string(::getpid());
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  const pid_t child = ::fork();
  ASSERT_GE(child, 0);
  if (child == 0) {
    ::alarm(10);  // a reader blocked in a second open() dies by SIGALRM instead of hanging
    _exit(read_pose_file(fifo).poses.size() == 2 ? 0 : 1);
  }
  const int fd = ::open(fifo.c_str(), O_WRONLY);  // waits for the child's (first) open
  ASSERT_GE(fd, 0);
  const std::string text = "0 0 0 0 0 0 0 1\n1 0 0 0 0 0 0 1\n";
  ASSERT_EQ(::write(fd, text.data(), text.size()), static_cast<ssize_t>(text.size()));
  ::close(fd);
  int status = 0;
  ASSERT_EQ(::waitpid(child, &status, 0), child);
  std::remove(fifo.c_str());
  ASSERT_TRUE(WIFEXITED(status)) << "the reader was killed by signal " << WTERMSIG(status);
  EXPECT_EQ(WEXITSTATUS(status), 0);
}

// A file truncated after it was opened ends early: no SIGBUS (as a memory map raises when the
// parser touches the vanished pages), just a refusal of what is left.
TEST(PoseIo, SurvivesTruncationWhileReading) {
  const std::string path = ::testing::TempDir() + "/axxb_io_shrinks.tum";
  std::string text;
  for (int i = 0; i < 200000; ++i) text += std::to_string(i) + " 0 0 0 0 0 0 1\n";
  write_file_atomic(path, text);
  EXPECT_EXIT(
      {
        test_seams::set_after_open([](int, const std::string& p) {
          if (::truncate(p.c_str(), 0) != 0) _exit(3);
        });
        try {
          read_pose_file(path);
        } catch (const ParseError& e) {
          _exit(std::string(e.what()) == path + ": no poses (empty file)" ? 0 : 1);
        }
        _exit(2);
      },
      ::testing::ExitedWithCode(0), "");
  std::remove(path.c_str());
}

std::string stamped(const std::vector<double>& stamps) {
  std::string text;
  for (const double t : stamps) text += full_text(t) + " 0 0 0 0 0 0 1\n";
  return text;
}

std::vector<double> uniform_stamps(double start, double step, int n) {
  std::vector<double> t;
  for (int i = 0; i < n; ++i) t.push_back(start + step * i);
  return t;
}

TEST(PoseIo, TimeUnitsAreDetectedAndConverted) {
  struct Case {
    const char* what;
    double start, step;
    TimeUnit unit;
  };
  for (const Case& c : {Case{"ROS ns epoch, 30 Hz", 1.7e18, 3.3e7, TimeUnit::kNanoseconds},
                        Case{"us epoch, 100 Hz", 1.7e15, 1e4, TimeUnit::kMicroseconds},
                        Case{"ms epoch, 100 Hz", 1.7e12, 10, TimeUnit::kMilliseconds},
                        Case{"ns from boot, 100 Hz", 0, 1e7, TimeUnit::kNanoseconds},
                        Case{"ns from boot, 1 kHz", 5e13, 1e6, TimeUnit::kNanoseconds},
                        Case{"ms epoch, 1 Hz", 1.7e12, 1e3, TimeUnit::kMilliseconds},
                        Case{"s epoch, 100 Hz", 1.7e9, 0.01, TimeUnit::kSeconds},
                        Case{"s relative, one pose a minute", 0, 60, TimeUnit::kSeconds}}) {
    const std::vector<double> raw = uniform_stamps(c.start, c.step, 50);
    const PoseLog log = parse_pose_text(stamped(raw), "f.txt");
    EXPECT_EQ(log.time_unit, c.unit) << c.what;
    const double k = c.unit == TimeUnit::kNanoseconds    ? 1e9
                     : c.unit == TimeUnit::kMicroseconds ? 1e6
                     : c.unit == TimeUnit::kMilliseconds ? 1e3
                                                         : 1;
    ASSERT_EQ(log.stamps.size(), raw.size()) << c.what;
    for (size_t i = 0; i < raw.size(); ++i) EXPECT_EQ(log.stamps[i], raw[i] / k) << c.what;
    if (c.unit == TimeUnit::kSeconds) {
      EXPECT_TRUE(log.warnings.empty()) << c.what;
    } else {
      ASSERT_EQ(log.warnings.size(), 1u) << c.what;
      EXPECT_THAT(log.warnings[0],
                  HasSubstr(std::string("stamps read as ") +
                            (c.unit == TimeUnit::kNanoseconds    ? "nanoseconds"
                             : c.unit == TimeUnit::kMicroseconds ? "microseconds"
                                                                 : "milliseconds")));
      EXPECT_THAT(log.warnings[0], HasSubstr("--time-unit"));
    }
  }
  // Epoch seconds keep sub-microsecond resolution after conversion.
  const PoseLog ns = parse_pose_text(stamped({1.7e18, 1.7e18 + 1e3, 1.7e18 + 2e3}), "f");
  EXPECT_NEAR(ns.stamps[1] - ns.stamps[0], 1e-6, 3e-7);
}

TEST(PoseIo, TimeUnitsGivenOrAmbiguous) {
  ReadOptions ms;
  ms.time_unit = TimeUnit::kMilliseconds;
  const PoseLog log = parse_pose_text(stamped({0, 10, 20}), "f.txt", ms);  // seconds by auto
  EXPECT_EQ(log.stamps, (std::vector<double>{0, 0.01, 0.02}));
  EXPECT_TRUE(log.warnings.empty());
  ReadOptions s;
  s.time_unit = TimeUnit::kSeconds;
  EXPECT_EQ(parse_pose_text(stamped({0, 1e7, 2e7}), "f", s).stamps[2], 2e7);  // as given
  // One pose every 10 s in ns (or every 1e4 s in us, ...): no unit is plausible; refused.
  const std::string none = error_of(stamped(uniform_stamps(0, 1e10, 10)));
  EXPECT_EQ(none,
            "f.txt: cannot tell the time unit of the stamps (largest |stamp| 9e+10, median step "
            "1e+10): implausible as seconds, and in ms, us or ns neither epoch stamps (1999..2099) "
            "nor a median step of 0.5 ms..0.5 s; give it with --time-unit s|ms|us|ns");
  EXPECT_EQ(parse_time_unit_name("ns"), TimeUnit::kNanoseconds);
  EXPECT_STREQ(time_unit_name(TimeUnit::kMicroseconds), "us");
  EXPECT_THROW(parse_time_unit_name("hours"), InvalidArgument);
}

// Any pose, in any format, any separator style, with or without CRLF, reads back as written.
RC_GTEST_PROP(PoseIoProperty, RoundTripAnyFormatAndSeparator, ()) {
  const int fmt = *rc::gen::inRange(0, 4);
  const int sep = *rc::gen::inRange(0, 4);
  const bool crlf = *rc::gen::arbitrary<bool>();
  const auto seed = *rc::gen::arbitrary<uint32_t>();
  std::mt19937_64 rng(seed);
  const PoseFormat f = std::vector<PoseFormat>{PoseFormat::kTum8, PoseFormat::kXyzQuat7,
                                               PoseFormat::kKitti12, PoseFormat::kMatrix16}[fmt];
  const int n = 1 + static_cast<int>(rng() % 5);
  std::vector<lie::Se3d> poses;
  std::vector<double> stamps;
  for (int i = 0; i < n; ++i) {
    poses.push_back(random_pose(rng));
    stamps.push_back(static_cast<double>(i) + 0.25);
  }
  std::string text = format_pose_text(poses, stamps, f);
  const std::string seps[] = {" ", "\t", ",", ", "};
  std::string out;
  for (char c : text) {
    if (c == ' ') {
      out += seps[sep];
    } else if (c == '\n') {
      out += crlf ? "\r\n" : "\n";
    } else {
      out += c;
    }
  }
  const PoseLog log = parse_pose_text(out, "p");
  RC_ASSERT(log.poses.size() == poses.size());
  for (int i = 0; i < n; ++i) RC_ASSERT(pose_distance(log.poses[i], poses[i]) < kRoundTrip);
}

}  // namespace
}  // namespace axxb::io

namespace axxb::io {
namespace {

// Fuzz-like: random edits of a valid file never crash or hang the reader and never give an
// invalid pose: it either returns valid poses (rotations orthonormal, finite values, stamps
// strictly increasing) or throws ParseError, nothing else.
RC_GTEST_PROP(PoseIoProperty, MutatedFilesGiveValidPosesOrParseError, ()) {
  const auto seed = *rc::gen::arbitrary<uint32_t>();
  std::mt19937_64 rng(seed);
  const PoseFormat f =
      std::vector<PoseFormat>{PoseFormat::kTum8, PoseFormat::kXyzQuat7, PoseFormat::kKitti12,
                              PoseFormat::kMatrix16}[rng() % 4];
  std::vector<lie::Se3d> poses;
  std::vector<double> stamps;
  for (int i = 0; i < 4; ++i) {
    poses.push_back(random_pose(rng));
    stamps.push_back(0.5 * i);
  }
  std::string text = format_pose_text(poses, stamps, f, {"c"});
  const std::string alphabet = "0123456789.eE+-, \t\r\n#naifxNAIF";
  const int edits = 1 + static_cast<int>(rng() % 6);
  for (int k = 0; k < edits && !text.empty(); ++k) {
    const size_t at = rng() % text.size();
    const char c = rng() % 50 == 0 ? '\0' : alphabet[rng() % alphabet.size()];
    switch (rng() % 3) {
      case 0:
        text[at] = c;
        break;
      case 1:
        text.insert(text.begin() + static_cast<std::ptrdiff_t>(at), c);
        break;
      default:
        text.erase(at, 1 + rng() % 8);
        break;
    }
  }
  RC_LOG() << text;
  PoseLog log;
  try {
    log = parse_pose_text(text, "m");
  } catch (const ParseError&) {
    return;  // a clean refusal
  }
  RC_ASSERT(!log.poses.empty());
  for (const lie::Se3d& H : log.poses) {
    RC_ASSERT(H.matrix().allFinite());
    const Eigen::Matrix3d& R = H.rotation();
    RC_ASSERT((R.transpose() * R - Eigen::Matrix3d::Identity()).norm() < 1e-12);
    RC_ASSERT(R.determinant() > 0);
  }
  for (size_t i = 1; i < log.stamps.size(); ++i) RC_ASSERT(log.stamps[i] > log.stamps[i - 1]);
}

}  // namespace
}  // namespace axxb::io
