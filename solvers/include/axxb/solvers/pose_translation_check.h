// axxb/solvers/pose_translation_check.h: the translation half of the convention check for
// paired absolute poses (header only). check_pose_conventions (conventions.h) scores each
// hypothesis by its rotation residual against the rotation noise; when the hand orientations
// vary little, an inverted log is rotationally almost as consistent as the right one, and the
// rotation test passes it. On data/usda_ds1 (hand rotations within 33 deg of each other) the eye
// log passed inverted scores 1.12 x the noise and is accepted, while its translation residual
// is 20 x that of the logs as given (data/usda_ds1/README.md: 388 mm against 19 mm).
//
// This check fits each hypothesis (as given, eye inverted, hand inverted) with park-martin and
// compares the per-pose translation residuals of Q_k = W P_k X (pose_noise; units
// cancel in the ratio). The logs as given are refused when an inverted hypothesis has a
// translation residual better_factor times smaller and a rotation residual no larger: a wrong
// convention cannot fit the translations better than the right one (there is no constant W
// and X for it), so the right logs are never refused by it. The fits run without a verdict
// (SolveOptions::run_verdict false): one hypothesis is wrong by design. solve_poses runs this
// check in its verdict ("conventions"); calibrate and the CLI include it from here.
#pragma once

#include <cstdio>
#include <string>
#include <vector>

#include "axxb/lie/se3.h"
#include "axxb/solvers/solvers.h"
#include "axxb/solvers/units.h"

namespace axxb::solvers {

/// An inverted hypothesis must fit the translations this many times better (the factor
/// check_pose_conventions uses for rotations, ConventionOptions::better_factor).
inline constexpr double kTranslationBetterFactor = 4.0;
/// All pairs for the fits up to this many poses (O(n^2) quaternion products), consecutive beyond.
inline constexpr std::size_t kTranslationCheckAllPairsMaxPoses = 2000;

struct TranslationConventionCheck {
  bool evaluated = false;  ///< every fit succeeded (else the check is silent)
  /// Per-pose residual RMS per axis (input length units, rad) of each hypothesis.
  PoseNoise as_is, eye_inverted, hand_inverted;
  bool mistake = false;
  bool invert_eye = false;  ///< the log auto inverts: always the eye log (see the code)
  std::string summary;      ///< one sentence with the numbers
};

/// Runs the check on paired poses P = T_base_hand, Q = T_world_eye. Precondition: equal sizes.
inline TranslationConventionCheck check_pose_translation_conventions(
    const std::vector<lie::Se3d>& P, const std::vector<lie::Se3d>& Q) {
  TranslationConventionCheck c;
  const PairMode mode =
      P.size() <= kTranslationCheckAllPairsMaxPoses ? PairMode::kAll : PairMode::kConsecutive;
  auto inverted = [](std::vector<lie::Se3d> L) {
    for (lie::Se3d& H : L) H = H.inverse();
    return L;
  };
  auto fit = [&](const std::vector<lie::Se3d>& Ph, const std::vector<lie::Se3d>& Qh,
                 PoseNoise* out) {
    SolveOptions unjudged;
    unjudged.run_verdict = false;
    unjudged.compute_covariance = false;
    const Result<HandEyeSolution> s = solve_poses(Method::kParkMartin, Ph, Qh, mode, unjudged);
    if (s.ok()) *out = pose_noise(Ph, Qh, s->X);
    return s.ok();
  };
  c.evaluated = fit(P, Q, &c.as_is) && fit(P, inverted(Q), &c.eye_inverted) &&
                fit(inverted(P), Q, &c.hand_inverted);
  if (!c.evaluated) return c;
  // The two inverted hypotheses are duals (conventions.h): their residuals differ only by the
  // frame they are measured in, which is no evidence; the eye log is the usual mistake.
  c.invert_eye = true;
  const PoseNoise& best =
      c.eye_inverted.translation <= c.hand_inverted.translation ? c.eye_inverted : c.hand_inverted;
  c.mistake = c.as_is.translation > kTranslationBetterFactor * best.translation &&
              best.rotation <= c.as_is.rotation;
  char buf[320];
  std::snprintf(buf, sizeof buf,
                "per-pose translation residual RMS %.4g as given, %.4g with the eye log "
                "inverted, %.4g with the hand log inverted (rotation %.3g, %.3g, %.3g deg)",
                c.as_is.translation, c.eye_inverted.translation, c.hand_inverted.translation,
                c.as_is.rotation * 57.29577951308232, c.eye_inverted.rotation * 57.29577951308232,
                c.hand_inverted.rotation * 57.29577951308232);
  c.summary = buf;
  return c;
}

}  // namespace axxb::solvers
