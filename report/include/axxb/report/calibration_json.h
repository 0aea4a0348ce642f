// axxb/report/calibration_json.h: the JSON of a calibrate::Calibration, the one builder behind
// `axxb calibrate`'s output and the dict of the Python module's axxb.calibrate, so that both
// carry the same keys by construction.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "axxb/calibrate/calibrate.h"

namespace axxb::report {

/// What the result JSON records besides the calibration itself.
struct CalibrationJsonInputs {
  std::optional<std::string> hand_path;  ///< "hand" key (omitted when empty, e.g. arrays)
  std::optional<std::string> eye_path;   ///< "eye" key (omitted when empty)
  /// Reader warnings of the two logs; diagnostics.warnings lists them first, then the
  /// pipeline's own.
  std::vector<std::string> input_warnings;
  /// Whether the caller inverted the hand / eye log on reading (--invert-hand / --invert-eye):
  /// "conventions" states each log relative to its file.
  bool hand_flag = false;
  bool eye_flag = false;
};

/// The calibration as a JSON object (compact text, keys in sorted order, numbers in shortest
/// round-trip form, non-finite numbers as null). Keys (docs: README "Reading the result"):
///   "X", "W": pose objects {"matrix" 4x4 row-major, "translation" [3], "quaternion_xyzw" [4]
///     (Hamilton, w >= 0)}, X = T_hand_eye, W = T_world_base;
///   "method": "calibrate"; "time_offset" (s) and "time_offset_std" (s, null if unknown) with
///     "time_offset_convention": an eye pose stamped s was taken at hand-log time s + tau;
///   "covariance", "covariance_W": 6x6 (or null) of delta in X_true = X exp(delta), order
///     "covariance_order" = (omega, v), rad and the logs' length unit;
///   "residuals": inlier statistics of E_k = Q_k^-1 W P(s_k + tau) X (deg, mm = length unit x
///     1000), counts, sigmas and "all_correspondences";
///   "diagnostics": the alignment, Batch and correspondence stages, the refinement stages,
///     counts, wall time "seconds" and "warnings";
///   "verdict": {"ok", "checks": [...]} (axxb/lie/verdict.h; docs/trust.md);
///   "conventions": the convention check (conventions_json);
///   "hand", "eye": the input paths when given.
std::string calibration_json(const calibrate::Calibration& c, const CalibrationJsonInputs& inputs);

}  // namespace axxb::report
