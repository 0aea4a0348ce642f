// axxb/io/rostopic.h: reading the CSV that `rostopic echo -p /tf > tf.csv` writes (ROS 1), one
// transform selected by its frames (the CLI's --frame PARENT:CHILD).
//
// Layout: a header line starting with "%time", then one line per tf2_msgs/TFMessage:
//   %time, then per transform k the 11 fields field.transformsK.header.seq, .header.stamp,
//   .header.frame_id, .child_frame_id, .transform.translation.{x,y,z},
//   .transform.rotation.{x,y,z,w}
// Messages hold different numbers of transforms, so each line is read as groups of 11 after
// %time, whatever the header lists. %time (receive time) and header.stamp are integer
// nanoseconds. A transform with frame_id PARENT and child_frame_id CHILD is T_PARENT_CHILD
// (it maps CHILD coordinates into PARENT), stamped with header.stamp, or %time when the stamp is
// 0. Frame names compare without a leading '/' (ROS 1 tf_prefix style).
#pragma once

#include <string>

#include "axxb/io/pose_io.h"

namespace axxb::io {

/// True when `path` is a regular file whose first bytes are "%time" (rostopic echo -p output).
/// Reads at most 5 bytes and never opens a FIFO or device. Does not throw: an unreadable file
/// gives false (the reader then reports it).
bool is_rostopic_csv(const std::string& path);

/// Splits "PARENT:CHILD" into its two frames. Throws InvalidArgument unless both are non-empty.
std::pair<std::string, std::string> parse_frame_pair(const std::string& spec);

/// The stamped poses T_parent_child of `path`, stamps in seconds (ns / 1e9; a double keeps
/// about 0.2 us of an epoch stamp), checked and repaired as read_pose_file does for TUM rows
/// (options: min_poses, invert, repair_stamps and the quaternion tolerances apply; format,
/// time_unit, quaternion_order and jpl do not: ROS quaternions are Hamilton x y z w). Messages
/// name the CSV line. Throws ParseError for a header that is not rostopic's, a line whose field
/// count is not 1 + 11k, a bad number, and when no transform parent -> child is found (the
/// message lists the frame pairs the file holds).
PoseLog read_rostopic_tf_csv(const std::string& path, const std::string& parent,
                             const std::string& child, const ReadOptions& options = {});

}  // namespace axxb::io
