// The result JSON of `axxb calibrate` (see calibration_json.h). Moved here from
// cli/cmd_calibrate.cc unchanged (same keys, same values), so that the CLI and the Python module
// share it.
#include "axxb/report/calibration_json.h"

#include <cmath>
#include <nlohmann/json.hpp>

#include "axxb/batch/batch.h"
#include "axxb/lie/core.h"
#include "axxb/report/conventions_json.h"
#include "axxb/report/json_values.h"

namespace axxb::report {
namespace {

using Json = nlohmann::json;

Json nan_to_null(double x) { return std::isfinite(x) ? Json(x) : Json(); }

Json residual_json(const calibrate::ResidualStats& r) {
  Json j;
  j["count"] = r.count;
  j["rotation_rms_deg"] = r.rotation_rms_deg;
  j["translation_rms_mm"] = r.translation_rms * 1000;
  j["rotation_median_deg"] = r.rotation_median_deg;
  j["translation_median_mm"] = r.translation_median * 1000;
  j["rotation_max_deg"] = r.rotation_max_deg;
  j["translation_max_mm"] = r.translation_max * 1000;
  return j;
}

Json alignment_json(const invariants::TimeAlignment& a) {
  Json j;
  j["time_offset"] = a.offset;
  j["time_offset_std"] = nan_to_null(a.offset_sigma);
  j["signal"] = a.signal == invariants::InvariantSignal::kTranslation ? "translation" : "rotation";
  j["peak"] = a.peak;
  j["second_peak"] = a.second_peak;
  j["peak_ratio"] = a.peak_ratio;
  j["peak_curvature"] = a.peak_curvature;
  j["overlap_samples"] = a.overlap_samples;
  j["segments_used"] = a.segments_used;
  return j;
}

}  // namespace

nlohmann::json conventions_json(calibrate::ConventionMode mode, const calibrate::ConventionCheck* c,
                                bool hand_flag, bool eye_flag, bool applied,
                                const std::string& note) {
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
      if (h.X) {
        hj["rotation_median_deg"] = h.rotation_median_deg;
        hj["rotation_rms_deg"] = h.rotation_rms_deg;
        hj["translation_median_mm"] = h.translation_median * 1000;
        hj["ratio_to_noise"] = h.ratio;
      } else {
        hj["error"] = calibrate::describe(h.error);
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

nlohmann::json conventions_json(const calibrate::ConventionRecord& r, bool hand_flag,
                                bool eye_flag) {
  if (!r.check) {
    return conventions_json(r.mode, nullptr, hand_flag, eye_flag, false, "not checked");
  }
  return conventions_json(r.mode, &*r.check, hand_flag, eye_flag,
                          r.inverted_hand || r.inverted_eye);
}

std::string calibration_json(const calibrate::Calibration& c, const CalibrationJsonInputs& in) {
  Json j;
  j["X"] = pose_json(c.X);
  j["method"] = "calibrate";
  j["time_offset"] = c.time_offset;
  j["time_offset_std"] = nan_to_null(c.time_offset_std);
  j["time_offset_convention"] = "an eye pose stamped s was taken at hand-log time s + time_offset";
  j["verdict"] = verdict_json(c.verdict);
  j["conventions"] = conventions_json(c.conventions, in.hand_flag, in.eye_flag);
  j["W"] = pose_json(c.W);
  j["covariance"] = c.covariance ? matrix_json(*c.covariance) : Json();
  j["covariance_W"] = c.covariance_W ? matrix_json(*c.covariance_W) : Json();
  j["covariance_iid"] = c.covariance_iid ? matrix_json(*c.covariance_iid) : Json();
  j["covariance_W_iid"] = c.covariance_W_iid ? matrix_json(*c.covariance_W_iid) : Json();
  j["time_offset_std_iid"] = nan_to_null(c.time_offset_std_iid);
  j["covariance_order"] = "omega_x omega_y omega_z v_x v_y v_z (right perturbation X exp(delta))";
  Json r = residual_json(c.residuals);
  r["inliers"] = c.inliers;
  r["correspondences"] = c.correspondences;
  r["inlier_fraction"] = c.inlier_fraction;
  r["sigma_rotation_deg"] = c.sigma_rotation * 180 / kPi;
  r["sigma_translation_mm"] = c.sigma_translation * 1000;
  r["all_correspondences"] = residual_json(c.residuals_all);
  r["definition"] =
      "E_k = Q_k^-1 W P(s_k + time_offset) X: rotation angle of E_k and |t of E_k|, over the "
      "inliers; mm = the logs' length unit x 1000 (mm for logs in metres)";
  j["residuals"] = r;

  const calibrate::CalibrationDiagnostics& d = c.diagnostics;
  Json dj;
  dj["alignment"] = alignment_json(d.alignment);
  Json b;
  b["ok"] = d.batch.ok();
  b["error"] = calibrate::describe(d.batch.error);
  b["motions_hand"] = d.batch.n_A;
  b["motions_eye"] = d.batch.n_B;
  if (d.batch.X) b["X"] = pose_json(*d.batch.X);
  if (d.batch.diagnostics) {
    b["method_used"] = batch::to_string(d.batch.diagnostics->method_used);
    b["candidate_margin"] = d.batch.diagnostics->candidate_margin;
    b["predicted_error_c"] = nan_to_null(d.batch.diagnostics->predicted_error_c);
  }
  b["median_rotation_deg"] = d.batch.median_rotation_deg;
  b["median_translation_mm"] = d.batch.median_translation * 1000;
  dj["batch"] = b;
  Json cj;
  cj["ok"] = d.correspondence.ok();
  cj["error"] = calibrate::describe(d.correspondence.error);
  cj["pairs"] = d.correspondence.pairs;
  if (d.correspondence.X) cj["X"] = pose_json(*d.correspondence.X);
  cj["median_rotation_deg"] = d.correspondence.median_rotation_deg;
  cj["median_translation_mm"] = d.correspondence.median_translation * 1000;
  dj["correspondence"] = cj;
  dj["initial_route"] = calibrate::to_string(d.initial_route);
  dj["initial_time_offset"] = d.initial_time_offset;
  dj["eye_stamp_jitter"] = d.eye_stamp_jitter;  // s, estimated from the stamp intervals
  dj["hand_stamp_jitter"] = d.hand_stamp_jitter;
  dj["time_offset_std_sandwich"] = nan_to_null(d.time_offset_std_sandwich);  // s
  dj["time_offset_std_blocks"] = nan_to_null(d.time_offset_std_blocks);      // s
  dj["time_offset_std_hac"] = nan_to_null(d.time_offset_std_hac);            // s
  const calibrate::CovarianceEstimator& ce = d.covariance_estimator;
  dj["covariance_estimator"] = {{"name", ce.name},
                                {"autocorrelation_time_s", ce.autocorrelation_time_s},
                                {"bandwidth_s", ce.bandwidth_s},
                                {"kernel", "bartlett"},
                                {"fixed_b_factor", ce.fixed_b_factor},
                                {"equivalent_dof", ce.equivalent_dof},
                                {"small_sample_factor_X", ce.small_sample_factor_X},
                                {"inflation_X", ce.inflation_X},
                                {"halves_scale", ce.halves_scale}};
  if (c.halves) {
    const calibrate::HalvesAgreement& h = *c.halves;
    dj["halves"] = {{"split_time", h.split_time},
                    {"inliers_first", h.inliers_first},
                    {"inliers_second", h.inliers_second},
                    {"rotation_deg", h.rotation_deg},
                    {"translation_mm", h.translation * 1000},
                    {"d2", nan_to_null(h.d2)},
                    {"d2_iid", nan_to_null(h.d2_iid)},
                    {"tau_z", nan_to_null(h.tau_z)},
                    {"tau_z_iid", nan_to_null(h.tau_z_iid)},
                    {"seconds", h.seconds}};
  } else {
    dj["halves"] = Json();
  }
  dj["eye_samples"] = d.eye_samples;
  dj["dropped_outside_hand_log"] = d.dropped_outside;
  dj["dropped_in_hand_gaps"] = d.dropped_gap;
  Json stages = Json::array();
  for (const calibrate::RefineStage& s : d.stages) {
    Json sj;
    sj["name"] = s.name;
    sj["loss"] = s.loss;
    sj["residual_blocks"] = s.residual_blocks;
    sj["iterations"] = s.iterations;
    sj["initial_cost"] = s.initial_cost;
    sj["final_cost"] = s.final_cost;
    sj["converged"] = s.converged;
    sj["termination"] = s.termination;
    sj["sigma_rotation_rad"] = s.sigma_rotation;
    sj["sigma_translation"] = s.sigma_translation;
    stages.push_back(sj);
  }
  dj["refinement"] = stages;
  dj["seconds"] = d.total_seconds;
  dj["stage_seconds"] = d.stage_seconds;
  Json warnings = Json::array();
  for (const std::string& w : in.input_warnings) warnings.push_back(w);
  for (const std::string& w : d.warnings) warnings.push_back(w);
  dj["warnings"] = warnings;
  j["diagnostics"] = dj;
  if (in.hand_path) j["hand"] = *in.hand_path;
  if (in.eye_path) j["eye"] = *in.eye_path;
  // File names need not be UTF-8; plain dump() would throw (type_error 316) after the whole
  // calibration. Invalid bytes become U+FFFD.
  return j.dump(-1, ' ', false, Json::error_handler_t::replace);
}

}  // namespace axxb::report
