// tests/fuzz/fuzz_pose_common.h: the invariants every pose-reader fuzz target checks on each
// input (docs/robustness.md, "Fuzzing"). A violated invariant calls std::abort(), which libFuzzer
// reports as a crash and saves the input; a sanitizer finding does the same.
//
// For each input the reader (io::parse_pose_text) must either
//  * return a PoseLog where: poses is non-empty and has at least min_poses entries; every pose
//    is finite with an orthonormal rotation of det +1 (|R^T R - I|_max <= 1e-9); lines has one
//    entry per pose, each within the text's line count, and the lines are distinct; a stamped
//    log has one finite stamp per pose, strictly increasing; the format is the forced one (or a
//    concrete one for kAuto); with invert, each pose is the inverse of the pose read without it;
//    and writing the log back (io::format_pose_text) and reading it again gives the same poses
//    (translations and stamps bit-exact, rotations to 1e-12) and the same stamps; or
//  * throw io::ParseError whose what() is "NAME:LINE: reason" or "NAME: reason", whose line is
//    within the text's line count, and whose line is 0 only for the whole-file errors (no poses,
//    too few poses, stamps of no plausible time unit). Any other exception type is a bug.
#pragma once

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <set>
#include <string>
#include <string_view>

#include "axxb/io/pose_io.h"

