// Internal to io: readers of other formats (rostopic CSV, ROS bags) write the poses they extract
// as TUM rows in seconds and hand them to parse_pose_text, so that every log gets the pose
// reader's checks and repairs.
#pragma once

#include "axxb/io/pose_io.h"

namespace axxb::io::detail {

/// `options` with the layout fixed to what those rows are: TUM (t x y z qx qy qz qw), stamps in
/// seconds, Hamilton x y z w quaternions. The caller's other choices (min_poses, invert,
/// repair_stamps, tolerances) are kept.
inline ReadOptions derived_tum_options(ReadOptions options) {
  options.format = PoseFormat::kTum8;
  options.time_unit = TimeUnit::kSeconds;
  options.quaternion_order = QuaternionOrder::kXyzw;
  options.jpl = false;
  return options;
}

}  // namespace axxb::io::detail
