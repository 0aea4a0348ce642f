// axxb/calibrate/calibrate.h: the end-to-end pipeline from two unsynchronized pose logs to the
// hand-eye transform X, the time offset tau and the world-base transform W (docs/math.md 9-10).
//
// Model (docs/conventions.md): hand log P(t) = T_base_hand on the hand clock, eye log
// Q(s) = T_world_eye on the eye clock, and an eye pose stamped s was taken at hand time s + tau:
//   Q(s) = W P(s + tau) X,   X = T_hand_eye, W = T_world_base.
// Relative motions over a window D are conjugate: Q(s)^-1 Q(s+D) = X^-1 [P(s+tau)^-1 P(s+tau+D)] X
// (A X = X B with A from the hand stream and B from the eye stream).
//
// Pipeline (calibrate()):
//  1. time offset tau0 from the invariant signals of both streams (invariants::
//     estimate_time_offset; needs neither X nor W, docs/math.md 7 (ii));
//  2. the convention check at tau0 (conventions.h; CalibrateOptions::conventions), then the
//     initial X: the Batch method (batch::solve_batch) on the UNORDERED sets of windowed
//     relative motions A (hand clock) and B (eye clock), each sampled on its own clock over the
//     time span the two logs share at tau0 (unordered sets of motions that cover the same part
//     of the trajectory, which the Batch equations need; no correspondence is used); and
//     Park-Martin on the motion pairs given by the correspondence at tau0. The candidate with the
//     smaller absolute residual seeds step 4; if Batch refuses, the correspondence route is used
//     and the refusal is recorded in the diagnostics;
//  3. correspondence: every eye sample s_k whose hand time s_k + tau0 lies inside the hand log
//     and not inside a hand gap gets P(s_k + tau0) by piecewise-geodesic interpolation on SE(3)
//     (invariants/stream.h); W0 = chordal mean of Q_k X^-1 P(s_k + tau)^-1 (rotation: SVD
//     projection of the summed matrices; translation: the mean); eye samples next to an outlier
//     hand pose are left out (an interpolated spike is a wrong regressor, not a noisy residual);
//  4. joint Levenberg-Marquardt refinement of (X, W, tau) on right-perturbation SE(3) manifolds:
//  residual
//     of eye sample k, with E_k = Q_k^-1 W P(s_k + tau) X,
//       r_k = (log(R_{E_k}) / sigma_r(u_k), t_{E_k} / sigma_t(u_k)),
//       sigma^2(u) = sigma_eye^2 + ((1 - u)^2 + u^2) sigma_hand^2,
//     plus, for stamp jitter (model_stamp_jitter), the rank-1 covariance term
//       (j_eye^2 + ((1 - u)^2 + u^2) j_hand^2) v_k v_k^T,  v_k = Ad(X^-1) xi_hand(s_k + tau),
//     whitened with the exact inverse square root (j from the stamp intervals of each log:
//     var(t_{k+1} - t_k) = 2 j^2 on a regular clock; xi_hand the hand body velocity);
//     u_k the fraction of the hand segment at s_k + tau (the interpolated hand pose carries that
//     much hand noise; sigma_hand from the hand log's own second differences, sigma_eye the rest
//     of the residual variance). Constant weights would bias tau towards mid-segment samples.
//     P(s_k + tau) interpolated inside the cost so that tau has a derivative. Three stages: a
//     Cauchy loss with sigmas from the residual MAD; inliers = whitened |r_k| <= inlier_threshold
//     with re-estimated sigmas; a final least-squares solve on the inliers. Covariances of X and
//     W from the inverse information of the final stage, scaled by the a-posteriori variance factor
//     (covariance_iid); tau's standard error from the sandwich estimator and block refits; by
//     default all three widened for residuals correlated in time by a Bartlett-kernel sandwich of
//     the scores (Calibration::covariance, time_offset_std; docs/uncertainty.md).
//  4b. split-half agreement: both halves of the eye log refitted from the answer
//     (Calibration::halves, CalibrateOptions::split_halves); covariance and covariance_W are
//     widened by max(1, d2 / 6) when the halves disagree (CalibrateOptions::halves_scale).
//  5. residual RMS (rotation deg, translation in the input length unit) and inlier counts;
//  6. the verdict (verdict.h; docs/trust.md): checks of the answer's evidence; a failed check
//     refuses the answer (Error kNotDetermined) unless CalibrateOptions::force.
// Stages: calibrate/src/pipeline.h, one source file each.
//
// The pipeline is for the logs as given. Inverting both logs fits equally well (the dual
// problem Q^-1 = X^-1 P^-1 W^-1) but then returns W^-1 as "X" (see
// data/robot_arm_real/README.md); that cannot be detected from residuals.
#pragma once

