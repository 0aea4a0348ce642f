// Tests of the ROS 1 bag reader (axxb/io/rosbag.h) on the small bags of tests/io/data/, written
// by python3-rosbag (make_bags.py there says what they hold), uncompressed, bz2 and lz4: the
// poses and stamps it reads, and its refusals of damaged copies (truncated, a bad version line,
// length fields past the end of the file or chunk, a bad index position, unknown compression,
// corrupt compressed data, a wrong md5sum, a bad stamp), and that no single damaged byte makes it
// do anything but read or throw ParseError. On chain.bag: tf chains with several moving edges,
// composed at one edge's stamps with the others interpolated, never extrapolated nor across a
// gap.
#include "axxb/io/rosbag.h"

#include <fcntl.h>
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include <Eigen/Geometry>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

#include "axxb/io/file.h"

namespace {

using axxb::io::ParseError;
using axxb::io::PoseLog;
using ::testing::HasSubstr;

constexpr int kCount = 12;                  // poses per source in the bags (make_bags.py)
constexpr std::size_t kFirstChunk = 4117;   // byte of the first chunk record (13 + 4104)
constexpr std::size_t kMagicBytes = 13;     // "#ROSBAG V2.0\n"
constexpr std::size_t kPaddingStart = 200;  // past the bag header record\'s fields

std::string data_path(const std::string& name) {
  return std::string(AXXB_SOURCE_DIR) + "/tests/io/data/" + name;
}

std::string bag_bytes(const std::string& name) { return axxb::io::read_file(data_path(name)); }

// The ParseError message of reading `source` from `bytes` (in memory, named damaged.bag), or ""
// when the read succeeds.
std::string error_of(const std::string& bytes, const std::string& source = "/camera/pose") {
  try {
    axxb::io::parse_rosbag(bytes, "damaged.bag", source);
  } catch (const ParseError& e) {
    return e.what();
  }
  return "";
}

void put_u32(std::string* bytes, std::size_t at, std::uint32_t v) {
  for (int k = 0; k < 4; ++k) (*bytes)[at + k] = static_cast<char>(v >> (8 * k) & 0xff);
}

// The byte after "name=" in the first header field `name` at or after `from`.
std::size_t field_value(const std::string& bytes, const std::string& name, std::size_t from = 0) {
  const std::size_t at = bytes.find(name + "=", from);
  EXPECT_NE(at, std::string::npos) << name;
  return at + name.size() + 1;
}

double stamp(int k) {
  return std::strtod((std::to_string(100 + k) + ".000000007").c_str(), nullptr);
}

TEST(Rosbag, ReadsThePoseTopicOfEachCompression) {
  for (const char* name : {"tiny_none.bag", "tiny_bz2.bag", "tiny_lz4.bag"}) {
    SCOPED_TRACE(name);
    const PoseLog log = axxb::io::read_rosbag_poses(data_path(name), "/camera/pose");
    ASSERT_EQ(log.poses.size(), static_cast<std::size_t>(kCount));
    ASSERT_TRUE(log.has_stamps);
    for (int k = 0; k < kCount; ++k) {
      EXPECT_EQ(log.stamps[k], stamp(k));  // secs.nsecs as text, then one rounding
      const Eigen::Vector3d t = log.poses[k].translation();
      EXPECT_LT((t - Eigen::Vector3d(k / 10.0, 2 * k / 10.0, 3 * k / 10.0)).norm(), 1e-15);
      const Eigen::Matrix3d R = log.poses[k].rotation();
      EXPECT_NEAR(std::atan2(R(1, 0), R(0, 0)), k * 0.05, 1e-14);
      EXPECT_EQ(log.lines[k], k + 1);
    }
    EXPECT_TRUE(log.warnings.empty());
  }
}

TEST(Rosbag, ChainsTheTfTreeWithTheStaticEdge) {
  for (const char* name : {"tiny_none.bag", "tiny_bz2.bag", "tiny_lz4.bag"}) {
    SCOPED_TRACE(name);
    const PoseLog log = axxb::io::read_rosbag_poses(data_path(name), "base_link:tool0");
    ASSERT_EQ(log.poses.size(), static_cast<std::size_t>(kCount));
    for (int k = 0; k < kCount; ++k) {
      EXPECT_EQ(log.stamps[k], stamp(k));
      EXPECT_LT((log.poses[k].translation() - Eigen::Vector3d(0, 0, k / 10.0 + 0.5)).norm(), 1e-15);
    }
    // Backwards through the tree: the inverse transforms; a leading '/' is ignored.
    const PoseLog back = axxb::io::read_rosbag_poses(data_path(name), "tool0:/base_link");
    ASSERT_EQ(back.poses.size(), static_cast<std::size_t>(kCount));
    EXPECT_LT((back.poses[3].translation() - Eigen::Vector3d(0, 0, -0.8)).norm(), 1e-15);
    // No moving edge: one pose.
    EXPECT_EQ(axxb::io::read_rosbag_poses(data_path(name), "flange:tool0").poses.size(), 1u);
  }
}

// The transforms of chain.bag (make_bags.py says what it holds).
Eigen::Isometry3d rigid(const Eigen::Vector3d& t, const Eigen::Vector3d& axis, double angle) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = Eigen::AngleAxisd(angle, axis.normalized()).toRotationMatrix();
  T.translation() = t;
  return T;
}

