// `axxb calibrate --hand H --eye E`: X, the time offset and W from two unsynchronized stamped
// pose logs, without being told the correspondence (axxb/calibrate/calibrate.h; docs/math.md 7).
#include <chrono>
#include <cmath>
#include <limits>
#include <memory>
#include <optional>

#include "axxb/calibrate/calibrate.h"
#include "axxb/io/file.h"
#include "axxb/io/setup.h"
#include "axxb/lie/robust_loss.h"
#include "axxb/report/calibration_json.h"
#include "axxb/report/html_report.h"
#include "commands.h"
#include "common.h"
#include "conventions_cli.h"
#include "option_limits.h"
#include "progress.h"

namespace axxb::cli {
namespace {

struct CalibrateCliOptions {
  PoseInput hand, eye;
  std::string bag;  // --bag FILE: --hand and --eye are sources in it
  std::string out;
  double max_offset = std::numeric_limits<double>::infinity();
  double window = 0.5;
  double alignment_window = 0.1;
  std::string loss = "cauchy";
  bool fixed_offset = false;
  std::string conventions = "check";  // --conventions off|check|auto
  std::string report;                 // --report FILE: the HTML report
  bool force = false;                 // --force: answer even when the verdict fails
  std::string setup = "eye-in-hand";  // --setup eye-in-hand|eye-to-hand (axxb/io/setup.h)
  bool no_halves = false;             // --no-split-halves
  bool iid_covariance = false;        // --iid-covariance
  bool no_halves_scale = false;       // --no-halves-scale
  int threads = 0;                    // --threads (0: all cores)
};

int run_calibrate(const CalibrateCliOptions& o) {
  if (o.report == "-") throw InvalidArgument("--report needs a file name (the report is HTML)");
  std::vector<FileArg> outputs = {{"--out", o.out}};
  if (!o.report.empty()) outputs.push_back({"--report", o.report});
  std::vector<FileArg> inputs = {{"--bag", o.bag}};
  if (o.bag.empty()) inputs = {{"--hand", o.hand.path}, {"--eye", o.eye.path}};
  check_files(inputs, outputs);
  const std::string hand_name = input_name(o.hand), eye_name = input_name(o.eye);
  calibrate::CalibrateOptions co;
  co.window = o.window;
  co.alignment.window = o.alignment_window;
  // Infinite (the default, not given): every offset; a given bound is finite (its check).
  if (std::isfinite(o.max_offset)) co.alignment.max_offset = o.max_offset;
  const std::optional<RobustLoss> loss = parse_robust_loss(o.loss);
  if (!loss) throw InvalidArgument("--loss must be cauchy, huber or none, got '" + o.loss + "'");
  co.loss = *loss;
  co.refine_time_offset = !o.fixed_offset;
  co.split_halves = !o.no_halves;
  co.correlated_covariance = !o.iid_covariance;
  co.halves_scale = !o.no_halves_scale;
  co.threads = o.threads;

  const auto read_start = std::chrono::steady_clock::now();
  io::PoseLog hl = read_poses(o.hand, 2);
  io::PoseLog el = read_poses(o.eye, 2);
  const double read_seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - read_start).count();
  // The poses move into the streams (one copy of each log in memory; hl and el keep their
  // warnings for the JSON).
  calibrate::PoseStream hand = stamped_stream(std::move(hl), hand_name);
  // Eye-to-hand: the solver's hand log is T_gripper_base (axxb/io/setup.h).
  const io::Setup setup = io::parse_setup(o.setup);
  io::hand_log_for_solver(setup, &hand.pose);
  const calibrate::PoseStream eye = stamped_stream(std::move(el), eye_name);
  co.conventions = calibrate::parse_convention_mode(o.conventions);
  co.caller_inverted_hand = o.hand.invert;
  co.caller_inverted_eye = o.eye.invert;
  co.force = true;  // a failed verdict is refused below, after the report is written
  Progress progress("calibrate", is_terminal(2) && !quiet(), std::cerr);
  co.progress = progress.callback();
  calibrate::Calibration c = unwrap(calibrate::calibrate(hand, eye, co), "calibrate");
  c.diagnostics.stage_seconds["read"] = read_seconds;
  std::string html;
  if (!o.report.empty()) {
    progress.update("report", 1.0);
    report::ReportInfo info;
    info.hand_name = hand_name;
    info.eye_name = eye_name;
    html = report::html_report(report::compute_report_data(hand, eye, c, co), c, info);
  }
  progress.finish();  // erase the line before any warning or result is printed
  if (c.conventions.inverted_eye || c.conventions.inverted_hand) {
    warn("--conventions auto: the " + std::string(c.conventions.inverted_eye ? "eye" : "hand") +
         " log fits as its inverse (" + c.conventions.check->summary +
         "); calibrated with it inverted");
  }
  for (const std::string& w : c.diagnostics.warnings) warn(w);
  if (!o.report.empty()) io::write_file_atomic(o.report, html);
  if (!c.verdict.ok() && !o.force) throw DataError(c.verdict.refusal("X"), "calibrate");
  for (const Check& k : c.verdict.checks) {
    if (!k.ok) {
      warn((k.warning ? "" : "--force: ") + k.name + ": " + k.message + " (" + k.advice + ")");
    }
  }

