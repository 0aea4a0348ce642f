// cli/common.h: what every `axxb` subcommand shares: exit codes, error and warning printing,
// reading pose files with the common options, JSON for poses and matrices, and atomic output.
// See cli/commands.h for how a subcommand is added.
//
// Output conventions (docs/robustness.md):
//   stdout  the JSON result (unless --out FILE is given; then nothing)
//   stderr  `axxb: error: FILE:LINE: reason` (or `axxb: error: reason`) and
//           `axxb: warning: ...` lines (silenced by the global --quiet)
//   exit    0 ok, 1 data that cannot be answered (an axxb::Error from a Result),
//           2 bad input (InvalidArgument, ParseError, IoError, command-line errors),
//           3 internal error (an unexpected exception: a bug in axxb)
#pragma once

#include <CLI/CLI.hpp>
#include <Eigen/Core>
#include <functional>
#include <nlohmann/json.hpp>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "axxb/invariants/stream.h"
#include "axxb/io/io.h"
#include "axxb/lie/core.h"
#include "axxb/lie/se3.h"
#include "axxb/report/json_values.h"

namespace axxb::cli {

/// The JSON type of every result (nlohmann::json itself, so code written with either name mixes
/// freely, e.g. in `cond ? matrix_json(M) : nlohmann::json()`). json_text and yaml_text print
/// "X", "time_offset", "time_offset_std", "verdict" and "W" first, the other keys sorted.
using Json = nlohmann::json;

inline constexpr int kExitOk = 0;
inline constexpr int kExitData = 1;
inline constexpr int kExitBadInput = 2;
inline constexpr int kExitInternal = 3;

/// Data that cannot be answered: carries the axxb::Error and a context ("FILE" or a stage
/// name). run_guarded prints `axxb: error: CONTEXT: code: message` and exits 1.
class DataError : public std::runtime_error {
 public:
  DataError(Error error, const std::string& context);
  const Error& error() const { return error_; }