const Eigen::Vector3d kX = Eigen::Vector3d::UnitX(), kY = Eigen::Vector3d::UnitY(),
                      kZ = Eigen::Vector3d::UnitZ();

double chain_stamp(std::int64_t ns) {
  const std::string text = std::to_string(ns / 1000000000) + "." +
                           std::to_string(1000000000 + ns % 1000000000).substr(1);
  return std::strtod(text.c_str(), nullptr);
}

// |pose - expected| over the rotation matrix and translation entries.
double distance(const axxb::lie::Se3d& pose, const Eigen::Isometry3d& expected) {
  return std::max((pose.rotation() - expected.linear()).cwiseAbs().maxCoeff(),
                  (pose.translation() - expected.translation()).cwiseAbs().maxCoeff());
}

PoseLog read_chain(const std::string& source) {
  return axxb::io::read_rosbag_poses(data_path("chain.bag"), source);
}

TEST(Rosbag, ChainsTwoMovingEdgesWithTheSameStamps) {
  // base -> link1 -> link2 both moving on /tf at the same stamps, as robot_state_publisher
  // publishes joints; link2 -> tool0 on /tf_static. No interpolation: the exact product.
  const PoseLog log = read_chain("base:tool0");
  const PoseLog back = read_chain("tool0:base");
  ASSERT_EQ(log.poses.size(), 12u);
  ASSERT_EQ(back.poses.size(), 12u);
  const Eigen::Vector3d u(0.3, 0.4, 0.866);
  const Eigen::Isometry3d tool = rigid({0, 0, 0.12}, kY, 0.5);
  for (int k = 0; k < 12; ++k) {
    SCOPED_TRACE(k);
    EXPECT_EQ(log.stamps[k], chain_stamp(10000000000 + k * 100000000LL));
    const Eigen::Isometry3d expected = rigid({0.1 * k, -0.05 * k, 0.4}, u, 0.2 + 0.1 * k) *
                                       rigid({0.25, 0.01 * k, 0}, kX, -0.15 * k) * tool;
    EXPECT_LT(distance(log.poses[k], expected), 1e-12);
    EXPECT_LT(distance(back.poses[k], expected.inverse()), 1e-12);
    EXPECT_EQ(log.lines[k], k + 1);
  }
  EXPECT_TRUE(log.warnings.empty());
}

