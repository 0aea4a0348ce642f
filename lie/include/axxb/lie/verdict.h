// axxb/lie/verdict.h: the evidence that comes with every answer (calibrate, solve, align).
//
// A result is only as good as the data behind it: a motionless log, rotation about one axis, a
// weak time-offset peak or a unit mix-up all produce *a* number. Every answer therefore carries a
// Verdict, a list of named checks, each with the measured value, the limit it was held to and,
// when it fails, what to record or which option to change instead. A failed check (other than a
// warning) means the data do not determine the answer; the library then returns
// Error{kNotDetermined, ...} unless the caller asked for the answer anyway (force), in which
// case the answer comes back with verdict.ok == false. docs/trust.md explains every check.
#pragma once

#include <string>
#include <utility>
#include <vector>

#include "axxb/lie/core.h"

namespace axxb {

/// One piece of evidence. value and limit are in the unit the name says (e.g. "_deg", "_s");
/// whether a check passes above or below its limit is stated in its message.
struct Check {
  std::string name;      ///< stable identifier, e.g. "identifiability", "time_offset_peak"
  bool ok = true;        ///< the value is on the right side of the limit
  double value = 0;      ///< what was measured
  double limit = 0;      ///< what it was held to
  std::string message;   ///< one sentence: what was measured, in words
  std::string advice;    ///< when !ok: what data or option would fix it ("" when ok)
  bool warning = false;  ///< informative only: a failed warning never refuses the answer
};

/// The checks of one answer. ok: every check that is not a warning passed.
struct Verdict {
  std::vector<Check> checks;

  bool ok() const {
    for (const Check& c : checks) {
      if (!c.ok && !c.warning) return false;
    }
    return true;
  }

  void add(Check c) {
    if (c.ok) c.advice.clear();
    checks.push_back(std::move(c));
  }

  /// "name: message (advice); ..." over the failed checks that are not warnings ("" if none).
  std::string failures() const {
    std::string out;
    for (const Check& c : checks) {
      if (c.ok || c.warning) continue;
      if (!out.empty()) out += "; ";
      out += c.name + ": " + c.message;
      if (!c.advice.empty()) out += " (" + c.advice + ")";
    }
    return out;
  }

  /// Error{kNotDetermined, what + ": " + failures()}: the refusal a failed verdict gives.
  Error refusal(const std::string& what) const {
    return Error{ErrorCode::kNotDetermined, what + " is not determined by the data: " + failures()};
  }
};

}  // namespace axxb
