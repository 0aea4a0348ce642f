// The stages of calibrate() (calibrate.h), one source file each; internal (not installed).
//   initial_estimate.cc  Batch on unordered motion sets, Park-Martin on paired motions, the route
//   correspondence.cc    eye samples with a hand pose, W averaged, windowed motions, scores
//   noise_model.cc       pose noise and stamp jitter of each log, the residual noise model
//   refinement.cc        the joint refinement of (X, W, tau) and the inlier gate
//   least_squares.cc     its Levenberg-Marquardt stages, the thread pool of the sums over samples
//   uncertainty.cc       the standard error of tau (sandwich and block refits)
//   hac.cc               the correlation-robust covariance of (X, W, tau)
//   halves.cc            the split-half agreement
//   verdict.cc           the checks of the result's evidence
// calibrate.cc runs them in that order.
#pragma once

#include <chrono>
#include <cstddef>
#include <functional>
#include <map>
#include <string>
#include <utility>
#include <vector>

#include "axxb/calibrate/calibrate.h"
#include "axxb/stats/robust.h"
#include "eye_model.h"

namespace axxb::calibrate::detail {

constexpr double kRadToDeg = 180.0 / kPi;

/// Throws InvalidArgument("calibrate: WHAT (got VALUE)") unless ok.
void require(bool ok, const std::string& what, double value);

/// Throws InvalidArgument for an option out of its documented range (calibrate.h).
void check_options(const CalibrateOptions& o);

/// CalibrateOptions::progress(stage, fraction), when set.
void progress(const CalibrateOptions& o, const char* stage, double fraction);

/// CalibrationDiagnostics::stage_seconds: lap(name) adds the wall time since the previous lap
/// (or since construction) to seconds[name]; skip() drops the time since the previous lap (a
/// callee that times its own stages).
class StageClock {
 public:
  explicit StageClock(std::map<std::string, double>* seconds) : seconds_(seconds) {}
  void lap(const char* name) { (*seconds_)[name] += elapsed(); }
  void skip() { elapsed(); }

 private:
  double elapsed() {
    const auto now = std::chrono::steady_clock::now();
    const double s = std::chrono::duration<double>(now - last_).count();
    last_ = now;
    return s;
  }
  std::map<std::string, double>* seconds_;
  std::chrono::steady_clock::time_point last_ = std::chrono::steady_clock::now();
};

/// Error{kTooFewSamples} saying how many eye samples have a hand pose at tau and why the others
/// do not.
Error too_few_correspondences(const Correspondences& c, double tau, std::size_t need);

/// The gap rule (axxb/invariants/stream.h), with calibrate's max_gap and gap_factor.
using invariants::gap_threshold;

// --- noise_model.cc (HandLog) --------------------------------------------------------------

/// What the refinement needs from the hand log alone (its model, gap threshold, outlier poses,
/// stamp jitter and pose noise), computed once per calibrate() and shared by the full fit and
/// both split halves: each refine() used to recompute it, three passes over the hand log and most
/// of the "correspond" stage on long logs. hand must outlive it.
struct HandLog {
  /// outliers: reject_outlier_poses(hand, ...)'s `removed` at o.alignment's threshold when the
  /// caller has it (the time alignment's hand_outlier_index), else computed here.
  HandLog(const PoseStream& hand, const CalibrateOptions& o,
          const std::vector<std::size_t>* outliers = nullptr);
  HandLog(const HandLog&) = delete;
  HandLog& operator=(const HandLog&) = delete;

