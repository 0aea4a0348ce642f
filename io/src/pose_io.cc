// Pose-log parsing and formatting. The parser reads its input in 1 MiB chunks with read(2) and
// parses each complete line as it arrives (so a bad or endless input stops at its first bad
// line); numbers go through std::from_chars (locale-independent, no allocation), so a 1e6-line
// log parses in well under a second (bench/ measures it).
#include "axxb/io/pose_io.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstring>
#include <memory>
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

// Quoted input in messages is cut to this many bytes: enough for any number, header word or
// format name, while a 1 MB garbage token still gives a one-line message.
constexpr size_t kMaxQuotedBytes = 40;

// A pose line holds at most 16 numbers (~400 bytes); 4 MiB leaves room for any padding and
// for a long garbage token to be reported as such, and bounds what one line can make the
// streaming reader hold (/dev/zero or an endless line would otherwise fill the memory).
constexpr size_t kMaxLineBytes = size_t{1} << 22;

// Bytes asked of read(2) at a time: large enough that a 1.8M-line log takes ~200 calls.
constexpr size_t kReadChunk = size_t{1} << 20;

// The UTF-8 byte-order mark some Windows editors put at the start of a text file.
constexpr std::string_view kUtf8Bom = "\xEF\xBB\xBF";

std::string quoted(std::string_view tok) {
  if (tok.size() <= kMaxQuotedBytes) return "'" + printable(tok) + "'";
  size_t cut = kMaxQuotedBytes;
  // Never split a UTF-8 sequence: back off over continuation bytes (10xxxxxx).
  while (cut > 0 && (static_cast<unsigned char>(tok[cut]) & 0xC0) == 0x80) --cut;
  return "'" + printable(tok.substr(0, cut)) + "...' (" + std::to_string(tok.size()) + " bytes)";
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
      throw ParseError(
          file, line,
          quoted(tok) + " in column " + std::to_string(col) + " is out of the range of a double");
    }
    if (r.ec != std::errc() || r.ptr != s) {
      if (row->columns == 0) {
        *first_field = quoted(tok);
        return Scan::kNotNumeric;
      }
      throw ParseError(file, line,
                       quoted(tok) + " in column " + std::to_string(col) + " is not a number");
    }
    if (!std::isfinite(x)) {
      throw ParseError(file, line,
                       "column " + std::to_string(col) + " is " + quoted(tok) +
                           ": NaN and infinite values are not allowed");
    }
    // Finite is not enough: inverting a pose (-R^T t) or forming a motion P_i^-1 P_j sums
    // products of entries, which overflow to inf for entries near the double range (fuzzing found
    // 1.7e308 translations that --invert turned into inf). No pose log needs more than 1e150
    // (stamps in nanoseconds are ~1e18), and below it every such sum and |t|^2 stays finite.
    if (std::abs(x) > kMaxMagnitude) {
      throw ParseError(file, line,
                       quoted(tok) + " in column " + std::to_string(col) +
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
  // Columns: tx ty tz then the quaternion in opt.quaternion_order (default x y z w, Hamilton;
  // Eigen's constructor takes w first). JPL numbers are the conjugate of the Hamilton ones.
  const bool wxyz = opt.quaternion_order == QuaternionOrder::kWxyz;
  const double w = wxyz ? v[3] : v[6];
  const double* xyz = wxyz ? v + 4 : v + 3;
  const double sign = opt.jpl ? -1.0 : 1.0;
  double dev = 0;
  try {
    const lie::Se3d H =
        rigid_from_quaternion(Eigen::Vector3d(v[0], v[1], v[2]),
                              Eigen::Quaterniond(w, sign * xyz[0], sign * xyz[1], sign * xyz[2]),
                              "", opt.quaternion_reject_tolerance, &dev);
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
  throw InvalidArgument("unknown pose format " + quoted(name) +
                        ": use auto, tum (or csv), xyzquat, kitti or matrix");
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

namespace {

// ---- Time units of the stamps ---------------------------------------------------------------
// Stamps are seconds unless that is implausible. Then epoch stamps decide (at most one unit
// maps them into this century), else the sampling step (at most one unit gives a typical
// one); when neither does, the reader refuses rather than guess.

// Seconds since 1970 stay below this until the year 5138, while epoch stamps in ms (~1.7e12),
// us (~1.7e15) and ns (~1.7e18) are all above it.
constexpr double kMaxSecondsStamp = 1e11;
// More than ~17 minutes between poses (median) is slower than any pose logger, even a
// station-by-station calibration; ns stamps at 1e6 Hz or slower, us at 1e3 Hz or slower, exceed it.
constexpr double kMaxSecondsInterval = 1e3;
// Epoch stamps of recordings, in seconds: 9.4e8 is 1999, 4.1e9 is 2099. The band is narrower
// than the factor 1000 between units, so at most one unit maps a stamp into it.
constexpr double kMinEpochSeconds = 9.4e8;
constexpr double kMaxEpochSeconds = 4.1e9;
// Epoch stamps with more than a minute between poses would more likely be a fast log in the
// next finer unit (e.g. ns since boot read as ms since 1970).
constexpr double kMaxEpochInterval = 60;
// Typical sampling steps of pose logs with relative stamps (a sensor's boot clock): 2 kHz to
// 2 Hz. Exactly three decades, half-open, so at most one unit lands a step inside.
constexpr double kMinTypicalInterval = 5e-4;
constexpr double kMaxTypicalInterval = 0.5;

struct UnitScale {
  TimeUnit unit;
  double per_second;  // stamps of this unit in one second
};
constexpr UnitScale kSubSecondUnits[] = {
    {TimeUnit::kMilliseconds, 1e3}, {TimeUnit::kMicroseconds, 1e6}, {TimeUnit::kNanoseconds, 1e9}};

double per_second(TimeUnit unit) {
  for (const UnitScale& u : kSubSecondUnits) {
    if (u.unit == unit) return u.per_second;
  }
  return 1;
}

const char* unit_word(TimeUnit unit) {
  switch (unit) {
    case TimeUnit::kMilliseconds:
      return "milliseconds";
    case TimeUnit::kMicroseconds:
      return "microseconds";
    case TimeUnit::kNanoseconds:
      return "nanoseconds";
    default:
      return "seconds";
  }
}

// The median of the positive steps of sorted stamps (0 when there is none).
double median_step(const std::vector<double>& sorted) {
  std::vector<double> steps;
  steps.reserve(sorted.size());
  for (size_t i = 1; i < sorted.size(); ++i) {
    if (sorted[i] > sorted[i - 1]) steps.push_back(sorted[i] - sorted[i - 1]);
  }
  if (steps.empty()) return 0;
  const auto mid = steps.begin() + static_cast<std::ptrdiff_t>(steps.size() / 2);
  std::nth_element(steps.begin(), mid, steps.end());
  return *mid;
}

// The unit of sorted stamps (see the constants above); adds a warning when it is not seconds.
// Throws ParseError when no unit is plausible.
TimeUnit detect_time_unit(const std::vector<double>& sorted, const std::string& name,
                          std::vector<std::string>* warnings) {
  const double big = std::max(std::abs(sorted.front()), std::abs(sorted.back()));
  const double step = median_step(sorted);
  if (big < kMaxSecondsStamp && step <= kMaxSecondsInterval) return TimeUnit::kSeconds;
  const UnitScale* found = nullptr;
  for (const UnitScale& u : kSubSecondUnits) {
    const double t = big / u.per_second, d = step / u.per_second;
    if (t >= kMinEpochSeconds && t <= kMaxEpochSeconds && d <= kMaxEpochInterval) found = &u;
  }
  for (const UnitScale& u : kSubSecondUnits) {
    const double t = big / u.per_second, d = step / u.per_second;
    if (!found && t < kMaxSecondsStamp && d >= kMinTypicalInterval && d < kMaxTypicalInterval)
      found = &u;
  }
  const std::string facts = "largest |stamp| " + num(big) + ", median step " + num(step);
  if (found == nullptr) {
    throw ParseError(name, 0,
                     "cannot tell the time unit of the stamps (" + facts +
                         "): implausible as seconds, and in ms, us or ns neither epoch stamps "
                         "(1999..2099) nor a median step of 0.5 ms..0.5 s; give it with "
                         "--time-unit s|ms|us|ns");
  }
  warnings->push_back(name + ": stamps read as " + unit_word(found->unit) +
                      " and converted to seconds (" + facts +
                      ": implausible as seconds); give --time-unit to set the unit");
  return found->unit;
}

// Parses pose text line by line as it arrives (see feed), so that a reader can stop at the
// first bad line of an endless or huge input, holding at most one line besides the poses.
class PoseParser {
 public:
  // `size_hint`: the input's expected size in bytes (0 when unknown), to reserve the poses.
  PoseParser(const std::string& name, const ReadOptions& opt, size_t size_hint)
      : name_(name), opt_(opt), want_columns_(format_columns(opt.format)), size_hint_(size_hint) {
    log_.format = opt.format;
  }

  // Consumes the complete lines of [p, end), and the rest too when `last`. Returns the start
  // of the unconsumed rest (a line still without its end), which the caller passes again,
  // followed by more input. Throws ParseError at the first bad line, including a rest that
  // already holds a NUL byte or exceeds kMaxLineBytes.
  const char* feed(const char* p, const char* end, bool last) {
    if (!bom_checked_) {
      const size_t n = static_cast<size_t>(end - p);
      // Wait for 3 bytes before deciding (a pipe may deliver one at a time).
      if (!last && n < kUtf8Bom.size() && kUtf8Bom.substr(0, n) == std::string_view(p, n)) return p;
      bom_checked_ = true;
      if (std::string_view(p, n).substr(0, kUtf8Bom.size()) == kUtf8Bom) p += kUtf8Bom.size();
    }
    if (p < end) saw_bytes_ = true;
    const char* nl = nullptr;  // the next '\n' at or after p (end when none): found once
    while (p < end) {
      if (nl == nullptr || nl < p) {
        nl = static_cast<const char*>(std::memchr(p, '\n', static_cast<size_t>(end - p)));
        if (nl == nullptr) nl = end;
      }
      const char* cr = static_cast<const char*>(std::memchr(p, '\r', static_cast<size_t>(nl - p)));
      if (cr != nullptr) {
        if (cr + 1 == end && !last) break;  // may be the first half of a CR LF
        line(p, cr);
        // CR LF is one line end; a lone CR (old Mac files) ends a line too.
        p = cr + 1 < end && cr[1] == '\n' ? cr + 2 : cr + 1;
      } else if (nl != end) {
        line(p, nl);
        p = nl + 1;
      } else {
        if (!last) break;
        line(p, end);
        p = end;
      }
    }
    if (!last) check_rest(p, end);
    return p;
  }

  PoseLog finish();

 private:
  void line(const char* s, const char* e);
  void check_rest(const char* s, const char* e) const {
    if (std::memchr(s, '\0', static_cast<size_t>(e - s)) != nullptr) {
      throw ParseError(name_, line_ + 1, "binary data (a NUL byte): not a text pose file");
    }
    if (static_cast<size_t>(e - s) > kMaxLineBytes) too_long(line_ + 1);
  }
  [[noreturn]] void too_long(int line) const {
    throw ParseError(
        name_, line,
        "line longer than " + std::to_string(kMaxLineBytes) + " bytes: not a pose file");
  }
  void check_columns(int columns);
  void sort_stamps();
  void convert_stamps();
  void drop_repeated_stamps();

  const std::string& name_;
  const ReadOptions& opt_;
  PoseLog log_;
  int want_columns_;
  size_t size_hint_;
  int first_data_line_ = 0;
  int header_line_ = 0;
  int line_ = 0;
  bool saw_nonblank_ = false;
  bool saw_bytes_ = false;
  bool bom_checked_ = false;
  Repairs rep_;
  Row row_;
  std::string first_field_;
};

void PoseParser::line(const char* s, const char* e) {
  ++line_;
  if (static_cast<size_t>(e - s) > kMaxLineBytes) too_long(line_);
  if (std::memchr(s, '\0', static_cast<size_t>(e - s)) != nullptr) {
    throw ParseError(name_, line_, "binary data (a NUL byte): not a text pose file");
  }
  while (s < e && is_blank(*s)) ++s;
  if (s == e) return;
  saw_nonblank_ = true;
  if (*s == '#') return;
  if (scan_row(s, e, name_, line_, &row_, &first_field_) == Scan::kNotNumeric) {
    if (first_data_line_ == 0 && header_line_ == 0) {
      header_line_ = line_;  // the one header line allowed
      return;
    }
    std::string why = first_field_ + " in column 1 is not a number";
    if (header_line_ > 0 && first_data_line_ == 0) {
      why +=
          " (only one header line is allowed; line " + std::to_string(header_line_) + " was one)";
    }
    throw ParseError(name_, line_, why);
  }
  check_columns(row_.columns);
  if (first_data_line_ == line_ && size_hint_ > 0) {
    // As many poses as lines of the first one's length fit in the input (bounded by its size):
    // a 1e6-line log then grows its vectors once, not 20 times.
    const size_t guess = size_hint_ / static_cast<size_t>(e - s + 1) + 1;
    log_.poses.reserve(guess);
    log_.lines.reserve(guess);
    if (log_.format == PoseFormat::kTum8) log_.stamps.reserve(guess);
  }
  switch (log_.format) {
    case PoseFormat::kTum8:
      log_.stamps.push_back(row_.v[0]);
      log_.poses.push_back(quaternion_pose(row_.v + 1, name_, line_, opt_, &rep_));
      break;
    case PoseFormat::kXyzQuat7:
      log_.poses.push_back(quaternion_pose(row_.v, name_, line_, opt_, &rep_));
      break;
    case PoseFormat::kKitti12:
    case PoseFormat::kMatrix16:
      log_.poses.push_back(matrix_pose(row_.v, row_.columns, name_, line_, opt_, &rep_));
      break;
    case PoseFormat::kAuto:
      break;
  }
  log_.lines.push_back(line_);
}

void PoseParser::check_columns(int columns) {
  if (first_data_line_ == 0) {
    first_data_line_ = line_;
    if (want_columns_ == 0) {
      log_.format = format_for_columns(columns);
      if (log_.format == PoseFormat::kAuto) {
        throw ParseError(name_, line_, std::to_string(columns) + " columns; " + columns_expected());
      }
      want_columns_ = columns;
    } else if (columns != want_columns_) {
      throw ParseError(name_, line_,
                       std::to_string(columns) + " columns, but format " +
                           format_name(opt_.format) + " has " + std::to_string(want_columns_));
    }
  } else if (columns != want_columns_) {
    throw ParseError(name_, line_,
                     std::to_string(columns) + " columns, but the first data row (line " +
                         std::to_string(first_data_line_) + ") has " +
                         std::to_string(want_columns_) + ": mixed column counts");
  }
}

PoseLog PoseParser::finish() {
  if (log_.poses.empty()) {
    std::string why = "no poses";
    if (!saw_bytes_) {
      why += " (empty file)";
    } else if (header_line_ > 0) {
      why += " (only a header line at line " + std::to_string(header_line_) + ")";
    } else if (saw_nonblank_) {
      why += " (only comments)";
    } else {
      why += " (only blank lines)";
    }
    throw ParseError(name_, 0, why);
  }
  if (rep_.quaternions_normalized > 0) {
    log_.warnings.push_back(name_ + ": " + std::to_string(rep_.quaternions_normalized) +
                            " quaternion(s) off unit length by up to " +
                            num(rep_.max_quaternion_dev) + " (< " +
                            num(100 * opt_.quaternion_reject_tolerance) + "%) were normalized");
  }
  if (rep_.matrices_projected > 0) {
    log_.warnings.push_back(name_ + ": " + std::to_string(rep_.matrices_projected) +
                            " rotation matri(x/ces) off orthonormal by up to |R^T R - I|_F = " +
                            num(rep_.max_matrix_dev) + " were projected onto SO(3)");
  }
  log_.has_stamps = log_.format == PoseFormat::kTum8;
  if (log_.has_stamps) {
    sort_stamps();
    convert_stamps();  // after sorting (detection needs the steps), before the equality test
    drop_repeated_stamps();
  }
  const int min_poses = std::max(1, opt_.min_poses);
  if (static_cast<int>(log_.poses.size()) < min_poses) {
    throw ParseError(name_, 0,
                     "too few poses: " + std::to_string(log_.poses.size()) + ", at least " +
                         std::to_string(min_poses) + " needed");
  }
  if (opt_.invert) {
    for (lie::Se3d& H : log_.poses) H = H.inverse();
  }
  return std::move(log_);
}

void PoseParser::sort_stamps() {
  const size_t n = log_.stamps.size();
  int descents = 0;
  for (size_t i = 1; i < n; ++i) {
    if (log_.stamps[i] < log_.stamps[i - 1]) {
      if (!opt_.repair_stamps) {
        throw ParseError(name_, log_.lines[i],
                         "stamp " + full(log_.stamps[i]) + " is earlier than the previous row's " +
                             full(log_.stamps[i - 1]) + " (line " +
                             std::to_string(log_.lines[i - 1]) + "): rows not in time order");
      }
      ++descents;
    }
  }
  if (descents == 0) return;
  std::vector<size_t> order(n);
  std::iota(order.begin(), order.end(), size_t{0});
  std::stable_sort(order.begin(), order.end(),
                   [&](size_t a, size_t b) { return log_.stamps[a] < log_.stamps[b]; });
  std::vector<double> st(n);
  std::vector<lie::Se3d> po(n);
  std::vector<int> li(n);
  for (size_t k = 0; k < n; ++k) {
    st[k] = log_.stamps[order[k]];
    po[k] = log_.poses[order[k]];
    li[k] = log_.lines[order[k]];
  }
  log_.stamps.swap(st);
  log_.poses.swap(po);
  log_.lines.swap(li);
  log_.warnings.push_back(name_ + ": " + std::to_string(descents) +
                          " row(s) had a stamp earlier than the row before; rows were sorted "
                          "by time");
}

void PoseParser::convert_stamps() {
  log_.time_unit = opt_.time_unit == TimeUnit::kAuto
                       ? detect_time_unit(log_.stamps, name_, &log_.warnings)
                       : opt_.time_unit;
  const double k = per_second(log_.time_unit);
  // Division, not a product with 1e-9: the quotient is correctly rounded. At 1.7e9 s a double
  // resolves 0.24 us, about the 256 ns that 1.7e18 ns stamps had as doubles already.
  if (k != 1) {
    for (double& t : log_.stamps) t /= k;
  }
}

void PoseParser::drop_repeated_stamps() {
  // Exact duplicates only: two rows at the same instant cannot both be interpolated, while
  // near-equal stamps are legitimate high-rate samples.
  const size_t n = log_.stamps.size();
  size_t kept = 1;
  int dropped = 0;
  for (size_t i = 1; i < n; ++i) {
    if (log_.stamps[i] == log_.stamps[kept - 1]) {
      if (!opt_.repair_stamps) {
        throw ParseError(name_, log_.lines[i],
                         "stamp " + full(log_.stamps[i]) + " repeats the stamp of line " +
                             std::to_string(log_.lines[kept - 1]));
      }
      ++dropped;
      continue;
    }
    log_.stamps[kept] = log_.stamps[i];
    log_.poses[kept] = log_.poses[i];
    log_.lines[kept] = log_.lines[i];
    ++kept;
  }
  if (dropped == 0) return;
  log_.stamps.resize(kept);
  log_.poses.resize(kept);
  log_.lines.resize(kept);
  log_.warnings.push_back(name_ + ": " + std::to_string(dropped) +
                          " row(s) repeated an earlier row's stamp exactly and were dropped "
                          "(the first row of each stamp is kept)");
}

// The IoError of an input as a ParseError, keeping the "FILE: reason" shape of every reader
// error.
ParseError as_parse_error(const IoError& e, const std::string& name) {
  const std::string what = e.what();
  return ParseError(name, 0, what.substr(std::min(what.size(), e.path().size() + 2)));
}

}  // namespace

const char* time_unit_name(TimeUnit unit) {
  switch (unit) {
    case TimeUnit::kAuto:
      return "auto";
    case TimeUnit::kSeconds:
      return "s";
    case TimeUnit::kMilliseconds:
      return "ms";
    case TimeUnit::kMicroseconds:
      return "us";
    case TimeUnit::kNanoseconds:
      return "ns";
  }
  return "auto";
}

TimeUnit parse_time_unit_name(const std::string& name) {
  for (const TimeUnit u : {TimeUnit::kAuto, TimeUnit::kSeconds, TimeUnit::kMilliseconds,
                           TimeUnit::kMicroseconds, TimeUnit::kNanoseconds}) {
    if (name == time_unit_name(u)) return u;
  }
  throw InvalidArgument("unknown time unit " + quoted(name) + ": use auto, s, ms, us or ns");
}

const char* quaternion_order_name(QuaternionOrder order) {
  return order == QuaternionOrder::kWxyz ? "wxyz" : "xyzw";
}

QuaternionOrder parse_quaternion_order(const std::string& name) {
  if (name == "xyzw") return QuaternionOrder::kXyzw;
  if (name == "wxyz") return QuaternionOrder::kWxyz;
  throw InvalidArgument("unknown quaternion order '" + name + "' (use xyzw or wxyz)");
}

PoseLog parse_pose_text(std::string_view text, const std::string& name, const ReadOptions& opt) {
  PoseParser parser(name, opt, text.size());
  parser.feed(text.data(), text.data() + text.size(), true);
  return parser.finish();
}

PoseLog read_pose_input(InputFile& in, const ReadOptions& opt) {
  const std::string& name = in.name();
  try {
    PoseParser parser(name, opt, in.size_hint());
    // buf[begin, end) is input not yet consumed: at most one unfinished line (kMaxLineBytes).
    std::string buf(kReadChunk, '\0');
    size_t begin = 0, end = 0;
    for (;;) {
      if (begin > 0) {
        std::memmove(&buf[0], &buf[begin], end - begin);
        end -= begin;
        begin = 0;
      }
      if (buf.size() - end < kReadChunk) buf.resize(end + kReadChunk);
      const size_t got = in.read(&buf[end], buf.size() - end);
      end += got;
      const char* base = buf.data();
      begin = static_cast<size_t>(parser.feed(base + begin, base + end, got == 0) - base);
      if (got == 0) break;
    }
    return parser.finish();
  } catch (const IoError& e) {
    throw as_parse_error(e, name);
  }
}

PoseLog read_pose_file(const std::string& path, const ReadOptions& options) {
  std::unique_ptr<InputFile> in;
  try {
    in = std::make_unique<InputFile>(path);
  } catch (const IoError& e) {
    throw as_parse_error(e, path);
  }
  return read_pose_input(*in, options);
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
