// Pose-log parsing and formatting. The parser reads the file once into memory and walks it with
// pointers; numbers go through std::from_chars (locale-independent, no allocation), so a
// 1e6-line log parses in well under a second (bench/ measures it).
#include "axxb/io/pose_io.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstring>
#include <numeric>
#include <sstream>
#include <string_view>
#include <system_error>

#include "axxb/io/file.h"
#include "axxb/io/rigid.h"

namespace axxb::io {

namespace {

std::string make_what(const std::string& file, int line, const std::string& reason) {
  if (line > 0) return file + ":" + std::to_string(line) + ": " + reason;
  return file + ": " + reason;
}

// Numbers in messages: %g-style with enough digits to tell the values apart.
std::string num(double x) {
  std::ostringstream s;
  s.precision(6);
  s << x;
  return s.str();
}

std::string full(double x) {
  char buf[40];
  const std::to_chars_result r = std::to_chars(buf, buf + sizeof buf, x);
  return std::string(buf, r.ptr);
}

bool is_blank(char c) { return c == ' ' || c == '\t'; }

// Text from the input quoted in a message, with control bytes (and NUL, which would cut what()
// short: fuzzing found it) written as \xNN so that a message never carries raw terminal bytes.
std::string printable(std::string_view s) {
  std::string out;
  out.reserve(s.size());
  for (const char ch : s) {
    const auto c = static_cast<unsigned char>(ch);
    if (c < 0x20 || c == 0x7f) {
      static const char* hex = "0123456789abcdef";
      out += "\\x";
      out += hex[c >> 4];
      out += hex[c & 15];
    } else {
      out += ch;
    }
  }
  return out;
}

// The most columns a supported row has; longer rows are counted but not stored.
constexpr int kMaxColumns = 16;

// The largest magnitude of a number in a pose file (see scan_row and axxb/io/rigid.h).
constexpr double kMaxMagnitude = kMaxPoseMagnitude;

struct Row {
  double v[kMaxColumns];
  int columns = 0;
};

enum class Scan { kData, kNotNumeric };

// Splits one line (without its line end) into numbers. Separators are runs of blanks holding
// at most one comma. Returns kNotNumeric when the FIRST field is not a number (the line may be
// a header); throws for every other defect.
Scan scan_row(const char* s, const char* e, const std::string& file, int line, Row* row,
              std::string* first_field) {
  row->columns = 0;
  bool expect_field = true;  // at the start, and right after a comma
  bool after_comma = false;
  while (true) {
    while (s < e && is_blank(*s)) ++s;
    if (s == e) {
      if (after_comma) throw ParseError(file, line, "empty field after the last comma");
      return Scan::kData;
    }
    if (*s == ',') {
      if (expect_field) {
        throw ParseError(file, line, "empty field in column " + std::to_string(row->columns + 1));
      }
      expect_field = true;
      after_comma = true;
      ++s;
      continue;
    }
    const char* t = s;
    while (s < e && !is_blank(*s) && *s != ',') ++s;
    const std::string_view tok(t, static_cast<size_t>(s - t));
    const char* first = t;
    // from_chars rejects a leading '+', which printf("%+g") and some loggers write.
    if (first < s && *first == '+' && first + 1 < s && first[1] != '-' && first[1] != '+') ++first;
    double x = 0;
    const std::from_chars_result r = std::from_chars(first, s, x);
    const int col = row->columns + 1;
    if (r.ec == std::errc::result_out_of_range && r.ptr == s) {
      throw ParseError(file, line,
                       "'" + printable(tok) + "' in column " + std::to_string(col) +
                           " is out of the range of a double");
    }
    if (r.ec != std::errc() || r.ptr != s) {
      if (row->columns == 0) {
        *first_field = printable(tok);
        return Scan::kNotNumeric;
      }
      throw ParseError(
          file, line,
          "'" + printable(tok) + "' in column " + std::to_string(col) + " is not a number");
    }
    if (!std::isfinite(x)) {
      throw ParseError(file, line,
                       "column " + std::to_string(col) + " is '" + std::string(tok) +
                           "': NaN and infinite values are not allowed");
    }
    // Finite is not enough: inverting a pose (-R^T t) or forming a motion P_i^-1 P_j sums
    // products of entries, which overflow to inf for entries near the double range (fuzzing found
    // 1.7e308 translations that --invert turned into inf). No pose log needs more than 1e150
    // (stamps in nanoseconds are ~1e18), and below it every such sum and |t|^2 stays finite.
    if (std::abs(x) > kMaxMagnitude) {
      throw ParseError(file, line,
                       "'" + printable(tok) + "' in column " + std::to_string(col) +
                           " is too large (|x| > 1e150: poses made of it would overflow)");
    }
    if (row->columns < kMaxColumns) row->v[row->columns] = x;
    ++row->columns;
    expect_field = false;
    after_comma = false;
  }
}

PoseFormat format_for_columns(int columns) {
  switch (columns) {
    case 16:
      return PoseFormat::kMatrix16;
    case 12:
      return PoseFormat::kKitti12;
    case 7:
      return PoseFormat::kXyzQuat7;
    case 8:
      return PoseFormat::kTum8;
    default:
      return PoseFormat::kAuto;
  }
}

// Running state of the repairs that are reported once per file.
struct Repairs {
  int quaternions_normalized = 0;
  double max_quaternion_dev = 0;
  int matrices_projected = 0;
  double max_matrix_dev = 0;
};

// The checks and repairs are axxb/io/rigid.h's, shared with the Python module.
lie::Se3d quaternion_pose(const double* v, const std::string& file, int line,
                          const ReadOptions& opt, Repairs* rep) {
  // Columns: tx ty tz qx qy qz qw (Hamilton, x y z w; Eigen's constructor takes w first).
  double dev = 0;
  try {
    const lie::Se3d H =
        rigid_from_quaternion(Eigen::Vector3d(v[0], v[1], v[2]),
                              Eigen::Quaterniond(v[6], v[3], v[4], v[5]), "",
                              opt.quaternion_reject_tolerance, &dev);
    if (dev > opt.quaternion_warn_tolerance) {
      ++rep->quaternions_normalized;
      rep->max_quaternion_dev = std::max(rep->max_quaternion_dev, dev);
    }
    return H;
  } catch (const InvalidArgument& e) {
    throw ParseError(file, line, e.what());
  }
}

lie::Se3d matrix_pose(const double* v, int columns, const std::string& file, int line,
                      const ReadOptions& opt, Repairs* rep) {
  Eigen::Matrix4d M = Eigen::Matrix4d::Identity();
  for (int i = 0; i < columns / 4; ++i) {
    for (int j = 0; j < 4; ++j) M(i, j) = v[4 * i + j];
  }
  double dev = 0;
  try {
    const lie::Se3d H = rigid_from_matrix(M, "", opt.matrix_reject_tolerance, &dev);
    if (dev > opt.matrix_warn_tolerance) {
      ++rep->matrices_projected;
      rep->max_matrix_dev = std::max(rep->max_matrix_dev, dev);
    }
    return H;
  } catch (const InvalidArgument& e) {
    throw ParseError(file, line, e.what());
  }
}

std::string columns_expected() {
  return "expected 7 (tx ty tz qx qy qz qw), 8 (t tx ty tz qx qy qz qw), 12 (3x4 matrix rows, "
         "KITTI) or 16 (4x4 matrix)";
}

}  // namespace

ParseError::ParseError(std::string file, int line, std::string reason)
    : InvalidArgument(make_what(file, line, reason)),
      file_(std::move(file)),
      line_(line),
      reason_(std::move(reason)) {}

const char* format_name(PoseFormat format) {
  switch (format) {
    case PoseFormat::kAuto:
      return "auto";
    case PoseFormat::kMatrix16:
      return "matrix";
    case PoseFormat::kKitti12:
      return "kitti";
    case PoseFormat::kXyzQuat7:
      return "xyzquat";
    case PoseFormat::kTum8:
      return "tum";
  }
  return "auto";
}

PoseFormat parse_format_name(const std::string& name) {
  std::string n = name;
  std::transform(n.begin(), n.end(), n.begin(), [](unsigned char c) { return std::tolower(c); });
  if (n == "auto") return PoseFormat::kAuto;
  if (n == "matrix" || n == "matrix16" || n == "4x4") return PoseFormat::kMatrix16;
  if (n == "kitti" || n == "kitti12" || n == "3x4") return PoseFormat::kKitti12;
  if (n == "xyzquat" || n == "pose7") return PoseFormat::kXyzQuat7;
  if (n == "tum" || n == "tum8" || n == "csv") return PoseFormat::kTum8;
  throw InvalidArgument("unknown pose format '" + printable(name) +
                        "': use auto, tum (or csv), xyzquat, kitti or matrix");
}

int format_columns(PoseFormat format) {
  switch (format) {
    case PoseFormat::kMatrix16:
      return 16;
    case PoseFormat::kKitti12:
      return 12;
    case PoseFormat::kXyzQuat7:
      return 7;
    case PoseFormat::kTum8:
      return 8;
    case PoseFormat::kAuto:
      return 0;
  }
  return 0;
}

PoseLog parse_pose_text(std::string_view text, const std::string& name, const ReadOptions& opt) {
  PoseLog log;
  log.format = opt.format;
  int want_columns = format_columns(opt.format);
  int first_data_line = 0;
  int header_line = 0;
  bool saw_nonblank = false;
  Repairs rep;

  // Reserve by the line count so a 1e6-line file does not reallocate.
  const size_t approx_lines = static_cast<size_t>(std::count(text.begin(), text.end(), '\n')) + 1;
  log.poses.reserve(approx_lines);
  log.lines.reserve(approx_lines);

  const char* p = text.data();
  const char* const end = p + text.size();
  int line = 0;
  Row row;
  std::string first_field;
  while (p < end) {
    ++line;
    const char* nl = static_cast<const char*>(std::memchr(p, '\n', static_cast<size_t>(end - p)));
    const char* e = nl ? nl : end;
    const char* next = nl ? nl + 1 : end;
    if (e > p && e[-1] == '\r') --e;  // CRLF
    const char* s = p;
    p = next;
    while (s < e && is_blank(*s)) ++s;
    if (s == e) continue;
    saw_nonblank = true;
    if (*s == '#') continue;
    if (std::memchr(s, '\0', static_cast<size_t>(e - s)) != nullptr) {
      throw ParseError(name, line, "binary data (a NUL byte): not a text pose file");
    }
    if (scan_row(s, e, name, line, &row, &first_field) == Scan::kNotNumeric) {
      if (first_data_line == 0 && header_line == 0) {
        header_line = line;  // the one header line allowed
        continue;
      }
      std::string why = "'" + first_field + "' in column 1 is not a number";
      if (header_line > 0 && first_data_line == 0) {
        why +=
            " (only one header line is allowed; line " + std::to_string(header_line) + " was one)";
      }
      throw ParseError(name, line, why);
    }
    if (first_data_line == 0) {
      first_data_line = line;
      if (want_columns == 0) {
        log.format = format_for_columns(row.columns);
        if (log.format == PoseFormat::kAuto) {
          throw ParseError(name, line,
                           std::to_string(row.columns) + " columns; " + columns_expected());
        }
        want_columns = row.columns;
      } else if (row.columns != want_columns) {
        throw ParseError(name, line,
                         std::to_string(row.columns) + " columns, but format " +
                             format_name(opt.format) + " has " + std::to_string(want_columns));
      }
    } else if (row.columns != want_columns) {
      throw ParseError(name, line,
                       std::to_string(row.columns) + " columns, but the first data row (line " +
                           std::to_string(first_data_line) + ") has " +
                           std::to_string(want_columns) + ": mixed column counts");
    }
    switch (log.format) {
      case PoseFormat::kTum8:
        log.stamps.push_back(row.v[0]);
        log.poses.push_back(quaternion_pose(row.v + 1, name, line, opt, &rep));
        break;
      case PoseFormat::kXyzQuat7:
        log.poses.push_back(quaternion_pose(row.v, name, line, opt, &rep));
        break;
      case PoseFormat::kKitti12:
      case PoseFormat::kMatrix16:
        log.poses.push_back(matrix_pose(row.v, row.columns, name, line, opt, &rep));
        break;
      case PoseFormat::kAuto:
        break;
    }
    log.lines.push_back(line);
  }

  if (log.poses.empty()) {
    std::string why = "no poses";
    if (text.empty()) {
      why += " (empty file)";
    } else if (header_line > 0) {
      why += " (only a header line at line " + std::to_string(header_line) + ")";
    } else if (saw_nonblank) {
      why += " (only comments)";
    } else {
      why += " (only blank lines)";
    }
    throw ParseError(name, 0, why);
  }

  if (rep.quaternions_normalized > 0) {
    log.warnings.push_back(name + ": " + std::to_string(rep.quaternions_normalized) +
                           " quaternion(s) off unit length by up to " +
                           num(rep.max_quaternion_dev) + " (< " +
                           num(100 * opt.quaternion_reject_tolerance) + "%) were normalized");
  }
  if (rep.matrices_projected > 0) {
    log.warnings.push_back(name + ": " + std::to_string(rep.matrices_projected) +
                           " rotation matri(x/ces) off orthonormal by up to |R^T R - I|_F = " +
                           num(rep.max_matrix_dev) + " were projected onto SO(3)");
  }

  log.has_stamps = log.format == PoseFormat::kTum8;
  if (log.has_stamps) {
    const size_t n = log.stamps.size();
    int descents = 0;
    for (size_t i = 1; i < n; ++i) {
      if (log.stamps[i] < log.stamps[i - 1]) {
        if (!opt.repair_stamps) {
          throw ParseError(name, log.lines[i],
                           "stamp " + full(log.stamps[i]) + " is earlier than the previous row's " +
                               full(log.stamps[i - 1]) + " (line " +
                               std::to_string(log.lines[i - 1]) + "): rows not in time order");
        }
        ++descents;
      }
    }
    if (descents > 0) {
      std::vector<size_t> order(n);
      std::iota(order.begin(), order.end(), size_t{0});
      std::stable_sort(order.begin(), order.end(),
                       [&](size_t a, size_t b) { return log.stamps[a] < log.stamps[b]; });
      std::vector<double> st(n);
      std::vector<lie::Se3d> po(n);
      std::vector<int> li(n);
      for (size_t k = 0; k < n; ++k) {
        st[k] = log.stamps[order[k]];
        po[k] = log.poses[order[k]];
        li[k] = log.lines[order[k]];
      }
      log.stamps.swap(st);
      log.poses.swap(po);
      log.lines.swap(li);
      log.warnings.push_back(name + ": " + std::to_string(descents) +
                             " row(s) had a stamp earlier than the row before; rows were sorted "
                             "by time");
    }
    // Exact duplicates only: two rows at the same instant cannot both be interpolated, while
    // near-equal stamps are legitimate high-rate samples.
    size_t kept = 1;
    int dropped = 0;
    for (size_t i = 1; i < n; ++i) {
      if (log.stamps[i] == log.stamps[kept - 1]) {
        if (!opt.repair_stamps) {
          throw ParseError(name, log.lines[i],
                           "stamp " + full(log.stamps[i]) + " repeats the stamp of line " +
                               std::to_string(log.lines[kept - 1]));
        }
        ++dropped;
        continue;
      }
      log.stamps[kept] = log.stamps[i];
      log.poses[kept] = log.poses[i];
      log.lines[kept] = log.lines[i];
      ++kept;
    }
    if (dropped > 0) {
      log.stamps.resize(kept);
      log.poses.resize(kept);
      log.lines.resize(kept);
      log.warnings.push_back(name + ": " + std::to_string(dropped) +
                             " row(s) repeated an earlier row's stamp exactly and were dropped "
                             "(the first row of each stamp is kept)");
    }
  }

  const int min_poses = std::max(1, opt.min_poses);
  if (static_cast<int>(log.poses.size()) < min_poses) {
    throw ParseError(name, 0,
                     "too few poses: " + std::to_string(log.poses.size()) + ", at least " +
                         std::to_string(min_poses) + " needed");
  }
  if (opt.invert) {
    for (lie::Se3d& H : log.poses) H = H.inverse();
  }
  return log;
}

PoseLog read_pose_file(const std::string& path, const ReadOptions& options) {
  try {
    const MappedFile file(path);
    return parse_pose_text(file.view(), path, options);
  } catch (const IoError& e) {
    // Keep the "FILE: reason" shape of every reader error.
    const std::string what = e.what();
    throw ParseError(path, 0, what.substr(std::min(what.size(), path.size() + 2)));
  }
}

std::string format_pose_line(const lie::Se3d& pose, PoseFormat format, double stamp) {
  std::string out;
  out.reserve(320);
  char buf[40];
  auto put = [&](double x) {
    if (!out.empty()) out += ' ';
    // Shortest text that reads back as the same double (at most 17 significant digits).
    const std::to_chars_result r = std::to_chars(buf, buf + sizeof buf, x);
    out.append(buf, r.ptr);
  };
  const Eigen::Matrix3d& R = pose.rotation();
  const Eigen::Vector3d& t = pose.translation();
  switch (format) {
    case PoseFormat::kAuto:
    case PoseFormat::kTum8:
      put(stamp);
      [[fallthrough]];
    case PoseFormat::kXyzQuat7: {
      const Eigen::Quaterniond q = pose.so3().quaternion();
      put(t.x());
      put(t.y());
      put(t.z());
      put(q.x());
      put(q.y());
      put(q.z());
      put(q.w());
      break;
    }
    case PoseFormat::kKitti12:
    case PoseFormat::kMatrix16:
      for (int i = 0; i < 3; ++i) {
        for (int j = 0; j < 3; ++j) put(R(i, j));
        put(t(i));
      }
      if (format == PoseFormat::kMatrix16) {
        put(0.0);
        put(0.0);
        put(0.0);
        put(1.0);
      }
      break;
  }
  return out;
}

std::string format_pose_text(const std::vector<lie::Se3d>& poses, const std::vector<double>& stamps,
                             PoseFormat format, const std::vector<std::string>& comments) {
  const bool stamped = format == PoseFormat::kTum8 || format == PoseFormat::kAuto;
  if (stamped && stamps.size() != poses.size()) {
    throw InvalidArgument("format_pose_text: " + std::to_string(poses.size()) + " poses but " +
                          std::to_string(stamps.size()) +
                          " stamps (the tum format needs one each)");
  }
  std::string out;
  out.reserve(poses.size() * (format_columns(format) + 1) * 20 + 64);
  for (const std::string& c : comments) {
    out += "# ";
    out += c;
    out += '\n';
  }
  for (size_t i = 0; i < poses.size(); ++i) {
    out += format_pose_line(poses[i], format, stamped ? stamps[i] : 0.0);
    out += '\n';
  }
  return out;
}

void write_pose_file(const std::string& path, const std::vector<lie::Se3d>& poses,
                     const std::vector<double>& stamps, PoseFormat format,
                     const std::vector<std::string>& comments) {
  write_file_atomic(path, format_pose_text(poses, stamps, format, comments));
}

}  // namespace axxb::io
