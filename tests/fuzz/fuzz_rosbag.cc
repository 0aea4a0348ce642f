// libFuzzer target for the ROS 1 bag reader io::parse_rosbag (the reader behind --bag of
// `axxb calibrate` and `axxb convert`). Each input is read as a whole bag twice: the topic
// /camera/pose and the tf chain base_link:tool0 (the sources of the seed corpus, written by
// tests/fuzz/make_rosbag_seeds.py). It must either give a log of at least one pose, every pose
// finite with an orthonormal det +1 rotation, one strictly increasing finite stamp per pose and
// one distinct, in-range message index per pose, or throw io::ParseError whose what() starts
// with "fuzz.bag: " (bag errors name no line). Any other exception, a crash or a sanitizer
// finding is a bug.
#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>

#include "axxb/io/rosbag.h"
#include "fuzz_pose_common.h"

namespace {

void run_one(std::string_view bytes, const char* source) {
  axxb::io::PoseLog log;
  try {
    log = axxb::io::parse_rosbag(bytes, "fuzz.bag", source);
  } catch (const axxb::io::ParseError& e) {
    axxb_fuzz::check(axxb_fuzz::starts_with(e.what(), "fuzz.bag: ") && e.line() == 0,
                     "ParseError without the bag's name or with a line", e.what());
    return;
  }
  axxb_fuzz::check(!log.poses.empty() && log.has_stamps, "empty or unstamped log returned");
  axxb_fuzz::check(log.stamps.size() == log.poses.size() && log.lines.size() == log.poses.size(),
                   "stamps/lines/poses size mismatch");
  for (std::size_t i = 0; i < log.poses.size(); ++i) {
    axxb_fuzz::check_pose(log.poses[i]);
    axxb_fuzz::check(std::isfinite(log.stamps[i]), "stamp not finite");
    axxb_fuzz::check(i == 0 || log.stamps[i] > log.stamps[i - 1], "stamps not increasing");
    axxb_fuzz::check(log.lines[i] >= 1 && (i == 0 || log.lines[i] != log.lines[i - 1]),
                     "message index out of range or repeated");
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string_view bytes(reinterpret_cast<const char*>(data), size);
  run_one(bytes, "/camera/pose");
  run_one(bytes, "base_link:tool0");
  return 0;
}