TEST(Rosbag, InterpolatesTheDenserMovingEdgeAtTheSparserOnesStamps) {
  // fast_base -> fast at 100 Hz, fast -> slow at 37 Hz from 50 ms earlier to 11 ms later: the
  // output has slow's stamps (fewer transforms) inside fast's range. fast moves linearly in time
  // about a fixed axis, so slerp and lerp between its neighbours reproduce the motion itself, and
  // the expected pose is the motion at the stamp: only rounding remains (1e-16 per operation,
  // a few dozen operations: measured 6e-16; 1e-12 leaves room). Interpolating the quaternions
  // linearly and normalizing is off by 1e-8 to 2e-8 here (measured), taking the nearest
  // transform by up to about 1e-2 (5 ms at 2 rad/s).
  const PoseLog log = read_chain("fast_base:tip");
  ASSERT_EQ(log.poses.size(), 11u);  // j = 2..12 of 0..13
  for (std::size_t i = 0; i < log.poses.size(); ++i) {
    const int j = static_cast<int>(i) + 2;
    SCOPED_TRACE(j);
    const std::int64_t ns = 19950000000LL + std::llround(j * 1e9 / 37);
    EXPECT_EQ(log.stamps[i], chain_stamp(ns));
    const double s = (ns - 20000000000LL) / 1e9;
    const Eigen::Isometry3d expected =
        rigid({0.1 + 0.3 * s, -0.2 * s, 0.05}, Eigen::Vector3d(1, 2, 2), 0.5 + 2 * s) *
        rigid({0.02 * j, 0, 0.1}, kZ, 0.4 * j) * rigid({0.03, 0, 0}, kZ, 0);
    EXPECT_LT(distance(log.poses[i], expected), 1e-12);
    EXPECT_EQ(log.lines[i], j + 1);  // the clock's transform
  }
  ASSERT_EQ(log.warnings.size(), 1u);
  EXPECT_THAT(log.warnings[0],
              HasSubstr("chain.bag: 3 of the 14 stamps of fast:slow (the chain's clock) lie "
                        "outside the time range of moving edge(s) fast_base:fast and were "
                        "dropped (tf does not extrapolate)"));
}

TEST(Rosbag, DropsStampsInAGapOfAMovingEdge) {
  // g0 -> g1 at 100 Hz with 0.91 s missing (over max(0.5 s, 10 x 10 ms)); g1 -> g2 at 10 Hz:
  // 9 of its stamps fall in the gap, 1 after g1's last transform, 2 remain.
  const PoseLog log = read_chain("g0:g2");
  ASSERT_EQ(log.poses.size(), 2u);
  EXPECT_EQ(log.stamps[0], chain_stamp(30005000000LL));
  EXPECT_EQ(log.stamps[1], chain_stamp(31005000000LL));
  EXPECT_LT(distance(log.poses[1], rigid({0.1005, 0, 0}, kZ, 1.005) * rigid({0, 0.1, 0}, kX, 1.0)),
            1e-12);
  ASSERT_EQ(log.warnings.size(), 2u);
  EXPECT_THAT(log.warnings[0], HasSubstr("1 of the 12 stamps of g1:g2 (the chain's clock) lie "
                                         "outside the time range of moving edge(s) g0:g1"));
  EXPECT_THAT(log.warnings[1],
              HasSubstr("9 of the 12 stamps of g1:g2 (the chain's clock) fall between "
                        "transforms of g0:g1 more than max(0.5 s, 10 median intervals) apart and "
                        "were dropped"));
  static_assert(axxb::io::kMinInterpolationGapNs == 500000000, "the messages above");
}

TEST(Rosbag, RefusesAChainWithNoCommonTime) {
  const std::string bytes = bag_bytes("chain.bag");
  EXPECT_THAT(error_of(bytes, "x0:x2"),
              HasSubstr("damaged.bag: the chain x0:x2 has no stamp of its clock inside the time "
                        "ranges of its other moving edges"));
  EXPECT_THAT(error_of(bytes, "x0:x2"),
              HasSubstr("(tf does not extrapolate): x0:x1 40.000000000 to 40.200000000 s, x1:x2 "
                        "50.000000000 to 50.100000000 s (the clock)"));
}

TEST(Rosbag, ListsTopicsFromTheIndex) {
  const auto topics = axxb::io::list_rosbag_topics(data_path("tiny_lz4.bag"));
  ASSERT_EQ(topics.size(), 3u);
  EXPECT_EQ(topics[0].name, "/camera/pose");
  EXPECT_EQ(topics[0].type, "geometry_msgs/PoseStamped");
  EXPECT_EQ(topics[0].messages, static_cast<std::uint64_t>(kCount));
  EXPECT_EQ(topics[2].name, "/tf_static");
  EXPECT_EQ(topics[2].messages, 1u);
}

TEST(Rosbag, UnknownSourcesNameWhatTheBagHolds) {
  const std::string bytes = bag_bytes("tiny_none.bag");
  EXPECT_THAT(error_of(bytes, "/no/such"),
              HasSubstr("'/no/such' is not a topic of the bag (topics: /camera/pose "
                        "(geometry_msgs/PoseStamped), /tf (tf2_msgs/TFMessage)"));
  EXPECT_THAT(error_of(bytes, "base_link:camera"),
              HasSubstr("no tf chain from base_link to camera in the bag (its tf edges: "
                        "base_link:flange, flange:tool0)"));
  EXPECT_THAT(error_of(bytes, "/tf"), HasSubstr("/tf is tf2_msgs/TFMessage, not one of"));
  EXPECT_THAT(error_of(bytes, "tool0:tool0"), HasSubstr("PARENT and CHILD are one frame"));
  EXPECT_THAT(error_of(bytes, ":tool0"), HasSubstr("needs two frame names"));
}