  const PoseStream& stream;
  HandModel model;
  double period = 0;          ///< median stamp interval (s)
  double gap = 0;             ///< gap_threshold(hand, o.max_gap, o.gap_factor)
  std::vector<char> outlier;  ///< per hand pose: rejected at o.alignment's threshold (or empty)
  double jitter = 0;          ///< stamp jitter std (s) when o.model_stamp_jitter, else 0
  std::pair<double, double> var{0, 0};  ///< pose noise per component: rad^2, length unit^2
};

/// correspond() with the hand log's gap threshold already known.
Correspondences correspond_with_gap(const PoseStream& hand, const PoseStream& eye, double tau,
                                    double gap);

/// refine() on a HandLog; c, when given, must be correspond(hand, eye, initial.time_offset, ...)
/// (calibrate() has it from the initial estimate).
Result<Calibration> refine_on(const HandLog& hand, const PoseStream& eye,
                              const InitialGuess& initial, const CalibrateOptions& o,
                              const Correspondences* c = nullptr);

// --- initial_estimate.cc -------------------------------------------------------------------

/// The two initial estimates of X at the alignment's offset tau0 and the route chosen between
/// them (the smaller sum of normalized residual medians). c: the correspondences at tau0.
struct InitialEstimate {
  BatchStage batch;
  CorrespondenceStage correspondence;
  InitialRoute route = InitialRoute::kBatch;
  bool ok() const { return batch.ok() || correspondence.ok(); }
  const Se3d& X() const { return route == InitialRoute::kBatch ? *batch.X : *correspondence.X; }
};
InitialEstimate initial_estimate(const PoseStream& hand, const PoseStream& eye, double tau0,
                                 const Correspondences& c, const CalibrateOptions& o);

// --- correspondence.cc ---------------------------------------------------------------------

/// c without the eye samples whose hand segment, or a neighbouring one, holds an outlier hand
/// pose (HandLog::outlier); *dropped counts them.
Correspondences drop_near_hand_outliers(const HandLog& hand, const PoseStream& eye,
                                        Correspondences c, double tau, std::size_t* dropped);

/// Unweighted residuals (omega, t) of E_k = Q_k^-1 W P(s_k + tau) X for the eye samples idx;
/// with u, also the hand-segment fraction of each.
std::vector<Vector6d> residuals(const HandModel& hand, const PoseStream& eye,
                                const std::vector<std::size_t>& idx, const Se3d& X, const Se3d& W,
                                double tau, std::vector<double>* u = nullptr);

/// Counts, RMS, medians and maxima of residuals (rotation in degrees).
ResidualStats stats_of(const std::vector<Vector6d>& r);

// --- noise_model.cc ------------------------------------------------------------------------

/// What the noise model of the refinement needs from the logs alone: each log's stamp jitter,
/// the hand log's pose noise, and the hand body velocity at each correspondence (for the
/// jitter term; zero when there is no jitter).
struct LogNoise {
  double jitter_eye = 0, jitter_hand = 0;    ///< s
  std::pair<double, double> hand_var{0, 0};  ///< per component: rad^2, length unit^2
  std::vector<Vector6d> hand_velocity;       ///< xi_hand(s_k + tau0) per correspondence
  bool jitter() const { return jitter_eye > 0 || jitter_hand > 0; }
};
LogNoise log_noise(const HandLog& hand, const PoseStream& eye, const Correspondences& c,
                   double tau0, const CalibrateOptions& o);

/// The eye body velocities v_k = Ad(X^-1) xi_hand of the correspondences.
std::vector<Vector6d> eye_velocities(const LogNoise& n, const Se3d& X);

/// The residual noise model from residuals r with hand-segment fractions u and eye velocities
/// vel: per-component MAD sigmas (floored by the options' minima; with jitter, of the components
/// orthogonal to the velocity), split into eye and hand parts with the hand log's own noise.
NoiseModel fit_noise(const std::vector<Vector6d>& r, const std::vector<double>& u,
                     const std::vector<Vector6d>& vel, const LogNoise& n,
                     const CalibrateOptions& o);

// --- refinement.cc -------------------------------------------------------------------------

/// The parameter blocks of the refinement (solvers' SE(3) layout, then tau).
struct Params {
  double x[7], w[7], tau[1];
};

/// CalibrateOptions::threads, 0 replaced by std::thread::hardware_concurrency() (at least 1).
int thread_count(const CalibrateOptions& o);

/// fn(0) .. fn(n - 1), on up to `threads` threads (the caller's among them); returns when all are
/// done. fn must not throw. Callers keep results per index, so the order of execution cannot
/// change them.
void parallel_for(std::size_t n, int threads, const std::function<void(std::size_t)>& fn);

/// One Levenberg-Marquardt stage (least_squares.cc) over the eye samples idx, on
/// thread_count(o) threads with a result independent of that count; with covariance, the
/// tangent-space covariances of X and W (not yet scaled by the variance factor).
struct StageOutput {
  RefineStage info;
  bool solver_ok = false;
  std::optional<Matrix6d> cov_X, cov_W;
};
StageOutput run_stage(const std::string& name, const HandModel& hand, const PoseStream& eye,
                      const std::vector<std::size_t>& idx, RobustLoss loss, const NoiseModel& noise,
                      const std::vector<Vector6d>& vel, const CalibrateOptions& o, Params* p,
                      bool covariance);

// --- uncertainty.cc ------------------------------------------------------------------------

/// What both sandwiches need of the final stage at p over the eye samples idx, computed once (on
/// thread_count(o) threads, the same numbers for any count): per sample (in idx's order) the
/// score g_k = J_k^T r_k, its eye stamp and its hand segment at s_k + tau, and H = sum J_k^T J_k
/// (J_k the 6x13 Jacobian of eye_residual, r_k its whitened residual).
struct SampleScores {
  std::vector<Eigen::Matrix<double, 13, 1>> g;
  std::vector<double> t;
  std::vector<std::size_t> segment;
  Eigen::Matrix<double, 13, 13> H = Eigen::Matrix<double, 13, 13>::Zero();
};
SampleScores sample_scores(const HandModel& hand, const PoseStream& eye,
                           const std::vector<std::size_t>& idx, const NoiseModel& noise,
                           const std::vector<Vector6d>& vel, const Params& p, int threads);

/// Sandwich variance H^-1 G H^-1 of tau from the scores s (s^2; NaN when H is singular).
double sandwich_tau_variance(const SampleScores& s);

/// Spread of tau refitted on contiguous blocks of idx with X and W fixed (s; NaN for fewer than
/// 4 blocks); the blocks run on `threads` threads (each block's fit is its own).
double block_tau_std(const HandModel& hand, const PoseStream& eye,
                     const std::vector<std::size_t>& idx, const NoiseModel& noise,
                     const std::vector<Vector6d>& vel, const Params& p, int threads);

// --- hac.cc ------------------------------------------------------------------------------

/// The Bartlett-kernel (Newey-West) sandwich of the final stage (docs/uncertainty.md): over the
/// scores s of the eye samples in time order (sample_scores: r_k, J_k (6x13) from eye_residual at
/// p, H = sum J_k^T J_k),
/// g_k = J_k^T r_k, G = c sum_{k,l} w(s_k - s_l) g_k g_l^T with w(d) = max(0, 1 - |d| / B), and
/// cov = H^-1 G H^-1 (13x13: X, W, tau; tau's row and column 0 when !with_tau). B = Sokal's
/// window of the scores' integrated autocorrelation time (the smallest lag M >= 8 tau_int(M),
/// tau_int(M) = 1 + 2 sum_{l<=M} rho(l), rho the pooled autocorrelation of L^-1 g_k, H = L L^T)
/// times the sample period, clamped to [3 sample periods, span / 4]; c = 1 / (1 - b + b^2/3),
/// b = B / span, the fixed-b correction. A positive `bandwidth` (s) replaces the rule. ok false for
/// fewer than 2 samples or a singular H.
struct HacCovariance {
  bool ok = false;
  Eigen::Matrix<double, 13, 13> cov = Eigen::Matrix<double, 13, 13>::Zero();
  double autocorrelation_time = 0, bandwidth = 0, fixed_b_factor = 1;  // s, s, 1
  double dof = 0;  // equivalent degrees of freedom of G: 1.5 span / B (Bartlett, at frequency 0)
};
HacCovariance hac_covariance(const SampleScores& s, double hand_period, bool with_tau,
                             double bandwidth = 0);

/// The factor nu / (nu - p - 1) that makes a Mahalanobis distance of p dimensions under a
/// covariance estimated with nu equivalent degrees of freedom have mean p (Hotelling's T^2;
/// nu is floored at p + 2).
double small_sample_factor(double dof, int p);

/// A covariance C >= A and C >= B (Loewner order), the smallest such in the metric of A:
/// A = L L^T, L^-1 B L^-T = U D U^T, C = L U max(D, I) U^T L^T. B when A is not positive
/// definite.
Matrix6d loewner_max(const Matrix6d& A, const Matrix6d& B);

/// Multiplies cal's covariance and covariance_W (and inflation_X) by S^2 = max(1, d2 / 6),
/// d2 = cal.halves->d2 (CalibrateOptions::halves_scale), and records S^2 in
/// diagnostics.covariance_estimator.halves_scale. Nothing without halves or with a NaN d2.
void scale_by_halves(Calibration* cal);

// --- halves.cc -----------------------------------------------------------------------------

/// The split-half agreement of cal (CalibrateOptions::split_halves): refine_on() on the eye
/// samples before and after the middle of the eye log's span, started at (cal.X, cal.W,
/// cal.time_offset), with the same options (split_halves and progress off), both halves at once
/// (their threads thread_count(o) / 2 each). An error when a
/// half has too few samples or its refinement fails.
Result<HalvesAgreement> split_halves(const HandLog& hand, const PoseStream& eye,
                                     const Calibration& cal, const CalibrateOptions& o);

// --- verdict.cc ----------------------------------------------------------------------------

/// The checks of a calibration `cal` of (hand, eye) (verdict.h; docs/trust.md), from the answer,
/// its diagnostics and the logs it was fitted to.
Verdict calibration_verdict(const PoseStream& hand, const PoseStream& eye, const Calibration& cal,
                            const CalibrateOptions& o);

}  // namespace axxb::calibrate::detail
