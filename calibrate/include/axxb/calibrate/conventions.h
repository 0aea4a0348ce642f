// axxb/calibrate/conventions.h: the convention check (docs/math.md 11): is a pose log stored as the
// inverse transform? Detects it from the data, names the flag that fixes it, or fixes it.
//
// Model (docs/conventions.md): Q = W P X, A = P_i^-1 P_j, B = Q_i^-1 Q_j, so A X = X B.
// What the residuals of A X = X B can and cannot see (docs/robustness.md, "Convention check"):
//  * one log inverted (the file holds Q^-1 = T_eye_world, or P^-1 = T_hand_base): the motions of
//    the stored eye log are B' = Q_i Q_j^-1 = W P_i A^-1 P_i^-1 W^-1, a conjugate of A^-1 by a
//    rotation that changes with the hand pose P_i. The rotation angle and the screw slide of B'
//    equal those of A, so every invariant (and a tool that checks only invariants) agrees, but
//    no fixed X relates A and B' unless the hand orientation stays constant: the residual of the
//    best X is far above the noise. DETECTABLE.
//  * which of the two logs is inverted: NOT detectable. An inverted hand log fits exactly as well
//    as an inverted eye log, because the two hypotheses are duals: Q'^-1 = W' P X' is
//    Q' = X'^-1 P^-1 W'^-1, i.e. the hand-inverted model with X = W'^-1 and W = X'^-1. The check
//    names both flags; --conventions auto inverts the eye log (the usual mistake: camera-pose
//    estimators such as solvePnP return T_eye_world), which is wrong when the hand log was the
//    inverted one (then auto returns W^-1 as X; auto says so in its summary).
//  * both logs inverted: NOT detectable; it fits exactly (Q^-1 = X^-1 P^-1 W^-1, the dual
//    problem) and returns W^-1 as X.
//  * the two logs swapped (hand given as eye and eye as hand): NOT detectable; P = W^-1 Q X^-1
//    fits exactly with X^-1 (and the time offset changes sign).
//
// The test (docs/math.md 7 (i) for the invariants): over paired motions (A_k, B_k), the angle
// disagreement d_k = |theta(A_k) - theta(B_k)| is pure noise whatever X is and whichever log is
// inverted (inversion and conjugation keep the angle). For isotropic rotation noise of variance
// s^2 per axis in each motion, d_k is |N(0, 2 s^2)| (median 0.674 sqrt(2) s) and the rotation
// residual e_k = |log(R_X^T R_A R_X R_B^T)| of the right X is a chi with 3 dof times sqrt(2) s
// (median 1.538 sqrt(2) s), so the ratio of medians is 2.28. The check fits X in closed form
// (Park-Martin) for each hypothesis and scores it by
//   ratio = median(e_k) / (2.28 max(median(d_k), min_noise)),
// which is ~1 for the right convention. Medians, so a minority of outliers does not move it.
#pragma once

#include <cstddef>
#include <optional>
#include <string>
#include <vector>

#include "axxb/invariants/stream.h"
#include "axxb/lie/core.h"
#include "axxb/lie/se3.h"