namespace axxb_fuzz {

[[noreturn]] inline void fail(const char* what, const std::string& detail = "") {
  std::fprintf(stderr, "fuzz invariant violated: %s %s\n", what, detail.c_str());
  std::abort();
}

inline void check(bool ok, const char* what, const std::string& detail = "") {
  if (!ok) fail(what, detail);
}

inline bool starts_with(const std::string& s, std::string_view p) {
  return s.size() >= p.size() && std::string_view(s).substr(0, p.size()) == p;
}

// Physical line count as the reader counts lines: a line ends at '\n', at "\r\n" (one end) or at
// a lone '\r' (old Mac files); a final line without an end counts; an empty text has 0 lines.
inline int line_count(std::string_view text) {
  int n = 0;
  for (std::size_t i = 0; i < text.size(); ++i) {
    if (text[i] == '\n' || text[i] == '\r') {
      ++n;
      if (text[i] == '\r' && i + 1 < text.size() && text[i + 1] == '\n') ++i;
    }
  }
  const char last = text.empty() ? '\n' : text.back();
  return last == '\n' || last == '\r' ? n : n + 1;
}

inline void check_pose(const axxb::lie::Se3d& H) {
  const Eigen::Matrix3d& R = H.rotation();
  check(R.allFinite() && H.translation().allFinite(), "pose not finite");
  const double dev = (R.transpose() * R - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff();
  check(dev <= 1e-9, "rotation not orthonormal", std::to_string(dev));
  check(std::abs(R.determinant() - 1) <= 1e-9, "rotation det != 1");
}

inline void check_log(const axxb::io::PoseLog& log, std::string_view text,
                      const axxb::io::ReadOptions& opt) {
  const int lines = line_count(text);
  check(!log.poses.empty(), "empty log returned");
  check(static_cast<int>(log.poses.size()) >= std::max(1, opt.min_poses), "fewer than min_poses");
  check(log.lines.size() == log.poses.size(), "lines/poses size mismatch");
  std::set<int> seen;
  for (int l : log.lines) {
    check(l >= 1 && l <= lines, "pose line out of range", std::to_string(l));
    check(seen.insert(l).second, "two poses from one line");
  }
  for (const axxb::lie::Se3d& H : log.poses) check_pose(H);
  if (opt.format != axxb::io::PoseFormat::kAuto) {
    check(log.format == opt.format, "format differs from the forced one");
  } else {
    check(log.format != axxb::io::PoseFormat::kAuto, "no format detected");
  }
  check(log.has_stamps == (log.format == axxb::io::PoseFormat::kTum8), "has_stamps wrong");
  if (log.has_stamps) {
    check(log.stamps.size() == log.poses.size(), "stamps/poses size mismatch");
    for (std::size_t i = 0; i < log.stamps.size(); ++i) {
      check(std::isfinite(log.stamps[i]), "stamp not finite");
      if (i > 0) check(log.stamps[i] > log.stamps[i - 1], "stamps not strictly increasing");
    }
  } else {
    check(log.stamps.empty(), "stamps in an unstamped log");
  }
}

inline void check_error(const axxb::io::ParseError& e, std::string_view text,
                        const std::string& name) {
  const std::string what = e.what();
  check(e.file() == name, "error names another file", what);
  check(!e.reason().empty(), "error without a reason");
  check(e.line() >= 0 && e.line() <= line_count(text), "error line out of range", what);
  if (e.line() > 0) {
    check(what == name + ":" + std::to_string(e.line()) + ": " + e.reason(), "bad what()", what);
  } else {
    check(what == name + ": " + e.reason(), "bad what()", what);
    // Whole-file errors: no poses, too few, and stamps of no plausible time unit (a property of
    // all the stamps together, io's time-unit detection).
    check(starts_with(e.reason(), "no poses") || starts_with(e.reason(), "too few poses") ||
              starts_with(e.reason(), "cannot tell the time unit"),
          "a line-level error without a line number", what);
  }
}

// Writes the log back in its own format and reads it again: the same poses and stamps.
inline void check_round_trip(const axxb::io::PoseLog& log) {
  const std::string text = axxb::io::format_pose_text(log.poses, log.stamps, log.format);
  axxb::io::ReadOptions o;
  o.format = log.format;
  o.repair_stamps = false;  // the written log is sorted and free of duplicates
  axxb::io::PoseLog again;
  try {
    again = axxb::io::parse_pose_text(text, "round-trip", o);
  } catch (const std::exception& e) {
    fail("written log does not read back", e.what());
  }
  check(again.poses.size() == log.poses.size(), "round trip changed the pose count");
  for (std::size_t i = 0; i < log.poses.size(); ++i) {
    check(again.poses[i].translation() == log.poses[i].translation(),
          "round trip changed a translation");
    const double d = (again.poses[i].rotation() - log.poses[i].rotation()).cwiseAbs().maxCoeff();
    check(d <= 1e-12, "round trip changed a rotation", std::to_string(d));
  }
  check(again.stamps == log.stamps, "round trip changed the stamps");
}

// One fuzz input: parse with `opt`; on success check the log, the round trip, and that invert
// gives the inverses; on ParseError check the error.
inline void run_one(std::string_view text, axxb::io::ReadOptions opt) {
  const std::string name = "fuzz.txt";
  axxb::io::PoseLog log;
  try {
    log = axxb::io::parse_pose_text(text, name, opt);
  } catch (const axxb::io::ParseError& e) {
    check_error(e, text, name);
    return;
  } catch (const std::exception& e) {
    fail("exception other than ParseError", e.what());
  }
  check_log(log, text, opt);
  check_round_trip(log);
  opt.invert = true;
  axxb::io::PoseLog inv;
  try {
    inv = axxb::io::parse_pose_text(text, name, opt);
  } catch (const std::exception& e) {
    fail("invert=true rejects a log that invert=false accepts", e.what());
  }
  check_log(inv, text, opt);
  check(inv.poses.size() == log.poses.size(), "invert changed the pose count");
  for (std::size_t i = 0; i < log.poses.size(); ++i) {
    const axxb::lie::Se3d I = inv.poses[i] * log.poses[i];
    const double s = 1 + log.poses[i].translation().cwiseAbs().maxCoeff();
    check((I.rotation() - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff() <= 1e-9 &&
              I.translation().cwiseAbs().maxCoeff() <= 1e-9 * s,
          "invert is not the inverse");
  }
}

}  // namespace axxb_fuzz