TEST(Rosbag, RefusesAMissingFileAndABadVersionLine) {
  EXPECT_THROW(axxb::io::read_rosbag_poses(data_path("no_such.bag"), "/camera/pose"),
               axxb::io::IoError);
  EXPECT_THAT(error_of(""), HasSubstr("damaged.bag: not a ROS 1 bag"));
  EXPECT_THAT(error_of("t x y z\n1 2 3 4\n"), HasSubstr("not a ROS 1 bag"));
  std::string v13 = bag_bytes("tiny_none.bag");
  v13.replace(0, kMagicBytes, "#ROSBAG V1.3\n");
  EXPECT_THAT(error_of(v13), HasSubstr("bag format '1.3\n' is not supported"));
}

TEST(Rosbag, EveryTruncationIsAParseError) {
  for (const char* name : {"tiny_none.bag", "tiny_lz4.bag"}) {
    const std::string bytes = bag_bytes(name);
    for (std::size_t n = 0; n < bytes.size(); n += (n < 64 ? 1 : 61)) {
      SCOPED_TRACE(std::string(name) + " cut at " + std::to_string(n));
      EXPECT_NE(error_of(bytes.substr(0, n)), "");
    }
  }
  // Cut inside the index, the message names the problem.
  const std::string bytes = bag_bytes("tiny_none.bag");
  EXPECT_THAT(error_of(bytes.substr(0, bytes.size() - 10)), HasSubstr("truncated"));
  EXPECT_THAT(error_of(bytes.substr(0, kFirstChunk + 100)),
              HasSubstr("is outside the file (4217 bytes): truncated bag?"));
}

TEST(Rosbag, LengthFieldsPastTheEndAreRefusedByOffset) {
  std::string header = bag_bytes("tiny_none.bag");
  put_u32(&header, kMagicBytes, 0x7fffffff);  // the bag header record's header length
  EXPECT_THAT(error_of(header),
              HasSubstr(": byte 13: record header of 2147483647 bytes runs past the end of the "
                        "file"));
  std::string data = bag_bytes("tiny_none.bag");
  const std::size_t chunk_header = 4 + data[kFirstChunk] + (data[kFirstChunk + 1] << 8);
  const std::size_t first_inner = kFirstChunk + chunk_header + 4;  // the chunk's data
  put_u32(&data, first_inner, 0xfffffff0);  // the header length of the chunk's first record
  EXPECT_THAT(error_of(data, "base_link:tool0"),
              HasSubstr("byte 0 of the decompressed chunk at byte 4117: record header of "
                        "4294967280 bytes runs past the 4770 bytes left"));
  std::string count = bag_bytes("tiny_none.bag");
  // A tf message claiming 2^31 transforms in a few bytes is refused before any allocation.
  const std::size_t tf = count.find("base_link", first_inner) - 20;  // its transforms length
  put_u32(&count, tf, 0x80000000u);
  EXPECT_THAT(error_of(count, "base_link:tool0"), HasSubstr("2147483648 transforms cannot fit"));
}

TEST(Rosbag, RefusesBadIndexPositionsAndUnindexedBags) {
  std::string bytes = bag_bytes("tiny_none.bag");
  const std::size_t at = field_value(bytes, "index_pos");
  std::string past = bytes;
  put_u32(&past, at, static_cast<std::uint32_t>(bytes.size() + 5));
  EXPECT_THAT(error_of(past), HasSubstr("is outside the file"));
  std::string zero = bytes;
  for (int k = 0; k < 8; ++k) zero[at + k] = 0;
  EXPECT_THAT(error_of(zero), HasSubstr("the bag has no index"));
  std::string chunk = bytes;  // the first chunk info's chunk_pos moved off its chunk
  put_u32(&chunk, field_value(bytes, "chunk_pos", field_value(bytes, "index_pos") + 4200), 4200);
  EXPECT_THAT(error_of(chunk, "base_link:tool0"), HasSubstr("byte 4200"));
  // The camera topic is not in that chunk (make_bags.py: its first chunk holds /tf_static and
  // the first /tf), so the reader never looks there.
  EXPECT_EQ(error_of(chunk, "/camera/pose"), "");
}

