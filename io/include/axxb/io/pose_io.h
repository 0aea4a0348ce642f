// axxb/io/pose_io.h: reading and writing pose logs (one rigid motion per line).
//
// File formats (detected per file from the column count; every data row must agree):
//  * 16 numbers: row-major 4x4 homogeneous matrix T_a_b (PoseFormat::kMatrix16);
//  * 12 numbers: the top 3x4 rows of it, KITTI odometry style (PoseFormat::kKitti12);
//  *  7 numbers: tx ty tz qx qy qz qw (PoseFormat::kXyzQuat7);
//  *  8 numbers: t tx ty tz qx qy qz qw, TUM or ETH-tool CSV, t in s (PoseFormat::kTum8).
// Quaternions are Hamilton, stored x y z w (docs/conventions.md). Separators are spaces, tabs or
// commas (", " as the ETH tool writes counts as one separator); '#' starts a comment line; blank
// lines are skipped; LF, CRLF and lone CR (old Mac) line ends are accepted, and so is a leading
// UTF-8 byte-order mark; ONE non-numeric header line (a line whose first
// field is not a number, e.g. "t,x,y,z,qx,qy,qz,qw") before the first data row is skipped.
// A relative-motion file (the A_i or B_i of AX = XB) is read with the same reader: one motion
// per line in any of the formats.
//
// Error channel: bad files throw axxb::io::ParseError (an axxb::InvalidArgument) whose what() is
// "FILE:LINE: reason" (or "FILE: reason" when no line applies); messy but valid files are repaired
// and each repair is reported once, with its count, in PoseLog::warnings.
#pragma once

#include <string>
#include <string_view>
#include <vector>

#include "axxb/io/file.h"
#include "axxb/lie/core.h"
#include "axxb/lie/se3.h"

namespace axxb::io {

/// A bad pose file: carries the file name, the 1-based line (0 when no line applies, e.g. a
/// missing file or a file without poses) and the reason. what() = "FILE:LINE: reason".
class ParseError : public InvalidArgument {
 public:
  ParseError(std::string file, int line, std::string reason);
  const std::string& file() const { return file_; }
  int line() const { return line_; }
  const std::string& reason() const { return reason_; }

