// `axxb convert IN OUT --to FORMAT`: rewrite a pose log in another layout (TUM, xyzquat, KITTI
// 3x4, 4x4), with the reader's repairs (sorting, duplicate stamps, normalization) applied and
// reported, and optionally every pose inverted. `axxb convert --bag BAG SOURCE OUT` extracts one
// log from a ROS 1 bag (SOURCE: a pose topic or PARENT:CHILD, axxb/io/rosbag.h).
#include <memory>
#include <string>

#include "commands.h"
#include "common.h"
#include "option_limits.h"

namespace axxb::cli {
namespace {

struct ConvertOptions {
  PoseInput input;
  std::string bag;  // --bag FILE: IN is a source in it
  std::string out;
  std::string to = "tum";
  double rate = 0;
};

int run_convert(const ConvertOptions& o) {
  const io::PoseFormat to = io::parse_format_name(o.to);
  if (to == io::PoseFormat::kAuto) throw InvalidArgument("--to needs a format, not auto");
  check_files({o.bag.empty() ? FileArg{"IN", o.input.path} : FileArg{"--bag", o.bag}},
              {{"OUT", o.out}});
  const std::string name = input_name(o.input);
  const io::PoseLog log = read_poses(o.input);
  if (o.rate > 0 && (to != io::PoseFormat::kTum8 || log.has_stamps)) {
    throw InvalidArgument("--rate applies only when IN has no stamps and --to is tum; " + name +
                          (log.has_stamps ? " has stamps" : "") +
                          (to != io::PoseFormat::kTum8 ? " (--to " + o.to + ")" : ""));
  }
  std::vector<double> stamps = log.stamps;
  if (to == io::PoseFormat::kTum8 && !log.has_stamps) {
    if (!(o.rate > 0)) {
      throw InvalidArgument(name + ": has no stamps (format " + io::format_name(log.format) +
                            "); give --rate HZ to stamp pose i at i / HZ seconds");
    }
    stamps.resize(log.poses.size());
    for (size_t i = 0; i < stamps.size(); ++i) stamps[i] = static_cast<double>(i) / o.rate;
  }
  if (to != io::PoseFormat::kTum8 && log.has_stamps) {
    warn(name + ": the " + io::format_name(to) + " format has no stamps; " +
         std::to_string(log.poses.size()) + " stamps were dropped");
  }
  const std::string what = o.bag.empty() ? o.input.path + " (format " + io::format_name(log.format)
                                         : o.bag + " (ROS 1 bag, source " + o.input.path;
  std::vector<std::string> comments = {"converted by axxb convert from " + what +
                                       (o.input.invert ? ", every pose inverted" : "") + ")"};
  const std::string text = io::format_pose_text(log.poses, stamps, to, comments);
  if (o.out == "-") {
    write_stdout(text);
  } else {
    io::write_file_atomic(o.out, text);
  }
  return kExitOk;
}

void setup_convert(CLI::App& app) {
  CLI::App* sub = app.add_subcommand(
      "convert",
      "Rewrite a pose log in another layout (numbers in shortest round-trip form), applying "
      "the reader's repairs");
  auto o = std::make_shared<ConvertOptions>();
  sub->add_option("IN", o->input.path,
                  "Input pose file (any supported layout); with --bag a source in the bag: a "
                  "pose topic or PARENT:CHILD")
      ->required();
  sub->add_option("OUT", o->out, "Output file (written atomically), or - for stdout")->required();
  add_pose_format_options(sub, &o->input, "", "IN");
  add_bag_option(sub, &o->bag, {&o->input}, "IN");
  sub->add_option("--to", o->to, "Output layout: tum, xyzquat, kitti or matrix")
      ->default_val("tum");
  sub->add_option("--rate", o->rate,
                  "Stamp rate in Hz when IN has no stamps and --to tum (pose i at i / rate s)")
      ->check(in_range(limits::kMinRate, limits::kMaxRate));
  on_run(sub, [o] { return run_convert(*o); });
}

}  // namespace

AXXB_CLI_COMMAND(convert, 60, setup_convert)

}  // namespace axxb::cli