namespace axxb::calibrate {

/// --conventions off | check | auto.
enum class ConventionMode { kOff, kCheck, kAuto };

/// "off", "check", "auto".
const char* to_string(ConventionMode mode);

/// Parses "off", "check" or "auto". Throws InvalidArgument naming the accepted values.
ConventionMode parse_convention_mode(const std::string& name);

struct ConventionOptions {
  /// Window D (s) of the paired motions of two streams (check_stream_conventions): eye motion
  /// Q(s_k)^-1 Q(s_j) between eye stamps s_k and s_j, s_j the first stamp >= s_k + D, hand
  /// motion P(s_k + tau)^-1 P(s_j + tau) (interpolated). Must be positive. Longer windows give
  /// larger motions, and a wrong convention's residual grows with them while the noise does
  /// not: on the ETH robot-arm logs the inverted-eye ratio is 5.4 at D = 0.5 s, 15.9 at 2 s
  /// (as given: 1.2 and 1.1).
  double window = 2.0;
  /// Spacing (s) of the motion grid. Must be positive.
  double step = 0.1;
  /// Stamp intervals longer than this (s) are gaps; motions touching one are skipped.
  /// 0: gap_factor times the stream's median period.
  double max_gap = 0;
  double gap_factor = 3.0;
  /// Paired absolute poses (check_pose_conventions): pairs (i, j) with 0 < j - i <= K, K the
  /// largest value that keeps at most max_motions pairs (at least consecutive pairs).
  std::size_t max_motions = 2000;
  /// A hypothesis is consistent with the noise when its ratio is at most this.
  double consistent_ratio = 3.0;
  /// An inverted log is reported only when its ratio is at least this many times smaller than
  /// the ratio of the logs as given.
  double better_factor = 4.0;
  /// Floor (rad) of the noise level median(d_k), so exact data give finite ratios.
  double min_noise = 1e-9;
  /// The motions are unrelated (no X can relate them, whatever the conventions) when the angle
  /// disagreement median(d_k) exceeds this fraction of max(median theta(A_k), median
  /// theta(B_k)) and that median angle is at least min_unrelated_angle (rad).
  double unrelated_fraction = 0.5;
  double min_unrelated_angle = 1e-3;
  /// Fit every hypothesis even when the logs as given are consistent (for diagnostics; by
  /// default the alternatives are fitted only when the logs as given are not consistent).
  bool evaluate_all = false;
};

/// One hypothesis about how the logs are stored, relative to the logs passed in.
struct ConventionHypothesis {
  bool invert_hand = false;
  bool invert_eye = false;
  bool evaluated = false;      ///< fitted (alternatives are skipped when the logs as given fit)
  std::optional<lie::Se3d> X;  ///< Park-Martin's X under this hypothesis (empty: `error`)
  std::optional<Error> error;  ///< why the closed-form fit was refused
  double rotation_median_deg = -1;  ///< median e_k (degrees)
  double rotation_rms_deg = -1;     ///< RMS e_k (degrees)
  double translation_median = -1;   ///< median |R_A t_X + t_A - R_X t_B - t_X| (length)
  double ratio = -1;                ///< median e_k / expected_residual
};

/// "as-is", "eye inverted", "hand inverted" or "both inverted".
const char* hypothesis_name(bool invert_hand, bool invert_eye);

/// What the check saw and concluded.
struct ConventionCheck {
  std::size_t motions = 0;    ///< paired motions scored
  double hand_angle_deg = 0;  ///< median theta(A_k) (degrees)
  double eye_angle_deg = 0;   ///< median theta(B_k) (degrees)
  /// The hand and eye motions cannot be related by any X (e.g. the hand rotates while the eye
  /// does not): their angles, which A X = X B keeps, disagree by more than unrelated_fraction.
  /// Not a convention mistake (inverting a log keeps the angles); see unrelated_error().
  bool unrelated = false;
  /// The closed-form fit of the logs as given was refused as degenerate motion (pure
  /// translations, too little rotation, parallel axes): X is not determined by these motions,
  /// whatever another estimator returns. checked[0].error holds the reason.
  bool degenerate = false;
  double noise_rotation_deg = 0;     ///< median d_k (degrees): the noise the data show
  double expected_residual_deg = 0;  ///< 2.28 max(median d_k, min_noise), degrees
  /// [as-is, eye inverted, hand inverted] (both inverted fits exactly like as-is and is not
  /// fitted).
  std::vector<ConventionHypothesis> checked;
  bool consistent = false;  ///< the logs as given fit within consistent_ratio
  bool mistake = false;     ///< not consistent, and one inverted log fits consistently and at
                            ///< least better_factor times better
  /// The hypothesis to apply (auto): as given unless `mistake`; then the eye log inverted,
  /// unless the hand-inverted fit is more than 2x better than the eye-inverted one.
  bool invert_hand = false;
  bool invert_eye = false;
  std::string summary;  ///< one sentence with the numbers
};

/// The check for two stamped streams (axxb calibrate): hand P (T_base_hand, hand clock), eye Q
/// (T_world_eye, eye clock), tau the time offset (eye stamp s was taken at hand time s + tau).
/// Motions between eye stamps at least `step` apart (ConventionOptions::window), P
/// interpolated at the eye stamps + tau (invariants::interpolate). Throws InvalidArgument: invalid
/// streams (PoseStream::validate), a non-positive or non-finite window, step or tau, an invalid
/// option. Never returns an error: a hypothesis whose fit is refused (degenerate motion, too few
/// motions) is recorded with its error, and with fewer than 3 motions or a refused as-is fit the
/// check is inconclusive (mistake = false; the summary says why).
ConventionCheck check_stream_conventions(const invariants::PoseStream& hand,
                                         const invariants::PoseStream& eye, double tau,
                                         const ConventionOptions& options = {});

/// The check for paired absolute poses (axxb solve --hand --eye): P_i and Q_i taken at the
/// same instant; motions over the pairs of ConventionOptions::max_motions. Throws
/// InvalidArgument when P and Q differ in size, have fewer than 2 poses, or hold non-finite
/// poses. Returns as check_stream_conventions.
ConventionCheck check_pose_conventions(const std::vector<lie::Se3d>& P,
                                       const std::vector<lie::Se3d>& Q,
                                       const ConventionOptions& options = {});

/// The error for a check with mistake = true (kInconsistent), naming the flags: the flag that
/// inverts a log ("--invert-eye"), or, when that flag was already given (hand_flag / eye_flag),
/// the advice to drop it. Precondition: check.mistake (else InvalidArgument).
Error convention_error(const ConventionCheck& check, bool hand_flag = false, bool eye_flag = false);

/// The error for a check with unrelated = true (kInconsistent), with the median angles.
/// Precondition: check.unrelated (else InvalidArgument).
Error unrelated_error(const ConventionCheck& check);

/// The stream with every pose H replaced by H^-1 (stamps unchanged).
invariants::PoseStream inverted(const invariants::PoseStream& stream);

}  // namespace axxb::calibrate
