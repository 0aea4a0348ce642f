// `axxb align --hand H --eye E`: the time offset (and with --drift a linear clock drift) between
// two stamped pose logs from invariant signals alone (no X needed; docs/math.md 7 (ii),
// axxb/invariants/time_alignment.h).
#include <algorithm>
#include <cmath>
#include <limits>
#include <memory>
#include <sstream>

#include "axxb/invariants/alignment_evidence.h"
#include "axxb/invariants/time_alignment.h"
#include "commands.h"
#include "common.h"
#include "option_limits.h"
#include "progress.h"

namespace axxb::cli {
namespace {

struct AlignCliOptions {
  PoseInput hand, eye;
  std::string out, write_aligned;
  bool drift = false;
  bool force = false;  // --force: answer even when the verdict fails
  double max_offset = std::numeric_limits<double>::infinity();
  double window = 0.1;
  double step = 0.005;
  double max_drift_ppm = invariants::TimeAlignmentOptions{}.max_drift * 1e6;
  bool max_drift_given = false;
};

std::string num(double x) {
  std::ostringstream s;
  s.precision(6);
  s << x;
  return s.str();
}

// Refuses (exit 2), once the logs' spans are known and before any signal is sampled, a --step
// whose grid would exceed limits::kMaxGridPoints, and a --drift search with more candidates
// than limits::kMaxDriftCandidates (each candidate is a full offset search).
void check_grid_size(const invariants::PoseStream& hand, const invariants::PoseStream& eye,
                     const invariants::TimeAlignmentOptions& ao) {
  const double span = std::max(hand.back() - hand.front(), eye.back() - eye.front());
  const double points = span / ao.step;
  if (points > limits::kMaxGridPoints) {
    throw InvalidArgument("--step " + num(ao.step) + ": the logs span " + num(span) +
                          " s, a grid of " + num(points) + " points (at most " +
                          num(limits::kMaxGridPoints) +
                          "); use --step >= " + num(span / limits::kMaxGridPoints));
  }
  if (!ao.estimate_drift) return;
  // The library's drift grid step: step / (2 T), T the searched part of the eye signal.
  const double searched = std::min(eye.back() - eye.front(), ao.drift_search_duration);
  const double dstep = ao.step / (2 * searched);
  const double candidates = 2 * std::ceil(ao.max_drift / dstep) + 1;
  if (candidates > limits::kMaxDriftCandidates) {
    throw InvalidArgument("--max-drift " + num(ao.max_drift * 1e6) + " ppm with --step " +
                          num(ao.step) + " s: " + num(candidates) + " drift candidates (at most " +
                          num(limits::kMaxDriftCandidates) +
                          "); lower --max-drift or raise --step");
  }
}

nlohmann::json finite_or_null(double x) {
  return std::isfinite(x) ? nlohmann::json(x) : nlohmann::json();
}

int run_align(const AlignCliOptions& o) {
  std::vector<FileArg> outputs = {{"--out", o.out}};
  if (!o.write_aligned.empty()) outputs.push_back({"--write-aligned", o.write_aligned});
  check_files({{"--hand", o.hand.path}, {"--eye", o.eye.path}}, outputs);
  if (o.max_drift_given && !o.drift) throw InvalidArgument("--max-drift needs --drift");
  invariants::TimeAlignmentOptions ao;
  ao.window = o.window;
  ao.step = o.step;
  ao.estimate_drift = o.drift;
  ao.max_drift = o.max_drift_ppm * 1e-6;
  // Infinite (the default, not given): every offset; a given bound is finite (its check).
  if (std::isfinite(o.max_offset)) ao.max_offset = o.max_offset;
  const io::PoseLog hl = read_poses(o.hand, 2);
  const io::PoseLog el = read_poses(o.eye, 2);
  const invariants::PoseStream hand = stamped_stream(hl, o.hand.path);
  const invariants::PoseStream eye = stamped_stream(el, o.eye.path);
  check_grid_size(hand, eye, ao);
  Progress progress("align", is_terminal(2) && !quiet(), std::cerr);  // cli/progress.h
  progress.update(o.drift ? "time offset and drift" : "time offset", -1);
  const invariants::TimeAlignment a =
      unwrap(invariants::estimate_time_offset(hand, eye, ao), "align");
  progress.finish();
  const Verdict verdict = invariants::alignment_verdict(a, hand, eye, ao);
  if (!verdict.ok() && !o.force) throw DataError(verdict.refusal("the time offset"), "align");
  for (const Check& k : verdict.checks) {
    if (!k.ok) warn("--force: " + k.name + ": " + k.message + " (" + k.advice + ")");
  }

  nlohmann::json j;
  j["time_offset"] = a.offset;
  j["verdict"] = report::verdict_json(verdict);
  j["time_offset_std"] = finite_or_null(a.offset_sigma);
  j["drift"] = a.drift;
  j["drift_std"] = o.drift ? finite_or_null(a.drift_sigma) : nlohmann::json();
  j["drift_ppm"] = a.drift * 1e6;
  j["drift_estimated"] = o.drift;
  if (o.drift) j["max_drift_ppm"] = o.max_drift_ppm;
  j["reference_time"] = a.reference_time;
  j["model"] =
      "an eye pose stamped s was taken at hand-log time s + time_offset + drift (s - "
      "reference_time)";
  nlohmann::json conf;
  conf["peak"] = a.peak;
  conf["second_peak"] = a.second_peak;
  conf["peak_ratio"] = a.peak_ratio;
  conf["peak_curvature"] = a.peak_curvature;
  conf["overlap_samples"] = a.overlap_samples;
  conf["segments_used"] = a.segments_used;
  j["confidence"] = conf;
  j["signal"] = a.signal == invariants::InvariantSignal::kTranslation ? "translation" : "rotation";
  nlohmann::json seg = nlohmann::json::array();
  for (std::size_t k = 0; k < a.segment_times.size() && k < a.segment_offsets.size(); ++k) {
    seg.push_back({{"time", a.segment_times[k]}, {"offset", a.segment_offsets[k]}});
  }
  j["segments"] = seg;
  j["window"] = o.window;
  j["step"] = o.step;
  j["hand"] = o.hand.path;
  j["eye"] = o.eye.path;
  nlohmann::json warnings = nlohmann::json::array();
  for (const std::string& w : hl.warnings) warnings.push_back(w);
  for (const std::string& w : el.warnings) warnings.push_back(w);
  j["warnings"] = warnings;

  if (!o.write_aligned.empty()) {
    // Eye stamps mapped onto the hand clock; the poses are unchanged. A drift of a few hundred
    // ppm cannot reorder stamps, but check rather than write an unsorted log.
    std::vector<double> t(eye.size());
    for (std::size_t k = 0; k < eye.size(); ++k) {
      t[k] = eye.t[k] + a.offset + a.drift * (eye.t[k] - a.reference_time);
      if (k > 0 && !(t[k] > t[k - 1])) {
        throw DataError(Error{ErrorCode::kInconsistent, "re-stamped eye log is not increasing"},
                        "align");
      }
    }
    std::ostringstream c1, c2;
    c1.precision(17);
    c2.precision(17);
    c1 << "eye log " << o.eye.path << " re-stamped on the hand clock of " << o.hand.path;
    c2 << "t_hand = s + " << a.offset << " + " << a.drift << " (s - " << a.reference_time << ")";
    io::write_tum_file(o.write_aligned, t, eye.pose, {c1.str(), c2.str()});
    j["aligned_eye_log"] = o.write_aligned;
  }
  write_json_output(j, o.out);
  return kExitOk;
}

void setup_align(CLI::App& app) {
  CLI::App* sub = app.add_subcommand(
      "align",
      "Time offset (and with --drift a linear clock drift) between a hand and an eye log from "
      "invariant signals; needs no X (docs/math.md 7 (ii))");
  auto o = std::make_shared<AlignCliOptions>();
  sub->add_option("--hand", o->hand.path, "Hand log (reference clock), TUM or CSV")->required();
  sub->add_option("--eye", o->eye.path, "Eye log, TUM or CSV")->required();
  add_pose_format_options(sub, &o->hand, "hand", "the hand log");
  add_pose_format_options(sub, &o->eye, "eye", "the eye log");
  add_out_option(sub, &o->out);
  sub->add_option("--write-aligned", o->write_aligned,
                  "Write the eye log re-stamped on the hand clock (TUM, atomically)");
  sub->add_flag("--force", o->force,
                "Print the offset even when its verdict fails (\"verdict\": {\"ok\": false}, exit "
                "0); without it an offset no stronger than chance exits 1");
  sub->add_flag("--drift", o->drift,
                "Estimate a linear clock drift too: hand time = s + offset + drift (s - s0)");
  sub->add_option("--max-offset", o->max_offset,
                  "Search only offsets |time_offset| <= S seconds (default: every offset with "
                  "enough overlap)")
      ->check(positive_up_to(limits::kMaxSeconds));
  sub->add_option("--max-drift", o->max_drift_ppm,
                  "With --drift: search drifts |drift| <= PPM (parts per million)")
      ->capture_default_str()
      ->check(positive_up_to(limits::kMaxDriftPpm))
      ->each([o](const std::string&) { o->max_drift_given = true; });
  sub->add_option("--window", o->window, "Window D (s) of the invariant signals")
      ->default_val(0.1)
      ->check(positive_up_to(limits::kMaxSeconds));
  sub->add_option("--step", o->step,
                  "Grid step h (s) of the invariant signals (at most " +
                      std::to_string(static_cast<long>(limits::kMaxGridPoints)) +
                      " grid points over the logs)")
      ->default_val(0.005)
      ->check(positive_up_to(limits::kMaxSeconds));
  on_run(sub, [o] { return run_align(*o); });
}

}  // namespace

AXXB_CLI_COMMAND(align, 20, setup_align)

}  // namespace axxb::cli