  // The JSON shared with the Python module (report/calibration_json.h).
  report::CalibrationJsonInputs in;
  in.hand_path = hand_name;
  in.eye_path = eye_name;
  in.hand_flag = o.hand.invert;
  in.eye_flag = o.eye.invert;
  in.input_warnings = hl.warnings;
  in.input_warnings.insert(in.input_warnings.end(), el.warnings.begin(), el.warnings.end());
  write_json_output(with_setup(Json::parse(report::calibration_json(c, in)), setup), o.out);
  return kExitOk;
}

void setup_calibrate(CLI::App& app) {
  CLI::App* sub = app.add_subcommand(
      "calibrate",
      "X = T_hand_eye, the time offset and W = T_world_base from two unsynchronized stamped "
      "logs (hand P = T_base_hand, eye Q = T_world_eye, Q(s) = W P(s + time_offset) X), "
      "without correspondence: invariant time alignment, Batch initial X, joint Ceres "
      "refinement (docs/math.md 7)");
  auto o = std::make_shared<CalibrateCliOptions>();
  sub->add_option("--hand", o->hand.path,
                  "Hand log P(t) = T_base_hand (TUM or CSV t,x,y,z,qx,qy,qz,qw); with --bag a "
                  "source in the bag, e.g. base_link:tool0")
      ->required();
  sub->add_option("--eye", o->eye.path,
                  "Eye log Q(s) = T_world_eye (TUM or CSV); with --bag a source in the bag, "
                  "e.g. /camera/pose")
      ->required();
  add_bag_option(sub, &o->bag, {&o->hand, &o->eye}, "--hand and --eye");
  add_pose_format_options(sub, &o->hand, "hand", "the hand log");
  add_pose_format_options(sub, &o->eye, "eye", "the eye log");
  add_out_option(sub, &o->out);
  add_conventions_option(sub, &o->conventions);
  add_setup_option(sub, &o->setup);
  sub->add_option("--max-offset", o->max_offset,
                  "Search only offsets |time_offset| <= S seconds (default: every offset with "
                  "enough overlap)")
      ->check(positive_up_to(limits::kMaxSeconds));
  sub->add_option("--window", o->window, "Window D (s) of the relative motions for the initial X")
      ->default_val(0.5)
      ->check(positive_up_to(limits::kMaxSeconds));
  sub->add_option("--alignment-window", o->alignment_window,
                  "Window (s) of the invariant signals for the time alignment")
      ->default_val(0.1)
      ->check(positive_up_to(limits::kMaxSeconds));
  sub->add_option("--loss", o->loss,
                  "Robust loss of the first refinement stage: cauchy, huber, none")
      ->default_val("cauchy");
  sub->add_flag("--force", o->force,
                "Print the answer even when a verdict check fails (\"verdict\": {\"ok\": "
                "false}, exit 0); without it such data exit 1 with the failed checks");
  sub->add_flag("--no-split-halves", o->no_halves,
                "Skip the split-half check (diagnostics.halves: both halves of the eye log "
                "refitted; ~40 % of the run time)");
  sub->add_flag("--no-halves-scale", o->no_halves_scale,
                "Do not widen covariance by the halves' disagreement (max(1, d2 / 6); "
                "diagnostics.covariance_estimator.halves_scale)");
  sub->add_flag("--iid-covariance", o->iid_covariance,
                "Report the i.i.d. covariance as \"covariance\" (no correlation model; "
                "docs/uncertainty.md)");
  sub->add_option("--threads", o->threads,
                  "Threads for the refinement and the split halves (0: all cores); the answer "
                  "is the same for any count")
      ->default_val(0)
      ->check(count_in(0, limits::kMaxThreads));
  sub->add_flag("--fixed-offset", o->fixed_offset,
                "Keep the time offset of the alignment (do not refine it with X and W)");
  sub->add_option("--report", o->report,
                  "Also write a self-contained HTML report to FILE (inline SVG plots: invariant "
                  "signals before/after alignment, cross-correlation, residuals over time, the "
                  "estimate with its 1-sigma; no network resources)");
  on_run(sub, [o] { return run_calibrate(*o); });
}

}  // namespace

AXXB_CLI_COMMAND(calibrate, 10, setup_calibrate)

}  // namespace axxb::cli
