// axxb/report/html_report.h: the calibration report of `axxb calibrate --report FILE`: one
// self-contained HTML file (inline CSS and SVG, no script, no font, no URL) with
//  * the invariant signals of both streams before alignment (each on its own clock) and after
//    (the eye signal at s + tau), docs/math.md 7 (ii) step 2;
//  * the ZNCC curve over the searched offsets with the alignment's and the final offset marked
//    (docs/math.md 7 (ii) step 4), and the local offsets of the alignment's segments;
//  * the verdict first (every check, its value, limit and advice), so a refused calibration's
//    report says why;
//  * the residuals E_k = Q_k^-1 W P(s_k + tau) X over eye time (rotation deg, translation mm),
//    inliers and outliers in two colours, as the refinement scored and gated them
//    (Calibration::samples: the report's counts are the result's);
//  * the estimate X (translation and rotation) with 1-sigma from the covariance, tau +- std,
//    and a table of the numbers.
// The alignment's curves are recomputed with the public functions of invariants/
// (reject_outlier_poses, sample_invariant_signal, zncc_lags) with the options the calibration ran
// with, so they show what the alignment saw.
#pragma once

#include <cstddef>
#include <optional>
#include <string>
#include <vector>

#include "axxb/calibrate/calibrate.h"
#include "axxb/invariants/stream.h"
#include "axxb/invariants/time_alignment.h"
#include "axxb/lie/core.h"
#include "axxb/lie/se3.h"

namespace axxb::report {

/// The curves of the report.
struct ReportData {
  invariants::InvariantSignal signal = invariants::InvariantSignal::kRotation;  ///< the one used
  double window = 0;  ///< D (s) of the invariant signal
  /// t0 (s): the hand log's first stamp; the plots show times minus t0 (eye-clock times too).
  double time_reference = 0;
  /// g(s) = angle(H(s)^-1 H(s+D)) (rad) or |t(H(s)^-1 H(s+D))| (length unit) of each stream on
  /// its own clock and grid (after the alignment's outlier-pose rejection, as the alignment saw
  /// it); invalid samples (windows touching a gap) have valid = 0.
  invariants::SampledSignal hand_signal, eye_signal;
  /// ZNCC at integer lags: zncc[i] belongs to lag L = lag_min + i, i.e. to the offset
  /// zncc_offset[i] = (hand origin - eye origin) + L h (s); -infinity where the overlap is too
  /// short (the alignment's min overlap). Lags: the alignment's searched range.
  long lag_min = 0;
  std::vector<double> zncc;
  std::vector<double> zncc_offset;
};

/// The report's curves for a calibration `c` of (hand, eye) computed with options `o` (the same
/// streams and options calibrate() was given). Throws InvalidArgument for invalid streams or
/// options (as calibrate()). Never fails on data: a curve that cannot be formed is empty.
ReportData compute_report_data(const invariants::PoseStream& hand,
                               const invariants::PoseStream& eye, const calibrate::Calibration& c,
                               const calibrate::CalibrateOptions& o);

/// 1-sigma of the estimate from its covariance Sigma of delta in X_true = X exp(delta),
/// delta = (omega, v). To first order the translation of X exp(delta) is t + R v, so
/// Cov(t) = R Sigma_vv R^T (frame: the hand frame, like t); omega is about X's own (eye) axes.
struct EstimateSigma {
  Eigen::Vector3d translation;    ///< sqrt(diag(R Sigma_vv R^T)), length unit
  Eigen::Vector3d rotation_deg;   ///< sqrt(diag(Sigma_omega_omega)), deg
  double rotation_total_deg = 0;  ///< sqrt(trace(Sigma_omega_omega)), deg
};

/// EstimateSigma of X from `covariance` (empty when there is none). Throws InvalidArgument when
/// the covariance has a negative or non-finite diagonal.
std::optional<EstimateSigma> estimate_sigma(const lie::Se3d& X,
                                            const std::optional<Matrix6d>& covariance);

/// How the report names its inputs.
struct ReportInfo {
  std::string hand_name = "hand";  ///< shown as given (HTML-escaped)
  std::string eye_name = "eye";
  std::string title = "axxb calibration report";
};

/// The HTML text of the report (UTF-8; every plot an <svg> with id "signals-before",
/// "signals-after", "signals-after-zoom", "zncc", "zncc-zoom", "segment-offsets" (when the
/// alignment has segments), "residual-rotation", "residual-translation"). Lengths are shown in
/// mm as the logs' length unit x 1000 (mm for logs in metres), as in the JSON.
std::string html_report(const ReportData& data, const calibrate::Calibration& c,
                        const ReportInfo& info);

}  // namespace axxb::report
