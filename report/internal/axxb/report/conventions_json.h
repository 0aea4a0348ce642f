// axxb/report/conventions_json.h: the "conventions" object of a result (calibrate's, and the
// CLI's `solve --hand --eye`), defined in src/calibration_json.cc. Internal to the build, like
// json_values.h (it exposes nlohmann-json).
#pragma once

#include <nlohmann/json.hpp>
#include <string>

#include "axxb/calibrate/calibrate.h"
#include "axxb/calibrate/conventions.h"

namespace axxb::report {

/// The mode, the state of each log relative to its file ("as-is" or "inverted", after the
/// --invert-* flags hand_flag / eye_flag and what auto applied), and every fitted hypothesis with
/// its residual (relative to the logs as read). c may be null (not checked; note then says why).
nlohmann::json conventions_json(calibrate::ConventionMode mode, const calibrate::ConventionCheck* c,
                                bool hand_flag, bool eye_flag, bool applied,
                                const std::string& note = "");

/// The same from calibrate's record of what its convention stage did.
nlohmann::json conventions_json(const calibrate::ConventionRecord& record, bool hand_flag,
                                bool eye_flag);

}  // namespace axxb::report
