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
#include "axxb/calibrate/pose_translation_check.h"
#include "axxb/io/setup.h"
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

/// `--setup eye-in-hand|eye-to-hand` (axxb/io/setup.h, docs/setups.md): where the camera is.
inline void add_setup_option(CLI::App* sub, std::string* setup) {
  sub->add_option("--setup", *setup,
                  "eye-in-hand (camera on the gripper: X = T_gripper_camera) or eye-to-hand "
                  "(camera fixed, marker on the gripper: X = T_base_camera). Both take --hand "
                  "T_base_gripper and --eye T_target_camera (the camera pose in the target or "
                  "marker frame)")
      ->check(CLI::IsMember({"eye-in-hand", "eye-to-hand"}))
      ->default_val("eye-in-hand");
}

/// The result `j` with "setup" and, when it holds "W", the target transform of the setup
/// ("T_target_base" = W, or "T_gripper_marker" = W^-1), so both published transforms are named.
inline Json with_setup(Json j, io::Setup setup) {
  j["setup"] = io::to_string(setup);
  if (j.contains("W") && j["W"].contains("matrix")) {
    const io::SetupTransforms t =
        io::setup_transforms(setup, pose_from_json(j["X"]), pose_from_json(j["W"]));
    j[std::string("T_") + t.target_parent + "_" + t.target_child] = pose_json(t.target);
  }
  return j;
}

using report::conventions_json;

/// A copy of the object `j` with `key` set to `value`.
inline Json with_key(Json j, const std::string& key, Json value) {
  j[key] = std::move(value);
  return j;
}

/// The translation half of the check (axxb/calibrate/pose_translation_check.h), for logs the
/// rotation test accepted. On a mistake: check throws DataError (exit 1) naming the flag; auto
/// inverts the better log in place, warns and returns the check's JSON. Otherwise null.
inline Json check_translation_conventions(std::vector<lie::Se3d>* P, std::vector<lie::Se3d>* Q,
                                          calibrate::ConventionMode mode, bool hand_flag,
                                          bool eye_flag) {
  const calibrate::TranslationConventionCheck t =
      calibrate::check_pose_translation_conventions(*P, *Q);
  if (!t.mistake) return Json();
  auto flag = [](bool given, const char* name) {
    return std::string(given ? "drop " : "add ") + name;
  };
  if (mode != calibrate::ConventionMode::kAuto) {
    throw DataError(Error{ErrorCode::kInconsistent,
                          "a log looks stored as the inverse transform (" + t.summary +
                              "): " + flag(eye_flag, "--invert-eye") + " (or " +
                              flag(hand_flag, "--invert-hand") +
                              "; the data cannot tell which log is inverted), or pass "
                              "--conventions off"},
                    "conventions");
  }
  std::vector<lie::Se3d>& L = t.invert_eye ? *Q : *P;
  for (lie::Se3d& H : L) H = H.inverse();
  warn("--conventions auto: the " + std::string(t.invert_eye ? "eye" : "hand") +
       " log fits as its inverse (" + t.summary + "); solving with it inverted");
  Json j;
  j["summary"] = t.summary;
  j["inverted"] = t.invert_eye ? "eye" : "hand";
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
  if (!c.mistake) {
    const Json t = check_translation_conventions(P, Q, mode, hand_flag, eye_flag);
    if (!t.is_null()) {  // auto inverted a log: record it (the rotation check saw no mistake)
      Json j =
          with_key(conventions_json(mode, &c, hand_flag, eye_flag, false), "translation_check", t);
      const bool eye = t["inverted"] == "eye";
      j["changed_by_auto"] = true;
      j[eye ? "eye" : "hand"] = (eye ? eye_flag : hand_flag) ? "as-is" : "inverted";
      return j;
    }
  }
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