 private:
  Error error_;
};

/// The value of a Result, or throws DataError(result.error(), context).
template <typename T>
T unwrap(Result<T>&& result, const std::string& context) {
  if (!result.ok()) throw DataError(result.error(), context);
  return std::move(result).value();
}

/// Runs a subcommand body, printing any exception as `axxb: error: ...` and mapping it to the
/// exit code above. main.cc calls this around the chosen subcommand's runner.
int run_guarded(const std::function<int()>& body);

/// Sets the work to do when `sub` is the subcommand chosen on the command line (run after
/// parsing, inside run_guarded).
void on_run(CLI::App* sub, std::function<int()> runner);

/// The runner set for `sub` (empty when none).
std::function<int()> runner_for(const CLI::App* sub);

/// Prints `axxb: error: <reason>` on stderr (reason already holds "FILE:LINE: " if any).
void print_error(const std::string& reason);

/// Prints `axxb: warning: <text>` on stderr unless --quiet was given.
void warn(const std::string& text);
void set_quiet(bool quiet);
bool quiet();

/// Pose-file options shared by the subcommands. add_pose_format_options adds
/// `--<prefix>-format NAME`, `--invert-<prefix>` and `--<prefix>-time-unit auto|s|ms|us|ns`
/// (prefix "hand" gives --hand-format / --invert-hand / --hand-time-unit; prefix "" gives
/// --input-format / --invert / --time-unit, since --format is the result format). With a prefix
/// it also adds, once per subcommand, a shared `--time-unit` that applies to every input whose
/// own --<prefix>-time-unit is left at auto.
/// It also adds `--<prefix>-quaternion-order xyzw|wxyz`, `--<prefix>-jpl` and
/// `--<prefix>-frame PARENT:CHILD` (prefix "": --quaternion-order, --jpl, --frame). With a
/// frame the file is read as `rostopic echo -p /tf` CSV (axxb/io/rostopic.h) and the poses are
/// T_PARENT_CHILD; such a file without a frame is refused naming the flag.
struct PoseInput {
  std::string path;
  std::string format = "auto";
  bool invert = false;
  std::string time_unit = "auto";
  const std::string* shared_time_unit = nullptr;  ///< the subcommand's --time-unit, if shared
  std::string quaternion_order = "xyzw";
  bool jpl = false;
  std::string frame;       ///< PARENT:CHILD of a rostopic tf CSV; empty for pose files
  std::string frame_flag;  ///< the flag that sets `frame`, for messages
  /// The subcommand's --bag FILE (add_bag_option), if it has one. When it is set and not empty,
  /// `path` is a source inside that ROS 1 bag (a topic or PARENT:CHILD, axxb/io/rosbag.h), not
  /// a file name.
  const std::string* bag = nullptr;
};
void add_pose_format_options(CLI::App* sub, PoseInput* input, const std::string& prefix,
                             const std::string& what);

/// Adds `--bag FILE` (a ROS 1 bag, format 2.0) to `sub`, stored in *bag; each of `inputs` then
/// reads its source from the bag when it is given (PoseInput::bag).
void add_bag_option(CLI::App* sub, std::string* bag, const std::vector<PoseInput*>& inputs,
                    const std::string& what);

/// True when `input` is read from a bag (PoseInput::bag set and not empty).
bool from_bag(const PoseInput& input);

/// The name of an input in messages and in the result's JSON: its path, or for a bag source
/// "BAG (SOURCE)".
std::string input_name(const PoseInput& input);

/// Reads a pose file with the options of `input` (io::read_pose_file; the path "-" reads
/// standard input as it arrives, named "<stdin>" in messages), or with from_bag(input) its
/// source in the bag (io::read_rosbag_poses; then only the invert option applies, and a
/// format, time unit, quaternion order, JPL or frame option given with it is refused); prints
/// each reader warning with warn() and also returns them in PoseLog::warnings. Throws
/// io::ParseError or InvalidArgument (unknown format name): exit 2.
io::PoseLog read_poses(const PoseInput& input, int min_poses = 1);

/// A stamped pose log as a stream (for `calibrate` and `align`). Throws InvalidArgument (exit 2)
/// when the log has no timestamps (untimed layouts cannot be aligned) or fewer than 2 poses.
invariants::PoseStream stamped_stream(const io::PoseLog& log, const std::string& path);
/// The same, moving the stamps and poses out of log (its warnings and format stay readable), so
/// that a long log is held once, not twice.
invariants::PoseStream stamped_stream(io::PoseLog&& log, const std::string& path);

/// Adds `-o,--out FILE` (write the result to FILE atomically instead of stdout) and, unless the
/// subcommand already has them, `--format json|yaml|easy_handeye|ros2|ros1|ros|urdf` with
/// `--parent-frame` (default "hand"), `--child-frame` (default "eye") and easy_handeye's
/// `--robot-base-frame`, `--robot-effector-frame`, `--tracking-marker-frame`,
/// `--calibration-namespace`. write_json_output(j, *out) then writes the result in the chosen
/// format: the settings are tied to the address of `out`, so pass the same string object (the
/// options struct's member) to both. Every format but json and yaml publishes the result's "X"
/// as T_parent_child (docs/coming_from_opencv.md, "Outputs"):
///   json          the result object (default)
///   yaml          the same object rendered as block YAML (same keys and numbers)
///   easy_handeye  easy_handeye's calibration YAML (parameters: eye_on_hand and the four frames;
///                 transformation: x y z qx qy qz qw); eye_on_hand from the result's "setup"
///   ros2          `ros2 run tf2_ros static_transform_publisher --x .. --qw .. --frame-id P
///                 --child-frame-id C`
///   ros1          "x y z qx qy qz qw parent child", the positional static_transform_publisher
///                 arguments; `ros` is an alias (with a warning pointing at ros2)
///   urdf          a fixed <joint> with origin xyz and rpy (urdf_rpy)
CLI::Option* add_out_option(CLI::App* sub, std::string* out);

/// Throws io::IoError (exit 2) unless `out` is empty, "-", or can be written. Call before work.
void check_output(const std::string& out);

/// A file named on the command line: the option that named it ("--out", or a positional name
/// such as "FILE") and its path ("-" or empty: standard input or output).
struct FileArg {
  std::string option;
  std::string path;
};

/// Every subcommand calls this before any work, with all the files it reads and writes.
/// Throws InvalidArgument (exit 2) when an output is the same file as an input, or as another
/// output: `OUT (--out): output is the same file as input IN (FILE)`. Files are compared by
/// device and inode (stat, following links), so "o/./x", hard links and symbolic links of one
/// file are caught; an output that does not exist yet is compared by its directory's device and
/// inode and its name. Standard output ("-" or empty) is compared by what fd 1 refers to, so
/// `>> IN` is caught too. Then checks that each output can be written (check_output).
void check_files(const std::vector<FileArg>& inputs, const std::vector<FileArg>& outputs);

/// Writes `text` to standard output and flushes it. Throws io::IoError (exit 2)
/// `<stdout>: cannot write: REASON` when the write or the flush fails (full disk, /dev/full,
/// a closed stdout, a closed pipe).
void write_stdout(const std::string& text);

/// For main.cc, once at start: a closed standard stream (`>&-`) would let the next open()
/// take its descriptor, so output meant for stdout could land in a file axxb opened. Closed
/// fds 0 and 2 get /dev/null; a closed fd 1 gets /dev/null opened read-only, so every write to
/// stdout still fails (EBADF) and is reported.
void reserve_standard_streams();

/// For main.cc, after the command: flushes and closes stdout, checking both. Returns `status`,
/// or kExitBadInput after printing `axxb: error: <stdout>: cannot write: REASON` when output
/// was lost (only if `status` was kExitOk: an earlier error was printed already).
int finish_stdout(int status);

/// CLI11 checks of option values, shared by every subcommand. A failed check exits 2 with
/// `OPTION: REASON`, where REASON names the accepted range (cli/option_limits.h holds the bounds).
///   in_range(lo, hi)     a finite number in [lo, hi]
///   positive_up_to(hi)   a finite number in (0, hi]
///   count_in(lo, hi)     a decimal integer (digits only: no sign, fraction or exponent, so
///                        "-1" and "1e23" are refused instead of wrapping) in [lo, hi]
///   frame_name()         a non-empty ROS frame name without whitespace or control characters
///                        (it is written into a space-separated line)
CLI::Validator in_range(double lo, double hi);
CLI::Validator positive_up_to(double hi);
CLI::Validator count_in(unsigned long long lo, unsigned long long hi);
CLI::Validator frame_name();

/// The same check as in_range / positive_up_to for a value known only at run time (e.g. one of
/// the two numbers of --noise-a): throws InvalidArgument `WHAT: REASON` when `x` is outside.
void require_in_range(double x, double lo, double hi, const std::string& what);
void require_positive_up_to(double x, double hi, const std::string& what);

/// Writes `j` (indented, numbers in shortest round-trip form, i.e. up to 17 significant digits)
/// to stdout when `out` is empty or "-", else atomically to `out` (io::write_file_atomic), in the
/// --format chosen for `out` (add_out_option; JSON when `out` was not registered). Throws
/// InvalidArgument for the formats that publish X when `j` has no "X" pose object.
void write_json_output(const Json& j, const std::string& out);

/// The YAML text of a JSON object (block style; arrays of scalars in flow style, so a matrix is
/// one row per line; strings double-quoted, numbers in shortest round-trip form).
std::string yaml_text(const Json& j);

/// "x y z qx qy qz qw parent child" from j["X"]["translation"] and j["X"]["quaternion_xyzw"],
/// the positional arguments of ROS 1's `rosrun tf2_ros static_transform_publisher`. Throws
/// InvalidArgument when j has no such "X" (as do the two below).
std::string ros_line(const Json& j, const std::string& parent, const std::string& child);

/// `ros2 run tf2_ros static_transform_publisher --x X --y Y --z Z --qx .. --qy .. --qz .. --qw ..
/// --frame-id PARENT --child-frame-id CHILD` (the named arguments of ROS 2 Humble and later).
std::string ros2_command(const Json& j, const std::string& parent, const std::string& child);

/// A URDF fixed joint `<joint name="PARENT_to_CHILD" type="fixed">` with <parent>, <child> and
/// <origin xyz=".." rpy="..">, rpy = urdf_rpy of X's rotation.
std::string urdf_joint(const Json& j, const std::string& parent, const std::string& child);

/// URDF's fixed-axis roll, pitch, yaw (rad) of R: R = Rz(yaw) Ry(pitch) Rx(roll), pitch in
/// [-pi/2, pi/2]. At pitch = +-pi/2 (gimbal lock) roll is set to 0 and yaw carries the rest.
Eigen::Vector3d urdf_rpy(const Eigen::Matrix3d& R);

/// The text write_json_output writes: indented objects, each array of numbers on one line
/// (so a matrix prints one row per line), a final newline.
std::string json_text(const Json& j);

/// matrix_json (nested row-major arrays), vector_json (flat array) and pose_json (the "X"
/// object: {"matrix", "translation", "quaternion_xyzw"}), shared with axxb::report's
/// calibration JSON.
using report::matrix_json;
using report::pose_json;
using report::vector_json;

/// The inverse of pose_json's "matrix" (for tests and subcommands reading a result back).
/// Throws InvalidArgument when `j` is not a 4x4 nested array of numbers forming a rigid motion.
lie::Se3d pose_from_json(const Json& j);

}  // namespace axxb::cli
