// Shared CLI helpers (see common.h) and the subcommand registry (see commands.h).
#include "common.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <iostream>
#include <map>
#include <memory>
#include <new>
#include <optional>
#include <sstream>

#include "axxb/io/rosbag.h"
#include "axxb/io/rostopic.h"
#include "commands.h"

namespace axxb::cli {

namespace {

// Function-local statics: registrars in other translation units run during static
// initialization, in an unspecified order, so the containers must exist on first use.
std::vector<CommandEntry>& registry() {
  static std::vector<CommandEntry> entries;
  return entries;
}

std::map<const CLI::App*, std::function<int()>>& runners() {
  static std::map<const CLI::App*, std::function<int()>> map;
  return map;
}

bool g_quiet = false;

}  // namespace

CommandRegistrar::CommandRegistrar(const char* name, int rank, SetupFn setup) {
  registry().push_back(CommandEntry{name, rank, setup});
}

std::vector<CommandEntry> registered_commands() {
  std::vector<CommandEntry> out = registry();
  std::sort(out.begin(), out.end(), [](const CommandEntry& a, const CommandEntry& b) {
    return a.rank != b.rank ? a.rank < b.rank : a.name < b.name;
  });
  return out;
}

DataError::DataError(Error error, const std::string& context)
    : std::runtime_error((context.empty() ? std::string() : context + ": ") +
                         to_string(error.code) + ": " + error.message),
      error_(std::move(error)) {}

void print_error(const std::string& reason) {
  std::fflush(stdout);
  std::cerr << "axxb: error: " << reason << std::endl;
}

void warn(const std::string& text) {
  if (!g_quiet) std::cerr << "axxb: warning: " << text << std::endl;
}

void set_quiet(bool q) { g_quiet = q; }
bool quiet() { return g_quiet; }

namespace {

// The library's advice names its option fields (TimeAlignmentOptions::max_drift); on the command
// line the same setting is a flag. Every advice a library message gives maps to a real option.
std::string with_cli_option_names(std::string text) {
  static const std::pair<const char*, const char*> kNames[] = {
      {"widen max_offset", "widen --max-offset"},
      {"offset with max_offset", "offset with --max-offset"},
      {"widen max_drift", "widen --max-drift (ppm)"},
  };
  for (const auto& [library, cli] : kNames) {
    for (std::size_t at = text.find(library); at != std::string::npos;
         at = text.find(library, at + std::strlen(cli))) {
      text.replace(at, std::strlen(library), cli);
    }
  }
  return text;
}

}  // namespace

int run_guarded(const std::function<int()>& body) {
  // Order matters: ParseError and IoError are InvalidArgument, which is std::invalid_argument.
  try {
    return body();
  } catch (const DataError& e) {
    print_error(with_cli_option_names(e.what()));
    return kExitData;
  } catch (const BadResultAccess& e) {
    print_error(e.what());
    return kExitData;
  } catch (const InvalidArgument& e) {
    print_error(e.what());
    return kExitBadInput;
  } catch (const CLI::Error& e) {
    print_error(e.what());
    return kExitBadInput;
  } catch (const std::bad_alloc&) {
    print_error("out of memory");
    return kExitInternal;
  } catch (const std::exception& e) {
    print_error(std::string("internal error: ") + e.what());
    return kExitInternal;
  } catch (...) {
    print_error("internal error: unknown exception");
    return kExitInternal;
  }
}

void on_run(CLI::App* sub, std::function<int()> runner) { runners()[sub] = std::move(runner); }

std::function<int()> runner_for(const CLI::App* sub) {
  const auto it = runners().find(sub);
  return it == runners().end() ? std::function<int()>() : it->second;
}

namespace {

constexpr const char* kTimeUnitHelp =
    ": auto (seconds unless implausible, then the one plausible unit, with a warning), s, ms, "
    "us or ns; stamps are converted to seconds";

// The shared --time-unit of each subcommand with prefixed inputs; the shared_ptrs keep the
// storage CLI11 writes into alive for the program's life.
const std::string* shared_time_unit(CLI::App* sub) {
  static std::map<const CLI::App*, std::shared_ptr<std::string>> map;
  std::shared_ptr<std::string>& unit = map[sub];
  if (!unit) {
    unit = std::make_shared<std::string>("auto");
    sub->add_option("--time-unit", *unit,
                    std::string("Unit of the stamps of every input without its own "
                                "--<input>-time-unit") +
                        kTimeUnitHelp)
        ->check(CLI::IsMember({"auto", "s", "ms", "us", "ns"}))
        ->default_val("auto");
  }
  return unit.get();
}

}  // namespace

void add_pose_format_options(CLI::App* sub, PoseInput* input, const std::string& prefix,
                             const std::string& what) {
  // Without a prefix the flag is --input-format: --format names the result format.
  const std::string fmt_flag = prefix.empty() ? "--input-format" : "--" + prefix + "-format";
  const std::string inv_flag = prefix.empty() ? "--invert" : "--invert-" + prefix;
  const std::string unit_flag = prefix.empty() ? "--time-unit" : "--" + prefix + "-time-unit";
  sub->add_option(fmt_flag, input->format,
                  "Layout of " + what +
                      ": auto (by column count), tum (t tx ty tz qx qy qz qw; also csv), "
                      "xyzquat (tx ty tz qx qy qz qw), kitti (3x4 rows), matrix (4x4 rows)")
      ->default_val("auto");
  sub->add_flag(inv_flag, input->invert,
                "Invert every pose of " + what +
                    " after reading (for logs stored as the "
                    "inverse transform)");
  sub->add_option(unit_flag, input->time_unit, "Unit of the stamps of " + what + kTimeUnitHelp)
      ->check(CLI::IsMember({"auto", "s", "ms", "us", "ns"}))
      ->default_val("auto");
  if (!prefix.empty()) input->shared_time_unit = shared_time_unit(sub);
  const std::string dash = prefix.empty() ? "--" : "--" + prefix + "-";
  sub->add_option(dash + "quaternion-order", input->quaternion_order,
                  "Column order of the quaternions of " + what +
                      " (7- and 8-column rows): xyzw (TUM, ROS) or wxyz")
      ->check(CLI::IsMember({"xyzw", "wxyz"}))
      ->default_val("xyzw");
  sub->add_flag(dash + "jpl", input->jpl,
                "The quaternions of " + what +
                    " are JPL (as ETH's target extractor and Kalibr write them): their rotation "
                    "is the transpose of the Hamilton one of the same numbers");
  input->frame_flag = dash + "frame";
  sub->add_option(input->frame_flag, input->frame,
                  "Read " + what +
                      " as `rostopic echo -p /tf` CSV and take the transform PARENT:CHILD "
                      "(T_PARENT_CHILD, stamped by header.stamp, ns)");
}

void add_bag_option(CLI::App* sub, std::string* bag, const std::vector<PoseInput*>& inputs,
                    const std::string& what) {
  sub->add_option("--bag", *bag,
                  "Read " + what +
                      " from this ROS 1 bag (format 2.0; chunks uncompressed, bz2 or lz4): each "
                      "is then a topic of geometry_msgs/PoseStamped, PoseWithCovarianceStamped, "
                      "TransformStamped or nav_msgs/Odometry (stamped by header.stamp), or "
                      "PARENT:CHILD, T_PARENT_CHILD from /tf and /tf_static (chained as tf2 "
                      "does: the other moving edges interpolated at the stamps of the one with "
                      "the fewest transforms)");
  for (PoseInput* input : inputs) input->bag = bag;
}

bool from_bag(const PoseInput& input) { return input.bag != nullptr && !input.bag->empty(); }

std::string input_name(const PoseInput& input) {
  return from_bag(input) ? *input.bag + " (" + input.path + ")" : input.path;
}

namespace {

// A bag's messages carry their own layout, stamps and frames: the file options would be
// silently ignored, so they are refused.
void check_bag_options(const PoseInput& input) {
  const std::string name = "--bag source " + input.path;
  if (input.format != "auto") throw InvalidArgument(name + ": a format does not apply to a bag");
  if (input.time_unit != "auto") {
    throw InvalidArgument(name + ": bag stamps are secs and nsecs; no time unit applies");
  }
  if (input.quaternion_order != "xyzw" || input.jpl) {
    throw InvalidArgument(name +
                          ": bag quaternions are Hamilton x y z w; no quaternion option "
                          "applies");
  }
  if (!input.frame.empty()) {
    throw InvalidArgument(name + ": " + input.frame_flag +
                          " is for rostopic CSV; in a bag the source itself is PARENT:CHILD");
  }
}

}  // namespace

io::PoseLog read_poses(const PoseInput& input, int min_poses) {
  io::ReadOptions opt;
  opt.invert = input.invert;
  opt.min_poses = min_poses;
  if (from_bag(input)) {
    check_bag_options(input);
    io::PoseLog log = io::read_rosbag_poses(*input.bag, input.path, opt);
    for (const std::string& w : log.warnings) warn(w);
    return log;
  }
  opt.format = io::parse_format_name(input.format);
  opt.quaternion_order = io::parse_quaternion_order(input.quaternion_order);
  opt.jpl = input.jpl;
  if (!input.frame.empty()) {
    if (input.path == "-") throw InvalidArgument(input.frame_flag + " needs a file, not '-'");
    const auto [parent, child] = io::parse_frame_pair(input.frame);
    io::PoseLog log = io::read_rostopic_tf_csv(input.path, parent, child, opt);
    for (const std::string& w : log.warnings) warn(w);
    return log;
  }
  if (input.path != "-" && io::is_rostopic_csv(input.path)) {
    throw InvalidArgument(input.path + ": `rostopic echo -p` CSV: choose the transform with " +
                          (input.frame_flag.empty() ? std::string("--frame") : input.frame_flag) +
                          " PARENT:CHILD");
  }
  const bool shared = input.time_unit == "auto" && input.shared_time_unit != nullptr;
  opt.time_unit = io::parse_time_unit_name(shared ? *input.shared_time_unit : input.time_unit);
  // "-" reads standard input (e.g. `cat log.csv | axxb stats -`) as it arrives, so an endless
  // or binary stream stops at its first bad line; messages name it <stdin>.
  io::PoseLog log;
  if (input.path == "-") {
    io::InputFile in(0, "<stdin>");
    log = io::read_pose_input(in, opt);
  } else {
    log = io::read_pose_file(input.path, opt);
  }
  for (const std::string& w : log.warnings) warn(w);
  return log;
}

namespace {

struct OutputFormat {
  std::string format = "json";
  std::string parent = "hand";
  std::string child = "eye";
  // easy_handeye's other two frames (the parent and child are --parent-frame / --child-frame).
  std::string robot_base = "base_link";
  std::string robot_effector = "tool0";
  std::string tracking_marker = "marker";
  std::string ns;  // easy_handeye's calibration namespace; empty: from the setup
};

// Keyed by the address of the --out string (see add_out_option); the shared_ptrs keep the
// storage CLI11 writes into alive for the program's life.
std::map<const std::string*, std::shared_ptr<OutputFormat>>& output_formats() {
  static std::map<const std::string*, std::shared_ptr<OutputFormat>> map;
  return map;
}

}  // namespace

CLI::Option* add_out_option(CLI::App* sub, std::string* out) {
  auto f = std::make_shared<OutputFormat>();
  output_formats()[out] = f;
  CLI::Option* opt = sub->add_option("-o,--out", *out,
                                     "Write the result to this file (atomically: a temporary "
                                     "file, then rename) instead of stdout");
  if (sub->get_option_no_throw("--format") == nullptr) {
    sub->add_option("--format", f->format,
                    "Result format: json; yaml (the JSON result rendered as YAML, same keys); "
                    "easy_handeye (its calibration YAML); ros2 (a `ros2 run tf2_ros "
                    "static_transform_publisher --x ..` command); ros1 (the positional "
                    "'x y z qx qy qz qw parent child' line; ros is an alias); urdf (a fixed "
                    "<joint>). All but json/yaml publish X = T_parent_child")
        ->check(CLI::IsMember({"json", "yaml", "easy_handeye", "ros2", "ros1", "ros", "urdf"}))
        ->default_val("json");
  }
  if (sub->get_option_no_throw("--parent-frame") == nullptr) {
    sub->add_option("--parent-frame", f->parent,
                    "Parent frame of X for --format ros1/ros2/urdf/easy_handeye (X = "
                    "T_parent_child; easy_handeye: robot_effector_frame, or robot_base_frame "
                    "for --setup eye-to-hand)")
        ->default_val("hand")
        ->check(frame_name());
  }
  if (sub->get_option_no_throw("--child-frame") == nullptr) {
    sub->add_option("--child-frame", f->child,
                    "Child frame of X (easy_handeye: tracking_base_frame, the camera)")
        ->default_val("eye")
        ->check(frame_name());
  }
  if (sub->get_option_no_throw("--robot-base-frame") == nullptr) {
    sub->add_option("--robot-base-frame", f->robot_base,
                    "easy_handeye: robot_base_frame (eye-in-hand; for eye-to-hand it is "
                    "--parent-frame)")
        ->default_val("base_link")
        ->check(frame_name());
    sub->add_option("--robot-effector-frame", f->robot_effector,
                    "easy_handeye: robot_effector_frame (eye-to-hand; for eye-in-hand it is "
                    "--parent-frame)")
        ->default_val("tool0")
        ->check(frame_name());
    sub->add_option("--tracking-marker-frame", f->tracking_marker,
                    "easy_handeye: tracking_marker_frame (the target or marker)")
        ->default_val("marker")
        ->check(frame_name());
    sub->add_option("--calibration-namespace", f->ns,
                    "easy_handeye: the calibration namespace (default "
                    "easy_handeye_eye_on_hand, or easy_handeye_eye_on_base for eye-to-hand)")
        ->check(frame_name());
  }
  return opt;
}

void check_output(const std::string& out) {
  if (out.empty() || out == "-") return;
  io::check_writable(out);
}

namespace {

bool is_std_stream(const std::string& path) { return path.empty() || path == "-"; }

// What a path refers to: the file (device, inode) when it exists, else the directory it would
// be created in plus its name, so two spellings of one new output still compare equal.
struct FileId {
  dev_t dev = 0;
  ino_t ino = 0;
  std::string new_name;  // empty: an existing file
  bool operator==(const FileId& o) const {
    return dev == o.dev && ino == o.ino && new_name == o.new_name;
  }
};

// Only regular files (and outputs still to be created) are compared: a terminal or /dev/null
// read and written in one run is no clobbering.
std::optional<FileId> file_id(const std::string& path, int std_fd, bool output) {
  struct stat st {};
  if (is_std_stream(path)) {
    if (::fstat(std_fd, &st) != 0 || !S_ISREG(st.st_mode)) return std::nullopt;
    return FileId{st.st_dev, st.st_ino, ""};
  }
  if (::stat(path.c_str(), &st) == 0) {
    if (!S_ISREG(st.st_mode)) return std::nullopt;
    return FileId{st.st_dev, st.st_ino, ""};
  }
  if (!output || errno != ENOENT) return std::nullopt;
  const std::size_t slash = path.find_last_of('/');
  const std::string dir = slash == std::string::npos ? "." : path.substr(0, slash + 1);
  const std::string name = slash == std::string::npos ? path : path.substr(slash + 1);
  if (name.empty() || ::stat(dir.c_str(), &st) != 0) return std::nullopt;
  return FileId{st.st_dev, st.st_ino, name};
}

std::string described(const FileArg& f, bool output) {
  const std::string std_name = output ? "<stdout>" : "<stdin>";
  return (is_std_stream(f.path) ? std_name : f.path) + " (" + f.option + ")";
}

}  // namespace

void check_files(const std::vector<FileArg>& inputs, const std::vector<FileArg>& outputs) {
  std::vector<std::pair<FileId, const FileArg*>> seen;
  for (const FileArg& in : inputs) {
    if (const auto id = file_id(in.path, STDIN_FILENO, false)) seen.emplace_back(*id, &in);
  }
  const std::size_t n_inputs = seen.size();
  for (const FileArg& out : outputs) {
    const auto id = file_id(out.path, STDOUT_FILENO, true);
    if (!id) continue;
    for (std::size_t k = 0; k < seen.size(); ++k) {
      if (!(seen[k].first == *id)) continue;
      const FileArg& other = *seen[k].second;
      throw InvalidArgument(described(out, true) + ": output is the same file as " +
                            (k < n_inputs ? "input " : "output ") +
                            described(other, k >= n_inputs) + "; writing it would destroy " +
                            (k < n_inputs ? "the input" : "the other output"));
    }
    seen.emplace_back(*id, &out);
  }
  for (const FileArg& out : outputs) check_output(out.path);
}

void write_stdout(const std::string& text) {
  errno = 0;
  const bool ok =
      std::fwrite(text.data(), 1, text.size(), stdout) == text.size() && std::fflush(stdout) == 0;
  if (!ok) {
    const int err = errno != 0 ? errno : EIO;
    std::clearerr(stdout);
    throw io::IoError("<stdout>", std::string("cannot write: ") + std::strerror(err));
  }
}

void reserve_standard_streams() {
  for (const int fd : {STDIN_FILENO, STDOUT_FILENO, STDERR_FILENO}) {
    if (::fcntl(fd, F_GETFD) != -1 || errno != EBADF) continue;
    const int flags = fd == STDERR_FILENO ? O_WRONLY : O_RDONLY;
    const int got = ::open("/dev/null", flags);
    if (got >= 0 && got != fd) {
      ::dup2(got, fd);
      ::close(got);
    }
  }
}

int finish_stdout(int status) {
  errno = 0;
  const bool flushed = std::fflush(stdout) == 0 && !std::ferror(stdout);
  int err = errno;
  // fclose reports a write error that only the final close detects (e.g. on NFS).
  errno = 0;
  const bool closed = std::fclose(stdout) == 0;
  if (err == 0) err = errno;
  if (flushed && closed) return status;
  if (status != kExitOk) return status;
  std::cerr << "axxb: error: <stdout>: cannot write: " << std::strerror(err != 0 ? err : EIO)
            << std::endl;
  return kExitBadInput;
}

namespace {

// Shortest round-trip form: the bound a message names is exactly the one checked.
std::string number_text(double x) {
  char buf[40];
  const std::to_chars_result r = std::to_chars(buf, buf + sizeof buf, x);
  return std::string(buf, r.ptr);
}

std::string range_text(double lo, double hi, bool open_low) {
  return std::string(open_low ? "(" : "[") + number_text(lo) + ", " + number_text(hi) + "]";
}

// The reason a value is refused (empty when it is accepted); `open_low`: lo itself is refused.
std::string range_reason(double x, double lo, double hi, bool open_low) {
  const bool ok = std::isfinite(x) && (open_low ? x > lo : x >= lo) && x <= hi;
  if (ok) return "";
  return "must be a finite number in " + range_text(lo, hi, open_low) + ", got " + number_text(x);
}

CLI::Validator number_validator(double lo, double hi, bool open_low) {
  return CLI::Validator(
      [lo, hi, open_low](std::string& text) -> std::string {
        // std::stod also throws for results that overflow or underflow (1e400, 1e-320).
        std::size_t used = 0;
        double x = 0;
        try {
          x = std::stod(text, &used);
        } catch (const std::exception&) {
          used = 0;
        }
        if (used == 0 || used != text.size()) {
          return "must be a finite number in " + range_text(lo, hi, open_low) + ", got '" + text +
                 "'";
        }
        return range_reason(x, lo, hi, open_low);
      },
      "NUMBER in " + range_text(lo, hi, open_low));
}

}  // namespace

CLI::Validator in_range(double lo, double hi) { return number_validator(lo, hi, false); }

CLI::Validator positive_up_to(double hi) { return number_validator(0, hi, true); }

CLI::Validator count_in(unsigned long long lo, unsigned long long hi) {
  const std::string range = "[" + std::to_string(lo) + ", " + std::to_string(hi) + "]";
  return CLI::Validator(
      [lo, hi, range](std::string& text) -> std::string {
        unsigned long long v = 0;
        const char* end = text.data() + text.size();
        const bool digits = !text.empty() && std::all_of(text.begin(), text.end(), [](char c) {
          return c >= '0' && c <= '9';
        });
        const auto r = std::from_chars(text.data(), end, v);
        if (!digits || r.ec != std::errc() || r.ptr != end || v < lo || v > hi) {
          return "must be an integer in " + range + ", got '" + text + "'";
        }
        return "";
      },
      "INTEGER in " + range);
}

CLI::Validator frame_name() {
  return CLI::Validator(
      [](std::string& text) -> std::string {
        const bool bad = text.empty() || std::any_of(text.begin(), text.end(), [](char c) {
                           const auto u = static_cast<unsigned char>(c);
                           return u <= 0x20 || u == 0x7f;
                         });
        if (!bad) return "";
        return "must be a non-empty frame name without spaces or control characters (it is one "
               "field of the 'x y z qx qy qz qw parent child' line)";
      },
      "FRAME");
}

void require_in_range(double x, double lo, double hi, const std::string& what) {
  const std::string reason = range_reason(x, lo, hi, false);
  if (!reason.empty()) throw InvalidArgument(what + ": " + reason);
}

void require_positive_up_to(double x, double hi, const std::string& what) {
  const std::string reason = range_reason(x, 0, hi, true);
  if (!reason.empty()) throw InvalidArgument(what + ": " + reason);
}

namespace {

// Every dump for output goes through here: file names come from the command line and need not
// be UTF-8, which plain dump() throws on (type_error 316) after the whole computation.
std::string dump_scalar(const Json& j) {
  return j.dump(-1, ' ', false, Json::error_handler_t::replace);
}

bool is_scalar_array(const Json& j) {
  if (!j.is_array()) return false;
  for (const Json& e : j) {
    if (e.is_structured()) return false;
  }
  return true;
}

// The keys a reader looks for first lead every result, in this order (the answer, then its
// evidence); the others follow in sorted order. Nested objects keep sorted order.
constexpr const char* kLeadingKeys[] = {"X", "time_offset", "time_offset_std", "verdict", "W"};

std::vector<std::string> key_order(const Json& j, bool top_level) {
  std::vector<std::string> keys;
  if (top_level) {
    for (const char* k : kLeadingKeys) {
      if (j.contains(k)) keys.emplace_back(k);
    }
  }
  for (auto it = j.begin(); it != j.end(); ++it) {
    if (std::find(keys.begin(), keys.end(), it.key()) == keys.end()) keys.push_back(it.key());
  }
  return keys;
}

// Like dump(2), but an array of scalars stays on one line, so a 6x6 matrix reads as 6 rows.
void dump_compact(const Json& j, int indent, std::string* out) {
  const std::string pad(static_cast<size_t>(indent), ' ');
  const std::string inner(static_cast<size_t>(indent + 2), ' ');
  if (j.is_object() && !j.empty()) {
    *out += "{\n";
    size_t k = 0;
    for (const std::string& key : key_order(j, indent == 0)) {
      *out += inner + dump_scalar(Json(key)) + ": ";
      dump_compact(j.at(key), indent + 2, out);
      *out += ++k < j.size() ? ",\n" : "\n";
    }
    *out += pad + "}";
  } else if (j.is_array() && !j.empty() && !is_scalar_array(j)) {
    *out += "[\n";
    for (size_t k = 0; k < j.size(); ++k) {
      *out += inner;
      dump_compact(j[k], indent + 2, out);
      *out += k + 1 < j.size() ? ",\n" : "\n";
    }
    *out += pad + "]";
  } else if (j.is_array()) {
    *out += "[";
    for (size_t k = 0; k < j.size(); ++k) {
      if (k > 0) *out += ", ";
      *out += dump_scalar(j[k]);
    }
    *out += "]";
  } else {
    *out += dump_scalar(j);
  }
}

}  // namespace

std::string json_text(const Json& j) {
  // Json prints doubles in the shortest form that reads back exactly (<= 17 digits).
  std::string text;
  dump_compact(j, 0, &text);
  text += "\n";
  return text;
}

namespace {

std::string yaml_scalar(const Json& j) {
  // JSON scalars are valid YAML flow scalars (double-quoted strings, true/false, null, numbers).
  return dump_scalar(j);
}

// Plain identifiers stay bare (easy_handeye style); anything else is double-quoted.
std::string yaml_key(const std::string& key) {
  bool plain = !key.empty() && (std::isalpha(static_cast<unsigned char>(key[0])) || key[0] == '_');
  for (const char c : key)
    plain = plain && (std::isalnum(static_cast<unsigned char>(c)) || c == '_');
  return plain ? key : dump_scalar(Json(key));
}

void dump_yaml(const Json& j, int indent, std::string* out);

void dump_yaml_value(const Json& v, int indent, std::string* out) {
  if (v.is_object() && !v.empty()) {
    *out += "\n";
    dump_yaml(v, indent + 2, out);
  } else if (v.is_array() && !v.empty() && !is_scalar_array(v)) {
    *out += "\n";
    const std::string pad(static_cast<size_t>(indent + 2), ' ');
    for (const Json& e : v) {
      *out += pad + "-";
      if (e.is_object() && !e.empty()) {
        // "- key: value" with the following keys aligned under the first.
        std::string sub;
        dump_yaml(e, indent + 4, &sub);
        *out += " " + sub.substr(static_cast<size_t>(indent + 4));
      } else {
        *out += " ";
        dump_yaml_value(e, indent + 2, out);
        if (out->back() != '\n') *out += "\n";
      }
    }
  } else if (v.is_array()) {
    *out += "[";
    for (size_t k = 0; k < v.size(); ++k) *out += (k ? ", " : "") + yaml_scalar(v[k]);
    *out += "]\n";
  } else if (v.is_object()) {
    *out += "{}\n";
  } else {
    *out += yaml_scalar(v) + "\n";
  }
}

void dump_yaml(const Json& j, int indent, std::string* out) {
  const std::string pad(static_cast<size_t>(indent), ' ');
  for (const std::string& key : key_order(j, indent == 0)) {
    *out += pad + yaml_key(key) + ":";
    const Json& v = j.at(key);
    if (!v.is_structured() || (v.is_array() && is_scalar_array(v)) || v.empty()) *out += " ";
    dump_yaml_value(v, indent, out);
  }
}

}  // namespace

std::string yaml_text(const Json& j) {
  if (!j.is_object()) return yaml_scalar(j) + "\n";
  std::string out;
  dump_yaml(j, 0, &out);
  return out;
}

namespace {

// The "X" pose of a result: translation and quaternion (x y z w) as JSON numbers, and the matrix.
struct PoseFields {
  std::vector<Json> t, q;
  Eigen::Matrix3d R;
};

PoseFields pose_fields(const Json& j, const std::string& format) {
  if (!j.is_object() || !j.contains("X") || !j["X"].contains("translation") ||
      !j["X"].contains("quaternion_xyzw") || !j["X"].contains("matrix")) {
    throw InvalidArgument("--format " + format +
                          " needs a result with an \"X\" pose; this one has none");
  }
  PoseFields f;
  for (const Json& x : j["X"]["translation"]) f.t.push_back(x);
  for (const Json& x : j["X"]["quaternion_xyzw"]) f.q.push_back(x);
  f.R = pose_from_json(j["X"]).rotation();
  return f;
}

// The setup a result was computed for (its "setup" key; eye-in-hand when absent).
bool eye_on_hand(const Json& j) {
  return !(j.is_object() && j.contains("setup") && j["setup"] == "eye-to-hand");
}

}  // namespace

std::string ros_line(const Json& j, const std::string& parent, const std::string& child) {
  const PoseFields f = pose_fields(j, "ros1");
  std::string line;
  for (const Json& x : f.t) line += dump_scalar(x) + " ";
  for (const Json& x : f.q) line += dump_scalar(x) + " ";
  return line + parent + " " + child + "\n";
}

std::string ros2_command(const Json& j, const std::string& parent, const std::string& child) {
  const PoseFields f = pose_fields(j, "ros2");
  static const char* const kNames[] = {"--x", "--y", "--z", "--qx", "--qy", "--qz", "--qw"};
  std::string line = "ros2 run tf2_ros static_transform_publisher";
  for (int k = 0; k < 7; ++k) {
    line += std::string(" ") + kNames[k] + " " + dump_scalar(k < 3 ? f.t[k] : f.q[k - 3]);
  }
  return line + " --frame-id " + parent + " --child-frame-id " + child + "\n";
}

Eigen::Vector3d urdf_rpy(const Eigen::Matrix3d& R) {
  // R = Rz(yaw) Ry(pitch) Rx(roll): R(2,0) = -sin(pitch), R(2,1) / R(2,2) = tan(roll),
  // R(1,0) / R(0,0) = tan(yaw). cos(pitch) from the first column keeps atan2 accurate near
  // +-90 deg, where roll and yaw only fix their difference (or sum): then roll = 0 and yaw takes
  // it all, read from the second column.
  constexpr double kGimbalCos = 1e-12;  // cos(pitch) below this: roll and yaw not separable
  const double cp = std::hypot(R(0, 0), R(1, 0));
  const double pitch = std::atan2(-R(2, 0), cp);
  if (cp < kGimbalCos) return {0, pitch, std::atan2(-R(0, 1), R(1, 1))};
  return {std::atan2(R(2, 1), R(2, 2)), pitch, std::atan2(R(1, 0), R(0, 0))};
}

std::string urdf_joint(const Json& j, const std::string& parent, const std::string& child) {
  const PoseFields f = pose_fields(j, "urdf");
  const Eigen::Vector3d rpy = urdf_rpy(f.R);
  auto three = [](const Json& a, const Json& b, const Json& c) {
    return dump_scalar(a) + " " + dump_scalar(b) + " " + dump_scalar(c);
  };
  return "<joint name=\"" + parent + "_to_" + child + "\" type=\"fixed\">\n  <parent link=\"" +
         parent + "\"/>\n  <child link=\"" + child + "\"/>\n  <origin xyz=\"" +
         three(f.t[0], f.t[1], f.t[2]) + "\" rpy=\"" +
         three(Json(rpy.x()), Json(rpy.y()), Json(rpy.z())) + "\"/>\n</joint>\n";
}

namespace {

// easy_handeye's calibration file: the keys of HandeyeCalibration.to_dict and
// HandeyeCalibrationParameters (IFL-CAMP/easy_handeye,
// easy_handeye/src/easy_handeye/handeye_calibration.py). Its transformation is
// robot_effector_frame -> tracking_base_frame (eye on hand) or robot_base_frame ->
// tracking_base_frame (eye on base), i.e. X in both axxb setups.
std::string easy_handeye_yaml(const Json& j, const OutputFormat& o) {
  const PoseFields f = pose_fields(j, "easy_handeye");
  const bool on_hand = eye_on_hand(j);
  Json p;
  p["eye_on_hand"] = on_hand;
  p["namespace"] = !o.ns.empty() ? o.ns
                   : on_hand     ? "easy_handeye_eye_on_hand"
                                 : "easy_handeye_eye_on_base";
  p["move_group"] = "manipulator";  // easy_handeye's defaults; axxb does not use MoveIt
  p["move_group_namespace"] = "/";
  p["robot_base_frame"] = on_hand ? o.robot_base : o.parent;
  p["robot_effector_frame"] = on_hand ? o.parent : o.robot_effector;
  p["tracking_base_frame"] = o.child;
  p["tracking_marker_frame"] = o.tracking_marker;
  Json t;
  static const char* const kKeys[] = {"x", "y", "z", "qx", "qy", "qz", "qw"};
  for (int k = 0; k < 7; ++k) t[kKeys[k]] = k < 3 ? f.t[k] : f.q[k - 3];
  Json out;
  out["parameters"] = p;
  out["transformation"] = t;
  return yaml_text(out);
}

}  // namespace

void write_json_output(const Json& j, const std::string& out) {
  const auto it = output_formats().find(&out);
  const OutputFormat f = it == output_formats().end() ? OutputFormat{} : *it->second;
  if (f.format == "ros") {
    warn(
        "--format ros is --format ros1 (the positional static_transform_publisher line, "
        "deprecated in ROS 2); use --format ros2 for ROS 2");
  }
  std::string text;
  if (f.format == "yaml") {
    text = yaml_text(j);
  } else if (f.format == "ros" || f.format == "ros1") {
    text = ros_line(j, f.parent, f.child);
  } else if (f.format == "ros2") {
    text = ros2_command(j, f.parent, f.child);
  } else if (f.format == "urdf") {
    text = urdf_joint(j, f.parent, f.child);
  } else if (f.format == "easy_handeye") {
    text = easy_handeye_yaml(j, f);
  } else {
    text = json_text(j);
  }
  if (out.empty() || out == "-") {
    write_stdout(text);
    return;
  }
  io::write_file_atomic(out, text);
}

lie::Se3d pose_from_json(const Json& j) {
  const Json& m = j.is_object() && j.contains("matrix") ? j["matrix"] : j;
  if (!m.is_array() || m.size() != 4) {
    throw InvalidArgument("pose JSON: \"matrix\" must be a 4x4 nested array");
  }
  Eigen::Matrix4d M;
  for (int r = 0; r < 4; ++r) {
    if (!m[r].is_array() || m[r].size() != 4) {
      throw InvalidArgument("pose JSON: \"matrix\" row " + std::to_string(r) +
                            " must hold 4 numbers");
    }
    for (int c = 0; c < 4; ++c) {
      if (!m[r][c].is_number()) {
        throw InvalidArgument("pose JSON: \"matrix\" entry (" + std::to_string(r) + ", " +
                              std::to_string(c) + ") is not a number");
      }
      M(r, c) = m[r][c].get<double>();
    }
  }
  return lie::Se3d::from_matrix(M);
}

invariants::PoseStream stamped_stream(const io::PoseLog& log, const std::string& path) {
  return stamped_stream(io::PoseLog(log), path);
}

invariants::PoseStream stamped_stream(io::PoseLog&& log, const std::string& path) {
  if (!log.has_stamps) {
    throw InvalidArgument(path +
                          ": the log has no timestamps (use the TUM layout t tx ty tz qx "
                          "qy qz qw, or CSV with the same 8 columns)");
  }
  if (log.poses.size() < 2) throw InvalidArgument(path + ": need at least 2 stamped poses");
  invariants::PoseStream s;
  s.t = std::move(log.stamps);
  s.pose = std::move(log.poses);
  log.lines = {};  // the stream alone is kept: the source lines are not needed after this
  return s;
}

}  // namespace axxb::cli
