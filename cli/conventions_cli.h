// cli/conventions_cli.h: the `--conventions off|check|auto` option shared by `axxb calibrate`
// and `axxb solve --hand --eye`, and its JSON (axxb/calibrate/conventions.h; docs/robustness.md).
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
#include "axxb/invariants/time_alignment.h"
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

/// The "conventions" object of a result: the mode, the state of each log relative to its file
/// ("as-is" or "inverted", after the --invert-* flags and what auto applied), and every fitted
/// hypothesis with its residual (relative to the logs as read, i.e. after the flags).
inline Json conventions_json(calibrate::ConventionMode mode, const calibrate::ConventionCheck* c,
                             bool hand_flag, bool eye_flag, bool applied,
                             const std::string& note = "") {
  Json j;
  j["mode"] = calibrate::to_string(mode);
  const bool inv_hand = hand_flag != (applied && c != nullptr && c->invert_hand);
  const bool inv_eye = eye_flag != (applied && c != nullptr && c->invert_eye);
  j["hand"] = inv_hand ? "inverted" : "as-is";
  j["eye"] = inv_eye ? "inverted" : "as-is";
  j["changed_by_auto"] = applied && c != nullptr && (c->invert_hand || c->invert_eye);
  Json checked = Json::array();
  if (c != nullptr) {
    for (const calibrate::ConventionHypothesis& h : c->checked) {
      if (!h.evaluated) continue;
      Json hj;
      hj["hypothesis"] = calibrate::hypothesis_name(h.invert_hand, h.invert_eye);
      if (h.ok) {
        hj["rotation_median_deg"] = h.rotation_median_deg;
        hj["rotation_rms_deg"] = h.rotation_rms_deg;
        hj["translation_median_mm"] = h.translation_median * 1000;
        hj["ratio_to_noise"] = h.ratio;
      } else {
        hj["error"] = h.error;
      }
      checked.push_back(hj);
    }
    j["motions"] = c->motions;
    j["noise_rotation_deg"] = c->noise_rotation_deg;
    j["expected_residual_deg"] = c->expected_residual_deg;
    j["consistent"] = c->consistent;
    j["summary"] = c->summary;
  }
  if (!note.empty()) j["summary"] = note;
  j["checked"] = checked;
  j["undetectable"] =
      "which single log is inverted (the two fits are duals), both logs inverted, swapped logs";
  return j;
}

/// A copy of the object `j` with `key` set to `value`.
inline Json with_key(Json j, const std::string& key, Json value) {
  j[key] = std::move(value);
  return j;
}

/// `axxb calibrate` with the convention check: calibrate::calibrate on the streams; then, unless
/// the mode is off, check_stream_conventions at the fitted time offset (or, when calibrate
/// refused, at the offset of the time alignment, which inverting a log does not change). On a
/// mistake: check throws DataError (exit 1) naming the flags; auto inverts the chosen stream in
/// *hand / *eye and calibrates again. *conventions gets the "conventions" JSON. Without a time
/// offset (the alignment refused) the calibrate error is the answer.
inline calibrate::Calibration calibrate_with_conventions(
    calibrate::PoseStream* hand, calibrate::PoseStream* eye, const calibrate::CalibrateOptions& co,
    const std::string& mode_name, bool hand_flag, bool eye_flag, Json* conventions) {
  const calibrate::ConventionMode mode = calibrate::parse_convention_mode(mode_name);
  Result<calibrate::Calibration> r = calibrate::calibrate(*hand, *eye, co);
  if (mode == calibrate::ConventionMode::kOff) {
    *conventions = conventions_json(mode, nullptr, hand_flag, eye_flag, false, "not checked");
    return unwrap(std::move(r), "calibrate");
  }
  std::optional<double> tau;
  if (r.ok()) {
    tau = r.value().time_offset;
  } else {
    Result<invariants::TimeAlignment> a =
        invariants::estimate_time_offset(*hand, *eye, co.alignment);
    if (a.ok()) tau = a.value().offset;
  }
  if (!tau) return unwrap(std::move(r), "calibrate");
  calibrate::ConventionOptions cvo;
  cvo.step = co.motion_step;  // window: the check's own (2 s), longer than the pipeline's
  const calibrate::ConventionCheck c = calibrate::check_stream_conventions(*hand, *eye, *tau, cvo);
  if (c.unrelated) throw DataError(calibrate::unrelated_error(c), "conventions");
  // The check's closed-form fit refused the logs as given as degenerate: no X is determined, so
  // that is the answer (exit 1), not an inconclusive check followed by calibrate's result (on
  // logs rotating by 1e-7 rad that was X with |t| ~ 150 m before Batch's min_rotation_spread).
  if (c.degenerate) {
    throw DataError(Error{ErrorCode::kDegenerateMotion,
                          "X is not determined by the motions (" + std::to_string(c.motions) +
                              " paired 2 s windows at time offset " + std::to_string(*tau) +
                              " s): " + c.checked[0].error},
                    "calibrate");
  }
  const bool apply = c.mistake && mode == calibrate::ConventionMode::kAuto;
  if (c.mistake && !apply) {
    throw DataError(calibrate::convention_error(c, hand_flag, eye_flag), "conventions");
  }
  if (apply) {
    if (c.invert_hand) *hand = calibrate::inverted(*hand);
    if (c.invert_eye) *eye = calibrate::inverted(*eye);
    warn("--conventions auto: the " + std::string(c.invert_eye ? "eye" : "hand") +
         " log fits as its inverse (" + c.summary + "); calibrating with it inverted");
    r = calibrate::calibrate(*hand, *eye, co);
  }
  *conventions = conventions_json(mode, &c, hand_flag, eye_flag, apply);
  return unwrap(std::move(r), "calibrate");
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
