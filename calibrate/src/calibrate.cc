// calibrate(): the pipeline of calibrate.h as a sequence of stages (pipeline.h), each in its own
// source file; this file holds the order, the option checks and the convention stage.
#include "axxb/calibrate/calibrate.h"

#include <chrono>
#include <cmath>
#include <sstream>

#include "pipeline.h"

namespace axxb::calibrate {

namespace detail {

void check_options(const CalibrateOptions& o) {
  require(std::isfinite(o.window) && o.window > 0, "window must be positive and finite", o.window);
  require(std::isfinite(o.motion_step) && o.motion_step > 0,
          "motion_step must be positive and finite", o.motion_step);
  require(std::isfinite(o.max_gap) && o.max_gap >= 0, "max_gap must be >= 0", o.max_gap);
  require(std::isfinite(o.gap_factor) && o.gap_factor > 1, "gap_factor must be > 1", o.gap_factor);
  require(std::isfinite(o.loss_scale) && o.loss_scale > 0, "loss_scale must be positive",
          o.loss_scale);
  require(std::isfinite(o.inlier_threshold) && o.inlier_threshold > 0,
          "inlier_threshold must be positive", o.inlier_threshold);
  require(o.max_iterations > 0, "max_iterations must be positive", o.max_iterations);
  require(o.threads >= 0, "threads must be >= 0", o.threads);
  require(o.min_correspondences >= 2, "min_correspondences must be >= 2",
          static_cast<double>(o.min_correspondences));
  require(std::isfinite(o.covariance_bandwidth) && o.covariance_bandwidth >= 0,
          "covariance_bandwidth must be >= 0", o.covariance_bandwidth);
  require(o.min_sigma_rotation > 0 && o.min_sigma_translation > 0,
          "min_sigma_rotation and min_sigma_translation must be positive",
          std::min(o.min_sigma_rotation, o.min_sigma_translation));
}

void progress(const CalibrateOptions& o, const char* stage, double fraction) {
  if (o.progress) o.progress(stage, fraction);
}

namespace {

// The convention check at the alignment's offset (inverting a log keeps every invariant, so the
// offset does not depend on the conventions). kAuto inverts the chosen log into *storage and
// points *hand / *eye at it.
std::optional<Error> convention_stage(const PoseStream** hand, const PoseStream** eye, double tau0,
                                      const CalibrateOptions& o, ConventionRecord* rec,
                                      PoseStream* storage) {
  rec->mode = o.conventions;
  if (o.conventions == ConventionMode::kOff) return std::nullopt;
  ConventionOptions cvo;
  cvo.step = o.motion_step;  // window: the check's own (2 s), longer than the pipeline's
  const ConventionCheck c = check_stream_conventions(**hand, **eye, tau0, cvo);
  rec->check = c;
  if (c.unrelated) return unrelated_error(c);
  // The check's closed-form fit refused the logs as given as degenerate: no X is determined.
  if (c.degenerate) {
    return Error{ErrorCode::kDegenerateMotion,
                 "X is not determined by the motions (" + std::to_string(c.motions) +
                     " paired 2 s windows at time offset " + std::to_string(tau0) +
                     " s): " + describe(c.checked[0].error)};
  }
  if (!c.mistake) return std::nullopt;
  if (o.conventions == ConventionMode::kCheck) {
    return convention_error(c, o.caller_inverted_hand, o.caller_inverted_eye);
  }
  rec->inverted_hand = c.invert_hand;
  rec->inverted_eye = c.invert_eye;
  *storage = inverted(c.invert_eye ? **eye : **hand);
  (c.invert_eye ? *eye : *hand) = storage;
  return std::nullopt;
}

}  // namespace
}  // namespace detail

Result<Calibration> calibrate(const PoseStream& hand_in, const PoseStream& eye_in,
                              const CalibrateOptions& o) {
  detail::check_options(o);
  hand_in.validate();
  eye_in.validate();
  const auto t0 = std::chrono::steady_clock::now();
  std::map<std::string, double> seconds;  // of the stages before refine(), which times its own
  detail::StageClock clock(&seconds);

  // 1. Time offset (no X needed). The pipeline's model has no drift.
  detail::progress(o, "time alignment", 0.0);
  invariants::TimeAlignmentOptions ao = o.alignment;
  ao.estimate_drift = false;
  ao.threads = detail::thread_count(o);
  Result<invariants::TimeAlignment> al = invariants::estimate_time_offset(hand_in, eye_in, ao);
  if (!al.ok()) return with_context(al.error(), "time alignment");
  const double tau0 = al->offset;
  clock.lap("align");

  // 2. Conventions, then the initial X.
  ConventionRecord conventions;
  PoseStream inverted_log;
  const PoseStream* hand = &hand_in;
  const PoseStream* eye = &eye_in;
  if (auto e = detail::convention_stage(&hand, &eye, tau0, o, &conventions, &inverted_log)) {
    return *e;
  }
  clock.lap("conventions");
  detail::progress(o, "initial X", 0.15);
  // The hand log's model, outliers and noise, shared by the refinement and the halves; the
  // alignment rejected outliers with the same options, on the same log unless it was inverted.
  const detail::HandLog hand_log(*hand, o,
                                 conventions.inverted_hand ? nullptr : &al->hand_outlier_index);
  clock.lap("correspond");
  const Correspondences c = detail::correspond_with_gap(*hand, *eye, tau0, hand_log.gap);
  if (c.eye_index.size() < o.min_correspondences) {
    return detail::too_few_correspondences(c, tau0, o.min_correspondences);
  }
  const detail::InitialEstimate init = detail::initial_estimate(*hand, *eye, tau0, c, o);
  if (!init.ok()) {
    return Error{ErrorCode::kDegenerateMotion,
                 "no initial X: Batch: " + describe(init.batch.error) +
                     "; Park-Martin: " + describe(init.correspondence.error)};
  }

  clock.lap("seed");

  // 3-5. Correspondences, joint refinement, covariance.
  Result<Calibration> r =
      detail::refine_on(hand_log, *eye, InitialGuess{init.X(), tau0, std::nullopt}, o, &c);
  if (!r.ok()) return r;
  clock.skip();
  Calibration cal = std::move(r).value();
  cal.conventions = conventions;
  CalibrationDiagnostics& d = cal.diagnostics;
  for (const auto& [stage, s] : seconds) d.stage_seconds[stage] += s;
  detail::StageClock tail(&d.stage_seconds);
  d.alignment = *al;
  d.batch = init.batch;
  d.correspondence = init.correspondence;
  d.initial_route = init.route;

  // Split-half agreement (halves.cc), reported only; a failed half is a warning.
  if (o.split_halves) {
    Result<HalvesAgreement> h = detail::split_halves(hand_log, *eye, cal, o);
    if (h.ok())
      cal.halves = *h;
    else
      d.warnings.push_back("split halves: " + h.error().message);
  }
  // The i.i.d. estimate, when asked for, stays what it says it is.
  if (o.halves_scale && o.correlated_covariance) detail::scale_by_halves(&cal);
  tail.lap("halves");

  // 6. The verdict: refuse an answer the data do not determine, unless forced.
  cal.verdict = detail::calibration_verdict(*hand, *eye, cal, o);
  tail.lap("checks");
  d.total_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  if (!cal.verdict.ok() && !o.force) return cal.verdict.refusal("X");
  return cal;
}

}  // namespace axxb::calibrate
