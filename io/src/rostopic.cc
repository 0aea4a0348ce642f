// The reader of `rostopic echo -p /tf` CSV (axxb/io/rostopic.h). It selects the matching
// transforms, writes them as TUM rows in memory and parses those with parse_pose_text, so every
// check and repair of the pose reader applies; line numbers are mapped back to the CSV.
#include "axxb/io/rostopic.h"

#include <sys/stat.h>

#include <charconv>
#include <cstdio>
#include <fstream>
#include <set>
#include <string_view>
#include <utility>
#include <vector>

#include "axxb/io/file.h"
#include "derived_rows.h"

namespace axxb::io {
namespace {

// Fields of one transform after %time, in rostopic's order.
constexpr int kFieldsPerTransform = 11;
const char* const kSuffixes[kFieldsPerTransform] = {".header.seq",
                                                    ".header.stamp",
                                                    ".header.frame_id",
                                                    ".child_frame_id",
                                                    ".transform.translation.x",
                                                    ".transform.translation.y",
                                                    ".transform.translation.z",
                                                    ".transform.rotation.x",
                                                    ".transform.rotation.y",
                                                    ".transform.rotation.z",
                                                    ".transform.rotation.w"};
constexpr double kNanosecondsPerSecond = 1e9;

std::vector<std::string_view> split_commas(std::string_view line) {
  std::vector<std::string_view> out;
  std::size_t start = 0;
  for (std::size_t k = 0; k <= line.size(); ++k) {
    if (k == line.size() || line[k] == ',') {
      out.push_back(line.substr(start, k - start));
      start = k + 1;
    }
  }
  return out;
}

bool ends_with(std::string_view s, std::string_view suffix) {
  return s.size() >= suffix.size() && s.substr(s.size() - suffix.size()) == suffix;
}

std::string_view frame(std::string_view f) {
  return !f.empty() && f.front() == '/' ? f.substr(1) : f;
}

// Integer nanoseconds as seconds: whole seconds and the remainder apart, so the remainder keeps
// its digits before the sum rounds to a double.
double ns_to_seconds(std::string_view field, const std::string& path, int line) {
  long long ns = 0;
  const auto [end, ec] = std::from_chars(field.data(), field.data() + field.size(), ns);
  if (ec != std::errc() || end != field.data() + field.size()) {
    throw ParseError(
        path, line,
        "'" + std::string(field.substr(0, 40)) + "' is not an integer stamp in nanoseconds");
  }
  const long long sec = ns / 1000000000LL, rem = ns % 1000000000LL;
  return static_cast<double>(sec) + static_cast<double>(rem) / kNanosecondsPerSecond;
}

void check_header(std::string_view header, const std::string& path) {
  const std::vector<std::string_view> h = split_commas(header);
  bool ok = !h.empty() && h[0] == "%time" && h.size() >= 1 + kFieldsPerTransform;
  for (int k = 0; ok && k < kFieldsPerTransform; ++k) ok = ends_with(h[1 + k], kSuffixes[k]);
  if (!ok) {
    throw ParseError(path, 1,
                     "not a `rostopic echo -p` CSV of tf2_msgs/TFMessage (expected %time, then "
                     "field.transforms0.header.seq, ..., field.transforms0.transform.rotation.w)");
  }
}

}  // namespace

bool is_rostopic_csv(const std::string& path) {
  // Regular files only: opening a FIFO here would consume what the pose reader must read, and
  // only the first bytes, so /dev/zero or a file without line ends cannot stall it.
  struct stat st {};
  if (::stat(path.c_str(), &st) != 0 || !S_ISREG(st.st_mode)) return false;
  std::ifstream in(path, std::ios::binary);
  char head[5] = {};
  return in.read(head, sizeof head) && std::string_view(head, sizeof head) == "%time";
}

std::pair<std::string, std::string> parse_frame_pair(const std::string& spec) {
  const std::size_t colon = spec.find(':');
  if (colon == std::string::npos || colon == 0 || colon + 1 == spec.size() ||
      spec.find(':', colon + 1) != std::string::npos) {
    throw InvalidArgument("frame pair '" + spec + "' must be PARENT:CHILD (e.g. base_link:tool0)");
  }
  return {spec.substr(0, colon), spec.substr(colon + 1)};
}

PoseLog read_rostopic_tf_csv(const std::string& path, const std::string& parent,
                             const std::string& child, const ReadOptions& options) {
  const std::string text = read_file(path);
  std::vector<std::string_view> lines;
  for (std::string_view rest = text; !rest.empty();) {
    const std::size_t nl = rest.find('\n');
    std::string_view l = rest.substr(0, nl);
    if (!l.empty() && l.back() == '\r') l.remove_suffix(1);
    lines.push_back(l);
    rest = nl == std::string_view::npos ? std::string_view() : rest.substr(nl + 1);
  }
  if (lines.empty()) throw ParseError(path, 0, "empty file");
  check_header(lines[0], path);
  std::string tum;
  std::vector<int> source_line;  // CSV line of each TUM row
  std::set<std::string> pairs;   // every frame pair seen, for the error message
  for (std::size_t i = 1; i < lines.size(); ++i) {
    if (lines[i].empty()) continue;
    const int line = static_cast<int>(i) + 1;
    const std::vector<std::string_view> f = split_commas(lines[i]);
    if ((f.size() - 1) % kFieldsPerTransform != 0) {
      throw ParseError(
          path, line,
          std::to_string(f.size()) + " fields: a tf line has %time and 11 per transform");
    }
    for (std::size_t g = 1; g < f.size(); g += kFieldsPerTransform) {
      const std::string_view p = frame(f[g + 2]), c = frame(f[g + 3]);
      pairs.insert(std::string(p) + ":" + std::string(c));
      if (p != parent || c != child) continue;
      double t = ns_to_seconds(f[g + 1], path, line);
      if (t == 0) t = ns_to_seconds(f[0], path, line);
      char stamp[32];
      std::snprintf(stamp, sizeof stamp, "%.17g", t);
      tum += stamp;
      for (int k = 4; k < kFieldsPerTransform; ++k) tum += " " + std::string(f[g + k]);
      tum += "\n";
      source_line.push_back(line);
    }
  }
  if (source_line.empty()) {
    std::string seen;
    for (const std::string& s : pairs) seen += (seen.empty() ? "" : ", ") + s;
    throw ParseError(path, 0,
                     "no transform " + parent + ":" + child + " (the file holds " +
                         (seen.empty() ? std::string("none") : seen) + ")");
  }
  const ReadOptions opt = detail::derived_tum_options(options);
  try {
    PoseLog log = parse_pose_text(tum, path, opt);
    for (int& l : log.lines) l = source_line[static_cast<std::size_t>(l - 1)];
    return log;
  } catch (const ParseError& e) {
    const int l = e.line() > 0 && e.line() <= static_cast<int>(source_line.size())
                      ? source_line[static_cast<std::size_t>(e.line() - 1)]
                      : 0;
    throw ParseError(path, l, e.reason());
  }
}

}  // namespace axxb::io
