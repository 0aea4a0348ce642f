// `axxb calibrate --hand H --eye E`: X, the time offset and W from two unsynchronized stamped
// pose logs, without being told the correspondence (axxb/calibrate/calibrate.h; MATH.md 7).
#include <cmath>
#include <limits>
#include <memory>

#include "axxb/batch/batch.h"
#include "axxb/calibrate/calibrate.h"
#include "commands.h"
#include "common.h"

namespace axxb::cli {
namespace {

struct CalibrateCliOptions {
  PoseInput hand, eye;
  std::string out;
  double max_offset = std::numeric_limits<double>::infinity();
  double window = 0.5;
  double alignment_window = 0.1;
  std::string loss = "cauchy";
  bool fixed_offset = false;
};

nlohmann::json residual_json(const calibrate::ResidualStats& r) {
  nlohmann::json j;
  j["count"] = r.count;
  j["rotation_rms_deg"] = r.rotation_rms_deg;
  j["translation_rms_mm"] = r.translation_rms * 1000;
  j["rotation_median_deg"] = r.rotation_median_deg;
  j["translation_median_mm"] = r.translation_median * 1000;
  j["rotation_max_deg"] = r.rotation_max_deg;
  j["translation_max_mm"] = r.translation_max * 1000;
  return j;
}

nlohmann::json nan_to_null(double x) {
  return std::isfinite(x) ? nlohmann::json(x) : nlohmann::json();
}

nlohmann::json alignment_json(const invariants::TimeAlignment& a) {
  nlohmann::json j;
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

int run_calibrate(const CalibrateCliOptions& o) {
  check_output(o.out);
  calibrate::CalibrateOptions co;
  co.window = o.window;
  co.alignment.window = o.alignment_window;
  if (std::isfinite(o.max_offset)) {
    if (!(o.max_offset > 0)) throw InvalidArgument("--max-offset must be positive");
    co.alignment.max_offset = o.max_offset;
  }
  if (o.loss == "cauchy") {
    co.loss = calibrate::RobustLoss::kCauchy;
  } else if (o.loss == "huber") {
    co.loss = calibrate::RobustLoss::kHuber;
  } else if (o.loss == "none") {
    co.loss = calibrate::RobustLoss::kNone;
  } else {
    throw InvalidArgument("--loss must be cauchy, huber or none, got '" + o.loss + "'");
  }
  co.refine_time_offset = !o.fixed_offset;

  const io::PoseLog hl = read_poses(o.hand, 2);
  const io::PoseLog el = read_poses(o.eye, 2);
  const calibrate::PoseStream hand = stamped_stream(hl, o.hand.path);
  const calibrate::PoseStream eye = stamped_stream(el, o.eye.path);
  const calibrate::Calibration c = unwrap(calibrate::calibrate(hand, eye, co), "calibrate");
  for (const std::string& w : c.diagnostics.warnings) warn(w);

  nlohmann::json j;
  j["X"] = pose_json(c.X);
  j["method"] = "calibrate";
  j["time_offset"] = c.time_offset;
  j["time_offset_std"] = nan_to_null(c.time_offset_std);
  j["time_offset_convention"] = "an eye pose stamped s was taken at hand-log time s + time_offset";
  j["W"] = pose_json(c.W);
  j["covariance"] = c.covariance ? matrix_json(*c.covariance) : nlohmann::json();
  j["covariance_W"] = c.covariance_W ? matrix_json(*c.covariance_W) : nlohmann::json();
  j["covariance_order"] = "omega_x omega_y omega_z v_x v_y v_z (right perturbation X exp(delta))";
  nlohmann::json r = residual_json(c.residuals);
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
  nlohmann::json dj;
  dj["alignment"] = alignment_json(d.alignment);
  nlohmann::json b;
  b["ok"] = d.batch.ok;
  b["error"] = d.batch.error;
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
  nlohmann::json cj;
  cj["ok"] = d.correspondence.ok;
  cj["error"] = d.correspondence.error;
  cj["pairs"] = d.correspondence.pairs;
  if (d.correspondence.X) cj["X"] = pose_json(*d.correspondence.X);
  cj["median_rotation_deg"] = d.correspondence.median_rotation_deg;
  cj["median_translation_mm"] = d.correspondence.median_translation * 1000;
  dj["correspondence"] = cj;
  dj["initial_route"] = d.initial_route;
  dj["initial_time_offset"] = d.initial_time_offset;
  dj["eye_samples"] = d.eye_samples;
  dj["dropped_outside_hand_log"] = d.dropped_outside;
  dj["dropped_in_hand_gaps"] = d.dropped_gap;
  nlohmann::json stages = nlohmann::json::array();
  for (const calibrate::RefineStage& s : d.stages) {
    nlohmann::json sj;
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
  nlohmann::json warnings = nlohmann::json::array();
  for (const std::string& w : hl.warnings) warnings.push_back(w);
  for (const std::string& w : el.warnings) warnings.push_back(w);
  for (const std::string& w : d.warnings) warnings.push_back(w);
  dj["warnings"] = warnings;
  j["diagnostics"] = dj;
  j["hand"] = o.hand.path;
  j["eye"] = o.eye.path;
  write_json_output(j, o.out);
  return kExitOk;
}

void setup_calibrate(CLI::App& app) {
  CLI::App* sub = app.add_subcommand(
      "calibrate",
      "X = T_hand_eye, the time offset and W = T_world_base from two unsynchronized stamped "
      "logs (hand P = T_base_hand, eye Q = T_world_eye, Q(s) = W P(s + time_offset) X), "
      "without correspondence: invariant time alignment, Batch initial X, joint Ceres "
      "refinement (MATH.md 7)");
  auto o = std::make_shared<CalibrateCliOptions>();
  sub->add_option("--hand", o->hand.path,
                  "Hand log P(t) = T_base_hand (TUM or CSV t,x,y,z,qx,qy,qz,qw)")
      ->required();
  sub->add_option("--eye", o->eye.path, "Eye log Q(s) = T_world_eye (TUM or CSV)")->required();
  add_pose_format_options(sub, &o->hand, "hand", "the hand log");
  add_pose_format_options(sub, &o->eye, "eye", "the eye log");
  add_out_option(sub, &o->out);
  sub->add_option("--max-offset", o->max_offset,
                  "Search only offsets |time_offset| <= S seconds (default: every offset with "
                  "enough overlap)");
  sub->add_option("--window", o->window, "Window D (s) of the relative motions for the initial X")
      ->default_val(0.5);
  sub->add_option("--alignment-window", o->alignment_window,
                  "Window (s) of the invariant signals for the time alignment")
      ->default_val(0.1);
  sub->add_option("--loss", o->loss,
                  "Robust loss of the first refinement stage: cauchy, huber, none")
      ->default_val("cauchy");
  sub->add_flag("--fixed-offset", o->fixed_offset,
                "Keep the time offset of the alignment (do not refine it with X and W)");
  on_run(sub, [o] { return run_calibrate(*o); });
}

}  // namespace

AXXB_CLI_COMMAND(calibrate, 10, setup_calibrate)

}  // namespace axxb::cli
