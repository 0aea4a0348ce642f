// axxb/io/rosbag.h: reading one pose log from a ROS 1 bag (format 2.0, as `rosbag record` and
// python3-rosbag write it), without ROS: a topic of pose messages, or a transform PARENT:CHILD
// looked up in /tf and /tf_static.
//
// File layout (the ROS bag format 2.0): the line "#ROSBAG V2.0\n", then records, each
// "u32 header_len, header, u32 data_len, data" (little endian); a header is a sequence of
// "u32 len, name=value" fields, one of them op (one byte). The bag header record (op 0x03) gives
// index_pos, the byte where the index starts: connection records (0x07: conn id, topic; data:
// type, md5sum, ...) and one chunk info record (0x06) per chunk (its position, and how many
// messages of each connection it holds). Chunks (0x05) hold connection records and message data
// records (0x02: conn id, receive time; data: the serialized message), stored with compression
// none, bz2 or lz4 (an LZ4 frame); index data records (0x04) follow each chunk.
//
// What is read: the bag header, the index, and only the chunks that hold a message of the
// connections the source needs (each read once, decompressed in memory, at most
// kMaxRosbagChunkBytes). Unindexed bags (index_pos 0: a recording that did not close) are
// refused: `rosbag reindex` repairs them.
//
// Message types (ROS 1 serialization, identified by the connection's type and checked against
// its md5sum): geometry_msgs/PoseStamped, PoseWithCovarianceStamped, TransformStamped, and
// nav_msgs/Odometry (its pose: child_frame_id's pose in header.frame_id); tf2_msgs/TFMessage
// (or tf/tfMessage, the same layout) on /tf, /tf_static, tf and tf_static. A pose is stamped
// with its header.stamp (secs, nsecs), written as the exact decimal "secs.nsecs" and only then
// read as seconds (the same double scripts/rosbag_to_tum.py's TUM file gives). Quaternions are
// Hamilton x y z w, as ROS stores them.
#pragma once

#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "axxb/io/pose_io.h"

namespace axxb::io {

/// The largest decompressed chunk the reader accepts (rosbag's default chunk is 768 KiB; a chunk
/// grows past it only by its last message). Larger claims are refused, never allocated.
inline constexpr std::uint64_t kMaxRosbagChunkBytes = std::uint64_t{1} << 30;

/// A moving edge of a tf chain is interpolated between two neighbouring transforms only when they
/// are at most max(kMinInterpolationGapNs, kInterpolationGapIntervals x the edge's median
/// interval) apart: a few lost messages or a late publisher stay well inside it, a paused driver
/// or a recorder that lost a second does not, and interpolating across that would invent a
/// motion the robot never made. The floor keeps an edge whose median interval is tiny (bursts of
/// transforms microseconds apart) from refusing ordinary jitter.
inline constexpr std::int64_t kMinInterpolationGapNs = 500000000;  // 0.5 s
inline constexpr std::int64_t kInterpolationGapIntervals = 10;

/// One topic of a bag: its name, message type and message count (from the index).
struct RosbagTopic {
  std::string name;
  std::string type;
  std::uint64_t messages = 0;
};

/// The topics of a bag (sorted by name), read from the bag header and index only. Throws as
/// read_rosbag_poses does for a file that is not a readable, indexed bag.
std::vector<RosbagTopic> list_rosbag_topics(const std::string& path);

/// The stamped poses of `source` in the bag `path`. `source` is
///  * a topic of the bag whose type is one of the four pose types above: one pose per message,
///    in receive order, stamped by header.stamp; or
///  * "PARENT:CHILD" (not starting with '/'): T_PARENT_CHILD from the transforms on /tf and
///    /tf_static (frame names compared without leading '/'), chained through the tf tree when
///    the frames are not one edge apart (the first path a breadth-first search from PARENT
///    finds), as tf2's BufferCore::lookupTransform does at each output stamp:
///     - an edge is constant when it came on /tf_static or all its transforms are equal; constant
///       edges contribute their last transform;
///     - the output stamps are those of one moving edge, the clock: the moving edge with the
///       fewest transforms, ties to the one nearest PARENT (robot_state_publisher stamps all
///       joints alike, so then every edge has a transform at each stamp). One pose per transform
///       of the clock, at its header.stamp (one pose, at the first edge's last stamp, when no
///       edge moves);
///     - every other moving edge gives its transform at that stamp: exactly its own when one has
///       that stamp (no arithmetic, so exact-stamp bags compose bit for bit), else interpolated
///       between its two neighbours by tf2's rule (rotation by slerp on the shortest arc,
///       translation linearly, the fraction from nanosecond stamps). Of transforms with one
///       stamp the first read counts, as in tf2's cache;
///     - never extrapolated: a stamp outside another moving edge's first..last stamp is dropped,
///       and so is one whose neighbours on an edge are further apart than the gap rule above;
///       PoseLog::warnings counts them (one line per reason). No stamp left is a ParseError
///       naming the moving edges and their time ranges;
///     - the edges are composed from PARENT to CHILD, an edge traversed child to parent
///       inverted (after its interpolation).
///    scripts/rosbag_to_tum.py follows the same rules.
/// The rows then go through the pose reader's checks and repairs as TUM rows would
/// (parse_pose_text with format kTum8 and seconds; options: min_poses, invert, repair_stamps,
/// the quaternion tolerances; format, time_unit, quaternion_order and jpl do not apply).
/// PoseLog::lines holds the 1-based index of each pose's message (or the clock's transform) in
/// that order.
/// Throws ParseError naming the file: a missing or unreadable file (IoError), no "#ROSBAG V2.0"
/// line, an unindexed bag, a record or field whose length runs past the bytes left (the message
/// names the byte offset, and for chunk contents the offset in the decompressed chunk), an
/// unknown compression, a chunk that does not decompress to its stated size, a message that does
/// not parse as its type or whose md5sum is not the type's, a stamp with nsecs >= 1e9; a source
/// that is neither a topic of the bag (the message lists its topics and types) nor a frame pair,
/// a topic of another type, a frame pair with no tf chain (the message lists the tf edges), a
/// chain none of whose stamps can be looked up (above), no messages, and the pose reader's
/// refusals.
PoseLog read_rosbag_poses(const std::string& path, const std::string& source,
                          const ReadOptions& options = {});

/// As read_rosbag_poses, from the bytes of a whole bag already in memory (e.g. a fuzzer's
/// input); `name` is used in messages as the file name.
PoseLog parse_rosbag(std::string_view bytes, const std::string& name, const std::string& source,
                     const ReadOptions& options = {});

}  // namespace axxb::io