 private:
  std::string file_;
  int line_;
  std::string reason_;
};

/// The layout of one data row. kAuto detects it from the column count.
enum class PoseFormat { kAuto, kMatrix16, kKitti12, kXyzQuat7, kTum8 };

/// The short name used on the command line and in JSON: "auto", "matrix", "kitti", "xyzquat",
/// "tum".
const char* format_name(PoseFormat format);

/// Parses a format name: "auto", "matrix" (or "matrix16", "4x4"), "kitti" (or "kitti12", "3x4"),
/// "xyzquat" (or "pose7"), "tum" (or "tum8", "csv": the ETH tool's t,x,y,z,qx,qy,qz,qw).
/// Throws InvalidArgument naming the accepted names otherwise.
PoseFormat parse_format_name(const std::string& name);

/// Number of columns of a format (0 for kAuto).
int format_columns(PoseFormat format);

/// The unit of the stamps in a file. kAuto detects it: seconds unless they are implausible as
/// seconds (|stamp| >= 1e11, or a median step > 1e3); then the one of ms, us, ns that maps them
/// to epoch seconds of 1999..2099 (with a median step <= 60 s), else the one that gives a
/// median step in [0.5 ms, 0.5 s); else none (an error).
enum class TimeUnit { kAuto, kSeconds, kMilliseconds, kMicroseconds, kNanoseconds };

/// "auto", "s", "ms", "us", "ns".
const char* time_unit_name(TimeUnit unit);

/// Parses a time_unit_name. Throws InvalidArgument naming the accepted names otherwise.
TimeUnit parse_time_unit_name(const std::string& name);

/// The order of the four quaternion columns of 7- and 8-column rows.
enum class QuaternionOrder {
  kXyzw,  ///< qx qy qz qw: TUM, ROS messages, Eigen's coeffs() (the default)
  kWxyz,  ///< qw qx qy qz: e.g. Eigen's constructor order, many MATLAB and robot-vendor exports
};

/// "xyzw" or "wxyz".
const char* quaternion_order_name(QuaternionOrder order);

/// Parses "xyzw" or "wxyz". Throws InvalidArgument naming the accepted names otherwise.
QuaternionOrder parse_quaternion_order(const std::string& name);

struct ReadOptions {
  /// Force a format (the CLI's --hand-format / --eye-format); kAuto detects it.
  PoseFormat format = PoseFormat::kAuto;
  /// Column order of the quaternion (the CLI's --quaternion-order).
  QuaternionOrder quaternion_order = QuaternionOrder::kXyzw;
  /// The quaternions are JPL (Trawny and Roumeliotis 2005, as ETH's calibration target extractor
  /// and Kalibr write them): the rotation of the numbers (x y z w) is the transpose of the
  /// Hamilton rotation of the same numbers, so the Hamilton quaternion is (-x, -y, -z, w). Only
  /// the rotation block changes; whether the log holds T_a_b or T_b_a is `invert`'s business.
  bool jpl = false;
  /// Replace every pose H by H^-1 after reading (for logs stored as the inverse transform,
  /// the CLI's --invert-hand / --invert-eye).
  bool invert = false;
  /// Fewer poses than this is an error ("too few poses"). At least 1 is always required.
  int min_poses = 1;
  /// Quaternions with | |q| - 1 | >= this are rejected; smaller deviations above
  /// quaternion_warn_tolerance are normalized with one warning counting them.
  double quaternion_reject_tolerance = 0.1;
  double quaternion_warn_tolerance = 1e-6;
  /// Matrix rows (12/16 columns): |R^T R - I|_F > this, det(R) <= 0, or a bottom row (16 columns)
  /// off (0 0 0 1) by more than this is rejected. Accepted rotations are projected onto SO(3);
  /// deviations above matrix_warn_tolerance are counted in one warning. The default admits files
  /// printed with 6 significant digits (KITTI's %e), which are off by up to ~1e-5.
  double matrix_reject_tolerance = 1e-3;
  double matrix_warn_tolerance = 1e-6;
  /// Stamped logs (kTum8): sort rows by time when they are not (stable sort) and drop rows whose
  /// stamp exactly equals the previous one (the first is kept), each with a counting warning.
  /// When false, unsorted or duplicated stamps are an error naming the line.
  bool repair_stamps = true;
  /// The unit of the stamps (kTum8); they are converted to seconds after reading. kAuto detects
  /// it (see TimeUnit), warning when it is not seconds and throwing ParseError when no single
  /// unit is plausible.
  TimeUnit time_unit = TimeUnit::kAuto;
};

/// The content of a pose file.
struct PoseLog {
  std::vector<double> stamps;  ///< seconds, strictly increasing (only when has_stamps)
  std::vector<lie::Se3d> poses;
  bool has_stamps = false;
  std::vector<std::string> warnings;      ///< one line per kind of repair, "FILE: what (count)"
  PoseFormat format = PoseFormat::kAuto;  ///< the detected (or forced) format
  std::vector<int> lines;                 ///< the 1-based source line of each pose (after sorting)
  TimeUnit time_unit =
      TimeUnit::kSeconds;  ///< the unit the stamps were written in (detected or given)
};

/// Reads a pose file (formats above), opened once (a named FIFO works) and read with read(2) in
/// chunks, each line parsed as it arrives: it stops at the first bad line, and holds the poses
/// plus at most one line (< 4 MiB) of the input, whatever the input (/dev/zero, `yes`, a file
/// truncated meanwhile). Time linear in the file size: numbers are parsed in place with
/// std::from_chars; 1e6 TUM lines (140 MB) take about 0.7 s of CPU time.
/// Throws ParseError for: a missing or unreadable file, a file without poses, fewer than
/// min_poses poses, a garbage token, NaN or inf, a number with |x| > 1e150, a column count that is
/// not 7, 8, 12 or 16 (or not the forced format's), a NUL byte, a line longer than 4 MiB, a row
/// whose column count differs from the first row's, a second non-numeric line, a zero quaternion, a
/// quaternion norm off 1 by >= 10%, a non-orthonormal, reflected or non-rigid matrix, and (with
/// repair_stamps = false) unsorted or repeated stamps, stamps of no plausible time unit (TimeUnit).
/// Quoted input in messages is cut to 40 bytes ("'abc...' (N bytes)").
PoseLog read_pose_file(const std::string& path, const ReadOptions& options = {});

/// As read_pose_file, from an input already open (e.g. InputFile(0, "<stdin>")); messages name
/// it by in.name().
PoseLog read_pose_input(InputFile& in, const ReadOptions& options = {});

/// Parses pose-file text already in memory, exactly as read_pose_file would; `name` is used in
/// messages as the file name.
PoseLog parse_pose_text(std::string_view text, const std::string& name,
                        const ReadOptions& options = {});

/// One pose as text in `format` (no line end), numbers in shortest round-trip form (as many
/// digits as needed, at most 17, so reading the text back gives the same doubles). kTum8 needs
/// the stamp; the quaternion is the one So3::quaternion gives (w >= 0). kAuto is kTum8.
std::string format_pose_line(const lie::Se3d& pose, PoseFormat format, double stamp = 0);

/// The text of a whole pose file: optional '#' comment lines (each `comments` entry becomes
/// "# entry"), then one line per pose. stamps must have poses.size() entries for kTum8 and may
/// be empty otherwise. Throws InvalidArgument on a size mismatch.
std::string format_pose_text(const std::vector<lie::Se3d>& poses, const std::vector<double>& stamps,
                             PoseFormat format, const std::vector<std::string>& comments = {});

/// Writes a pose file atomically (write_file_atomic). Throws as format_pose_text and
/// write_file_atomic.
void write_pose_file(const std::string& path, const std::vector<lie::Se3d>& poses,
                     const std::vector<double>& stamps, PoseFormat format,
                     const std::vector<std::string>& comments = {});

/// Writes a TUM file "t tx ty tz qx qy qz qw" atomically.
inline void write_tum_file(const std::string& path, const std::vector<double>& stamps,
                           const std::vector<lie::Se3d>& poses,
                           const std::vector<std::string>& comments = {}) {
  write_pose_file(path, poses, stamps, PoseFormat::kTum8, comments);
}

}  // namespace axxb::io