#include <cstddef>
#include <functional>
#include <limits>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "axxb/batch/batch.h"
#include "axxb/calibrate/conventions.h"
#include "axxb/calibrate/verdict.h"
#include "axxb/invariants/stream.h"
#include "axxb/invariants/time_alignment.h"
#include "axxb/lie/core.h"
#include "axxb/lie/robust_loss.h"
#include "axxb/lie/se3.h"
#include "axxb/lie/verdict.h"

namespace axxb::calibrate {

using invariants::PoseStream;

/// The robust loss of the first refinement stage, on the squared whitened residual norm |r_k|^2
/// (axxb/lie/robust_loss.h); also spelled calibrate::RobustLoss.
using axxb::RobustLoss;

struct CalibrateOptions {
  /// Window D (s) of the relative motions used for the initial X (Batch and Park-Martin).
  /// Must be positive; typically 0.2-1 s (larger motions, fewer of them).
  double window = 0.5;
  /// Spacing (s) of the motion grid on each clock (overlapping windows are fine: the Batch
  /// method uses the statistics of the sets).
  double motion_step = 0.1;
  /// Time alignment options (window, step, max_offset, ...). Its max_offset is the CLI's
  /// --max-offset.
  invariants::TimeAlignmentOptions alignment{};
  /// Batch options for the initial X (force is never set by the pipeline).
  batch::BatchOptions batch{};
  /// A hand stamp interval longer than this (s) is a gap: eye samples falling in it get no
  /// correspondence. 0: gap_factor times the hand log's median period.
  double max_gap = 0;
  double gap_factor = 3.0;
  /// Refine tau jointly with X and W (false: tau stays at the alignment's value).
  bool refine_time_offset = true;
  /// Model stamp jitter in the residual covariance (step 4): + (j_eye^2 + ((1 - u)^2 + u^2)
  /// j_hand^2) v_k v_k^T along the eye body velocity v_k, with each log's jitter std j estimated
  /// from its stamp intervals (1.4826 MAD / sqrt(2)). Exactly regular stamps give j = 0.
  bool model_stamp_jitter = true;
  RobustLoss loss = RobustLoss::kCauchy;
  /// Scale of the robust loss in whitened units (residual norm where it departs from L2). With
  /// per-component unit variance a clean residual block has norm ~ sqrt(6) = 2.45.
  double loss_scale = 4.0;
  /// Inlier gate on the whitened residual norm (5.0: chi-square with 6 dof exceeds 25 with
  /// probability 3.4e-4).
  double inlier_threshold = 5.0;
  int max_iterations = 100;
  /// Compute the covariances of X and tau (the inverse information of the final stage).
  bool compute_covariance = true;
  /// Let the covariances (Calibration::covariance, covariance_W, time_offset_std) account for
  /// residuals correlated in time: a Bartlett-kernel (Newey-West) sandwich of the final stage's
  /// scores, never smaller than the i.i.d. estimate (docs/uncertainty.md). false: they are the
  /// i.i.d. ones (covariance = covariance_iid).
  bool correlated_covariance = true;
  /// Bartlett bandwidth (s) of that covariance; 0: chosen from the scores' autocorrelation
  /// (diagnostics.covariance_estimator). The split halves use the full log's bandwidth (a
  /// property of the sensors' noise, estimated best on the longest log).
  double covariance_bandwidth = 0;
  /// Refit both halves of the eye log (split at the middle of its time span) from the answer
  /// and report their agreement in Calibration::halves (costs two refinements, no alignment
  /// or initial estimate: ~40-60 % of calibrate()'s time).
  bool split_halves = true;
  /// Widen covariance and covariance_W by the halves' scale factor S^2 = max(1, d2 / 6)
  /// (diagnostics.covariance_estimator.halves_scale; needs split_halves): when the two halves
  /// of the recording disagree by more than their own covariances allow, the whole log's error
  /// bars are stretched to cover that disagreement, the Particle Data Group's scale factor for
  /// inconsistent measurements (docs/uncertainty.md, "Scale from the halves"). A low-frequency
  /// error (slow drift, a pose-dependent error of the eye) shows there and nowhere else.
  /// time_offset_std is not scaled (the halves' tau agree on every log measured, and a 1-dof
  /// factor max(1, tau_z^2) would widen it by ~22 % on average where nothing is wrong); nor is
  /// the i.i.d. estimate (correlated_covariance off).
  bool halves_scale = true;
  /// Threads (std::thread) for the sums over eye samples of the refinement and its covariances,
  /// the two split halves, and the per-stream work of the time alignment (calibrate() sets
  /// alignment.threads to it); 0: std::thread::hardware_concurrency(). The answer is
  /// bit-identical for any count (the sums run over fixed chunks added in order). Must be >= 0.
  int threads = 0;
  /// Fewer correspondences than this (or inliers in the final stage): kTooFewSamples.
  std::size_t min_correspondences = 20;
  /// Lower bounds (rad, length unit) of the estimated noise sigmas used for whitening, so
  /// that exact data keep finite weights.
  double min_sigma_rotation = 1e-12;
  double min_sigma_translation = 1e-12;
  /// The convention check (conventions.h), run at the alignment's offset before the fit: kCheck
  /// refuses (Error kInconsistent naming --invert-eye / --invert-hand) when a log fits far better
  /// inverted; kAuto inverts it and records that in Calibration::conventions; kOff skips it.
  /// Motions no X can relate, or that the check's closed-form fit finds degenerate, are refused
  /// in kCheck and kAuto.
  ConventionMode conventions = ConventionMode::kCheck;
  /// Whether the caller already inverted the hand / eye log (the CLI's --invert-hand /
  /// --invert-eye), so that a convention refusal names the flag to drop rather than to add.
  bool caller_inverted_hand = false;
  bool caller_inverted_eye = false;
  /// The limits of the verdict's checks (verdict.h).
  VerdictOptions verdict{};
  /// Return the answer even when a verdict check fails (Calibration::verdict.ok() is then
  /// false) instead of Error{kNotDetermined}.
  bool force = false;
  /// Called at the stage boundaries of calibrate() and refine() with the stage about to run
  /// ("time alignment", "initial X", "refinement (robust)", "refinement (inliers)", "done") and
  /// the fraction of calibrate()'s run done before it (0 .. 1; rough shares of the wall time),
  /// e.g. for a progress line. Called on the caller's thread; must not throw. Empty: not called.
  std::function<void(const std::string& stage, double fraction)> progress;
};

/// Residual statistics of a fit, with E_k = Q_k^-1 W P(s_k + tau) X.
struct ResidualStats {
  std::size_t count = 0;        ///< samples scored
  double rotation_rms_deg = 0;  ///< sqrt(mean angle(R_E)^2), degrees
  double translation_rms = 0;   ///< sqrt(mean |t_E|^2), input length unit (|t_E| = |t_Q - t_WPX|)
  double rotation_median_deg = 0;  ///< median angle(R_E)
  double translation_median = 0;   ///< median |t_E|
  double rotation_max_deg = 0;
  double translation_max = 0;
};

/// The initial estimate that seeded the refinement (calibrate.cc step 2).
enum class InitialRoute {
  kBatch,           ///< the Batch method on unordered motion sets
  kCorrespondence,  ///< Park-Martin on the motion pairs of the alignment's correspondence
};

/// "batch" or "correspondence".
const char* to_string(InitialRoute route);

/// What the Batch stage saw.
struct BatchStage {
  bool attempted = false;
  std::optional<Error> error;  ///< why Batch refused (empty when it answered)
  std::size_t n_A = 0, n_B = 0;
  std::optional<lie::Se3d> X;  ///< Batch's X when it answered
  std::optional<batch::BatchDiagnostics> diagnostics;
  double median_rotation_deg = -1;  ///< absolute residual medians at tau0 with W averaged
  double median_translation = -1;
  bool ok() const { return X.has_value(); }
};

/// What the correspondence (Park-Martin) initial estimate saw.
struct CorrespondenceStage {
  std::optional<Error> error;  ///< why Park-Martin refused (empty when it answered)
  std::size_t pairs = 0;
  std::optional<lie::Se3d> X;
  double median_rotation_deg = -1;
  double median_translation = -1;
  bool ok() const { return X.has_value(); }
};

/// "code: message" of an error ("" when there is none).
std::string describe(const std::optional<Error>& error);

/// One Levenberg-Marquardt stage of the refinement.
struct RefineStage {
  std::string name;  ///< "robust", "inliers"
  std::string loss;
  std::size_t residual_blocks = 0;
  int iterations = 0;
  double initial_cost = 0, final_cost = 0;
  bool converged = false;
  std::string termination;       ///< why it stopped (tolerance reached, iteration cap)
  double sigma_rotation = 0;     ///< whitening used (rad)
  double sigma_translation = 0;  ///< whitening used (length unit)
};

/// The estimator behind Calibration::covariance, covariance_W and time_offset_std.
struct CovarianceEstimator {
  /// "bartlett_hac" (Newey-West sandwich, Loewner-max with the i.i.d. one), "iid" (the scaled
  /// inverse information, when correlated_covariance is off or the sandwich failed) or "none".
  std::string name = "none";
  /// Integrated autocorrelation time of the scores, (1 + 2 sum_l rho(l)) x the sample period
  /// (s): the spacing of effectively independent samples (one period for i.i.d. residuals).
  double autocorrelation_time_s = 0;
  double bandwidth_s = 0;     ///< Bartlett bandwidth B (weights 1 - |dt| / B)
  double fixed_b_factor = 1;  ///< 1 / (1 - b + b^2/3), b = B / span
  /// Equivalent degrees of freedom nu = 1.5 span / B of the sandwich's middle (the Bartlett
  /// estimate at frequency zero), and the factor nu / (nu - 7) applied to X's and W's sandwich
  /// (nu / (nu - 2) to tau's; nu floored at 8 and 3) so that the
  /// Mahalanobis distance of the error has the right mean (Hotelling's T^2).
  double equivalent_dof = 0;
  double small_sample_factor_X = 1;
  /// Largest eigenvalue of covariance_iid^-1 covariance (how much the honest covariance
  /// widens the i.i.d. one in its worst direction; 1 when they agree).
  double inflation_X = 1;
  /// S^2 = max(1, halves.d2 / 6) that covariance and covariance_W were multiplied by
  /// (CalibrateOptions::halves_scale; 1 when off, without halves, or when the halves agree).
  double halves_scale = 1;
};

/// Agreement of the two halves of the eye log, each refitted alone (CalibrateOptions::
/// split_halves): X_1, X_2 from the eye samples before / after the middle of the eye log's time
/// span, same options, started at the full answer. Under the reported uncertainty d2 is about
/// chi-square with 6 dof (99 % below 16.8) and tau_z about N(0, 1).
struct HalvesAgreement {
  double split_time = 0;  ///< eye-clock time of the split (s)
  std::size_t inliers_first = 0, inliers_second = 0;
  double rotation_deg = 0;  ///< |log(R_1^T R_2)|
  double translation = 0;   ///< |t_1 - t_2| (length unit)
  /// delta^T (C_1 + C_2)^-1 delta, delta = log(X_1^-1 X_2), with C = Calibration::covariance
  /// (d2) or covariance_iid (d2_iid); NaN without covariances.
  double d2 = std::numeric_limits<double>::quiet_NaN();
  double d2_iid = std::numeric_limits<double>::quiet_NaN();
  /// (tau_1 - tau_2) / sqrt(std_1^2 + std_2^2) with time_offset_std / time_offset_std_iid.
  double tau_z = std::numeric_limits<double>::quiet_NaN();
  double tau_z_iid = std::numeric_limits<double>::quiet_NaN();
  double seconds = 0;  ///< wall time of both refits
};

struct CalibrationDiagnostics {
  invariants::TimeAlignment alignment;  ///< stage 1
  BatchStage batch;                     ///< stage 2 (no correspondence)
  CorrespondenceStage correspondence;   ///< stage 2 fallback / cross-check
  InitialRoute initial_route = InitialRoute::kBatch;
  std::size_t eye_samples = 0;      ///< eye log size
  std::size_t correspondences = 0;  ///< eye samples with a hand pose at tau0
  std::size_t dropped_outside = 0;  ///< eye samples outside the hand log at tau0
  std::size_t dropped_gap = 0;      ///< eye samples inside a hand gap at tau0
  /// Eye samples refined without: their hand segment (or a neighbouring one) has an outlier
  /// hand pose (invariants::reject_outlier_poses with alignment.outlier_threshold).
  std::size_t dropped_hand_outlier = 0;
  double initial_time_offset = 0;  ///< tau0 (s)
  /// Stamp jitter std (s) estimated from each log's stamp intervals (0 with model_stamp_jitter
  /// off or exactly regular stamps).
  double eye_stamp_jitter = 0, hand_stamp_jitter = 0;
  /// Per-component pose noise of the hand log from the log alone (its samples against the
  /// geodesic through their neighbours): rad, length unit. The verdict's excitation limits use
  /// it (the fit's residual sigma would grow with a wrong fit and excuse no motion).
  double hand_noise_rotation = 0, hand_noise_translation = 0;
  /// The two estimates behind Calibration::time_offset_std (s; NaN when not computed): the
  /// sandwich variance of the final stage, and the spread of tau refitted on up to 20 contiguous
  /// blocks of >= 30 inliers with X and W fixed (information-weighted; NaN below 120 inliers).
  double time_offset_std_sandwich = std::numeric_limits<double>::quiet_NaN();
  double time_offset_std_blocks = std::numeric_limits<double>::quiet_NaN();
  /// tau's standard error from the correlation-robust sandwich (s; NaN when not computed).
  double time_offset_std_hac = std::numeric_limits<double>::quiet_NaN();
  /// Which estimator produced Calibration::covariance (docs/uncertainty.md).
  CovarianceEstimator covariance_estimator;
  std::vector<RefineStage> stages;
  double total_seconds = 0;  ///< wall time of calibrate()
  /// Wall time (s) of each stage, summing to about total_seconds: "align" (the invariant time
  /// alignment), "conventions", "seed" (correspondences at tau0 and the initial X), "correspond"
  /// (the refinement's correspondences and the logs' noise), "refine" (the robust, gate and inlier
  /// solves), "uncertainty" (tau's std and the correlation-robust covariance), "residuals",
  /// "halves" (split_halves) and "checks" (the verdict). refine() fills the four it runs; the CLI
  /// adds "read" (parsing both logs).
  std::map<std::string, double> stage_seconds;
  std::vector<std::string> warnings;
};

/// What the refinement saw of each eye sample it scored (the report draws these; nothing is
/// recomputed): the correspondences at the final tau that entered the refinement, in eye-time
/// order, with their residual E_k = Q_k^-1 W P(s_k + tau) X at the final (X, W, tau) and whether
/// the inlier gate kept them.
struct SampleTrace {
  std::vector<std::size_t> eye_index;  ///< k, into the eye stream the fit saw
  std::vector<double> eye_time;        ///< s_k (eye clock, s)
  std::vector<double> rotation_deg;    ///< angle of R_E
  std::vector<double> translation;     ///< |t_E| (length unit)
  std::vector<char> inlier;            ///< passed the gate (whitened |r_k| <= threshold)
  double gate_sigma_rotation = 0;      ///< the gate's per-component sigma at u = 1/2 (rad)
  double gate_sigma_translation = 0;   ///< the same for translation (length unit)
};

/// What the convention check saw and did (CalibrateOptions::conventions).
struct ConventionRecord {
  ConventionMode mode = ConventionMode::kCheck;
  std::optional<ConventionCheck> check;  ///< empty with kOff
  bool inverted_hand = false;            ///< kAuto inverted the hand log before the fit
  bool inverted_eye = false;             ///< kAuto inverted the eye log before the fit
};

/// The answer of calibrate().
struct Calibration {
  lie::Se3d X;             ///< T_hand_eye
  lie::Se3d W;             ///< T_world_base
  double time_offset = 0;  ///< tau (s): eye stamp s was taken at hand time s + tau
  /// Standard error of tau (s): the larger of (i) the sandwich (heteroscedasticity-robust)
  /// variance H^-1 G H^-1 of the final least-squares stage, H = sum J_k^T J_k and G = sum of
  /// g_k g_l^T over pairs of eye samples sharing a hand sample (g_k = J_k^T r_k, whitened), and
  /// (ii) the spread of tau refitted on contiguous blocks of the inliers (X, W fixed), which
  /// sees the roughness of the cost in tau that (i), a local estimate, misses when eye stamp
  /// jitter spans hand samples (both in diagnostics); with correlated_covariance (the default)
  /// the larger of that (time_offset_std_iid) and the correlation-robust sandwich's tau std
  /// (diagnostics.time_offset_std_hac); NaN when tau is not refined or compute_covariance is off.
  double time_offset_std = std::numeric_limits<double>::quiet_NaN();
  /// Covariance of delta in X_true = X exp(delta), (omega, v), rad and length unit. With
  /// CalibrateOptions::correlated_covariance (the default) it holds under residuals correlated
  /// in time: the Loewner maximum of covariance_iid and the Bartlett-kernel sandwich
  /// H^-1 G H^-1 (docs/uncertainty.md; diagnostics.covariance_estimator), and time_offset_std
  /// is then max(time_offset_std_iid, the sandwich's tau std).
  std::optional<Matrix6d> covariance;
  std::optional<Matrix6d> covariance_W;  ///< the same for W
  /// The i.i.d. estimates: ceres::Covariance scaled by the a-posteriori variance factor (right
  /// when the residuals of different eye samples are independent; 5-20x too small on real
  /// logs), and tau's standard error before the correlation model (the larger of the
  /// neighbour sandwich and the block refits).
  std::optional<Matrix6d> covariance_iid;
  std::optional<Matrix6d> covariance_W_iid;
  double time_offset_std_iid = std::numeric_limits<double>::quiet_NaN();
  /// Split-half agreement (CalibrateOptions::split_halves; empty when off or a half failed,
  /// with a warning).
  std::optional<HalvesAgreement> halves;
  double sigma_rotation = 0;     ///< estimated per-component residual noise (rad)
  double sigma_translation = 0;  ///< estimated per-component residual noise (length unit)
  std::size_t inliers = 0;       ///< correspondences kept by the inlier gate
  std::size_t correspondences = 0;
  double inlier_fraction = 0;   ///< inliers / correspondences
  ResidualStats residuals;      ///< over the inliers
  ResidualStats residuals_all;  ///< over every correspondence
  /// The checks of this answer's evidence (verdict.h). calibrate() returns the answer with a
  /// failed verdict only with CalibrateOptions::force.
  Verdict verdict;
  ConventionRecord conventions;
  SampleTrace samples;
  CalibrationDiagnostics diagnostics;
};

/// Runs the pipeline above on a hand stream (P = T_base_hand, hand clock) and an eye stream
/// (Q = T_world_eye, eye clock). Units: seconds, radians, the logs' length unit.
/// Throws InvalidArgument: invalid stream (PoseStream::validate), non-positive window or
/// motion_step, a non-finite or negative option, and what estimate_time_offset throws.
/// Returns Error: the alignment's errors (kAmbiguous for flat or periodic motion,
/// kTooFewSamples for too little overlap); kTooFewSamples when fewer than min_correspondences
/// eye samples have a hand pose (or survive the inlier gate); kDegenerateMotion when both
/// initial routes refuse (the message holds both reasons) or the convention check's closed-form
/// fit finds the motion degenerate; kInconsistent when a log is stored inverted (kCheck; the
/// message names --invert-eye / --invert-hand) or no X can relate the motions; kSolverFailure
/// when the residuals are not finite at the start of a stage; kNotDetermined when a verdict check
/// fails (the message lists each failed check with its advice; Calibration::verdict.refusal("X")),
/// unless options.force.
[[nodiscard]] Result<Calibration> calibrate(const PoseStream& hand, const PoseStream& eye,
                                            const CalibrateOptions& options = {});

/// An initial guess for refine().
struct InitialGuess {
  lie::Se3d X;
  double time_offset = 0;
  /// W; when empty it is averaged from the correspondences (step 3).
  std::optional<lie::Se3d> W;
};

/// Steps 3-5 alone: correspondences at initial.time_offset, W averaged unless given, and the
/// joint refinement. The returned diagnostics hold no alignment, Batch or correspondence
/// stage, and the result no verdict (its checks need the alignment). Throws and returns as
/// calibrate() (except the alignment, convention, initial-X and verdict errors).
[[nodiscard]] Result<Calibration> refine(const PoseStream& hand, const PoseStream& eye,
                                         const InitialGuess& initial,
                                         const CalibrateOptions& options = {});

/// Eye samples with a hand pose at tau: indices k into eye with eye.t[k] + tau in
/// [hand.front(), hand.back()] and the hand segment containing it no longer than max_gap
/// (0: gap_factor times the hand's median period).
struct Correspondences {
  std::vector<std::size_t> eye_index;
  std::vector<lie::Se3d> hand_pose;  ///< P(eye.t[k] + tau)
  std::size_t dropped_outside = 0;
  std::size_t dropped_gap = 0;
};
Correspondences correspond(const PoseStream& hand, const PoseStream& eye, double tau,
                           double max_gap = 0, double gap_factor = 3.0);

/// W = chordal mean of Q_k X^-1 P_k^-1 over the correspondences (rotation: SVD projection of
/// the summed rotation matrices; translation: mean). Throws InvalidArgument when c is empty.
lie::Se3d average_world(const PoseStream& eye, const Correspondences& c, const lie::Se3d& X);

/// Residual statistics of Q_k against W P(s_k + tau) X over every correspondence at tau (the
/// score used to compare calibrations, e.g. with the ETH tool's X on the same logs). When W is
/// empty it is averaged (average_world). Returns kTooFewSamples when no eye sample has a hand
/// pose.
[[nodiscard]] Result<ResidualStats> score(const PoseStream& hand, const PoseStream& eye,
                                          const lie::Se3d& X, double tau,
                                          const std::optional<lie::Se3d>& W = std::nullopt,
                                          double max_gap = 0, double gap_factor = 3.0);

/// Windowed relative motions of one stream on its own clock: H(t)^-1 H(t + window) at
/// t = start, start + step, ... while t + window <= end, skipping windows that touch a gap
/// (a stamp interval longer than max_gap; 0: gap_factor times the median period). start/end
/// are clipped to the stream. Throws InvalidArgument for window or step <= 0.
std::vector<lie::Se3d> windowed_motions(const PoseStream& stream, double window, double step,
                                        double start, double end, double max_gap = 0,
                                        double gap_factor = 3.0);

}  // namespace axxb::calibrate
