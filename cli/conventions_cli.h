// cli/conventions_cli.h: the `--conventions off|check|auto` option shared by `axxb calibrate`
// (whose check runs inside calibrate::calibrate) and `axxb solve --hand --eye` (checked here), and
// its JSON (axxb/calibrate/conventions.h, axxb/report/conventions_json.h; docs/robustness.md).
//   check (default)  fail (exit 1) naming --invert-eye / --invert-hand when one log fits as its
//                    inverse far better than as given;
//   auto             apply the best hypothesis instead (the eye log, when one must be inverted:
//                    the residuals cannot tell an inverted hand log from an inverted eye log);
//   off              no check.
// In check and auto, motions that no X can relate (their rotation angles disagree, e.g. the hand
// rotates while the eye does not) fail too (exit 1).
#pragma once

#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "axxb/calibrate/calibrate.h"
#include "axxb/calibrate/conventions.h"
#include "axxb/report/conventions_json.h"
#include "common.h"

namespace axxb::cli {

inline void add_conventions_option(CLI::App* sub, std::string* mode) {
  sub->add_option("--conventions", *mode,
                  "Check that the logs are stored as T_base_hand and T_world_eye: check (fail "
                  "naming --invert-eye/--invert-hand when a log fits far better inverted), auto "
                  "(invert it and say so in \"conventions\"), off")
      ->check(CLI::IsMember({"off", "check", "auto"}))
      ->default_val("check");
}

using report::conventions_json;

/// A copy of the object `j` with `key` set to `value`.
inline Json with_key(Json j, const std::string& key, Json value) {
  j[key] = std::move(value);
  return j;
}

/// `axxb solve --hand P --eye Q` (paired poses) with the convention check: unless the mode is
/// off, check_pose_conventions(*P, *Q); on a mistake check throws DataError (exit 1) naming the
/// flags and auto inverts the chosen log in place. Returns the "conventions" JSON.
inline Json check_paired_poses(std::vector<lie::Se3d>* P, std::vector<lie::Se3d>* Q,
                               const std::string& mode_name, bool hand_flag, bool eye_flag) {
  const calibrate::ConventionMode mode = calibrate::parse_convention_mode(mode_name);
  if (mode == calibrate::ConventionMode::kOff) {
    return conventions_json(mode, nullptr, hand_flag, eye_flag, false, "not checked");
  }
  const calibrate::ConventionCheck c = calibrate::check_pose_conventions(*P, *Q);
  if (c.unrelated) throw DataError(calibrate::unrelated_error(c), "conventions");
  const bool apply = c.mistake && mode == calibrate::ConventionMode::kAuto;
  if (c.mistake && !apply) {
    throw DataError(calibrate::convention_error(c, hand_flag, eye_flag), "conventions");
  }
  if (apply) {
    std::vector<lie::Se3d>& L = c.invert_eye ? *Q : *P;
    for (lie::Se3d& H : L) H = H.inverse();
    warn("--conventions auto: the " + std::string(c.invert_eye ? "eye" : "hand") +
         " log fits as its inverse (" + c.summary + "); solving with it inverted");
  }
  return conventions_json(mode, &c, hand_flag, eye_flag, apply);
}

}  // namespace axxb::cli