TEST(Rosbag, RefusesUnknownAndCorruptCompression) {
  std::string zstd = bag_bytes("tiny_none.bag");
  zstd.replace(field_value(zstd, "compression", kFirstChunk), 4, "zstd");
  EXPECT_THAT(error_of(zstd, "base_link:tool0"),
              HasSubstr("chunk compression 'zstd' is not none, bz2 or lz4"));
  for (const char* name : {"tiny_bz2.bag", "tiny_lz4.bag"}) {
    SCOPED_TRACE(name);
    const std::string bytes = bag_bytes(name);
    const std::size_t header = 4 + static_cast<unsigned char>(bytes[kFirstChunk]);
    std::string magic = bytes;  // the first byte of the compressed stream
    magic[kFirstChunk + header + 4] ^= 0x5a;
    EXPECT_THAT(error_of(magic, "base_link:tool0"), HasSubstr("chunk data is corrupt"));
    std::string size = bytes;  // the chunk claims one byte more than it decompresses to
    const std::size_t at = field_value(size, "size", kFirstChunk);
    put_u32(&size, at, static_cast<std::uint32_t>(axxb::io::kMaxRosbagChunkBytes));
    EXPECT_THAT(error_of(size, "base_link:tool0"), HasSubstr("its header says 1073741824"));
    put_u32(&size, at, static_cast<std::uint32_t>(axxb::io::kMaxRosbagChunkBytes + 1));
    EXPECT_THAT(error_of(size, "base_link:tool0"), HasSubstr("this reader accepts"));
  }
}

TEST(Rosbag, RefusesAWrongMd5sumAndABadStamp) {
  std::string md5 = bag_bytes("tiny_none.bag");
  for (std::size_t at = md5.find("md5sum=d3812c3c"); at != std::string::npos;
       at = md5.find("md5sum=d3812c3c", at + 1)) {
    md5[at + 7] = '0';
  }
  EXPECT_THAT(error_of(md5), HasSubstr("has md5sum '03812c3c"));
  std::string nsecs = bag_bytes("tiny_none.bag");
  // The first PoseStamped: seq, then secs 100 and nsecs 7 (little endian), then "world".
  const std::size_t world = nsecs.find(std::string("\x05\0\0\0world", 9), kFirstChunk);
  ASSERT_NE(world, std::string::npos);
  put_u32(&nsecs, world - 4, 1000000000);
  EXPECT_THAT(error_of(nsecs), HasSubstr("header.stamp.nsecs 1000000000 is not below 1e9"));
}

// Bytes flipped in turn: the reader reads or throws ParseError, nothing else (a crash, a
// sanitizer report, another exception type or a huge allocation fails the test). Every byte of
// the bag header and of the first kDenseBytes of the first chunk (its record header, the
// connection records, the first messages), then every kStride-th: each flip parses the whole
// bag twice, and all 47 000 flips took 345 s under the sanitizers (the fuzz target
// fuzz_rosbag covers the rest).
TEST(Rosbag, DamagedBytesEscapeOnlyAsParseError) {
  constexpr std::size_t kDenseBytes = 512;
  constexpr std::size_t kStride = 31;
  for (const char* name : {"tiny_none.bag", "tiny_bz2.bag", "tiny_lz4.bag"}) {
    std::string bytes = bag_bytes(name);
    int refused = 0;
    for (std::size_t i = 0; i < bytes.size(); i += i < kFirstChunk + kDenseBytes ? 1 : kStride) {
      // The bag header record's padding (spaces up to the first chunk) is never read.
      if (i == kPaddingStart) i = kFirstChunk;
      bytes[i] = static_cast<char>(~bytes[i]);
      for (const char* source : {"/camera/pose", "base_link:tool0"}) {
        try {
          axxb::io::parse_rosbag(bytes, name, source);
        } catch (const ParseError&) {
          ++refused;
        }
      }
      bytes[i] = static_cast<char>(~bytes[i]);
    }
    EXPECT_GT(refused, 0) << name;
  }
}

}  // namespace
