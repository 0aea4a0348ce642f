// axxb/invariants/time_alignment.h: time offset (and optional linear clock drift) between two
// asynchronous pose streams, from invariant signals (docs/math.md 7 (ii); Ackerman et al.).
//
// Model and sign convention (docs/conventions.md): an eye pose stamped s (eye clock) was taken
// at hand-log time
//   s + tau                      (offset only), or
//   s + tau + drift (s - s0)     (linear drift; s0 = the first eye stamp).
// The hand stream is P(t) = T_base_hand, the eye stream Q(s) = W P(s + tau) X. Relative motions
// over a window D are conjugate, Q(s)^-1 Q(s+D) = X^-1 [P(s+tau)^-1 P(s+tau+D)] X, so every
// conjugacy invariant g of them satisfies g_eye(s) = g_hand(s + tau) without knowing X or W.
//
// Method (docs/math.md 7 (ii)):
//  0. remove isolated outlier poses (reject_outlier_poses, stream.h) unless disabled;
//  1. interpolate each stream piecewise-geodesically on SE(3) (stream.h);
//  2. invariant signal g(s) = angle(H(s)^-1 H(s+D)) (kRotation) or |t(H(s)^-1 H(s+D))|
//     (kTranslation, for motion with little rotation);
//  3. sample g on a uniform grid a0 + i h (hand clock) and b0 + j h (eye clock), a0, b0 the
//     first stamps; a grid sample whose window [s, s+D] touches a gap (a stamp interval longer
//     than max_gap) is masked out, never interpolated across;
//  4. zero-mean normalized cross-correlation (ZNCC) of the masked signals at every integer lag L
//     (eye sample j against hand sample j + L), normalized per lag with the mean and variance of
//     the overlapping samples only; computed for all lags at once by FFT (FFTW) when the search
//     is long, directly otherwise;
//  5. parabola through the peak and its neighbours, delta = (y- - y+) / (2 (y- - 2 y0 + y+)),
//     tau = (a0 - b0) + (L* + delta) h.
// With drift: the eye grid is stretched, b0 + j h / (1 + drift), so that it maps to a uniform hand
// grid; a coarse grid over drift picks the best ZNCC peak, and a fit over segments refines both
// numbers (see estimate_time_offset).
#pragma once

#include <cstddef>
#include <limits>
#include <string>
#include <vector>

#include "axxb/invariants/stream.h"

namespace axxb::invariants {

/// Which invariant of the windowed relative motion is correlated.
enum class InvariantSignal {
  kAuto,         ///< both are tried; the unambiguous one with the higher ZNCC peak is kept
  kRotation,     ///< rotation angle of H(s)^-1 H(s+D): exact invariant
  kTranslation,  ///< |t| of H(s)^-1 H(s+D): exact for pure translation; with rotation angle phi
                 ///< over the window it is off by at most 2 sin(phi/2) |t_X|
};

/// How the sub-sample peak is found.
enum class PeakRefinement {
  kParabola,    ///< docs/math.md 7 (ii) step 5 (default: measured as accurate as kContinuous)
  kContinuous,  ///< maximize ZNCC(tau) over continuous tau in [L*-1, L*+1] h by golden-section
                ///< search, with the hand signal recomputed from the interpolated poses at
                ///< each candidate tau
};

struct TimeAlignmentOptions {
  /// Window D (s) of the relative motions. Larger D lowers noise but blurs the signal.
  double window = 0.1;
  /// Grid step h (s) of the invariant signals.
  double step = 0.005;
  /// Search bound: only |tau - offset_center| <= max_offset is searched. Infinite (default):
  /// every lag with enough overlap.
  double max_offset = std::numeric_limits<double>::infinity();
  /// Centre of the searched offsets (s).
  double offset_center = 0;
  InvariantSignal signal = InvariantSignal::kAuto;
  PeakRefinement refinement = PeakRefinement::kParabola;
  /// A stamp interval longer than this (s) is a gap; windows touching it are masked.
  /// 0 (default): max_gap_factor times the stream's median period.
  double max_gap = 0;
  double max_gap_factor = 3.0;
  /// A lag is searched only when its overlap holds at least this fraction of the shorter
  /// signal's valid samples (and at least min_overlap_samples). Offsets of +-30 s between two
  /// 90 s logs leave 2/3; the default 0.25 keeps lags with a quarter.
  double min_overlap_fraction = 0.25;
  std::size_t min_overlap_samples = 200;
  /// Ambiguity gates (the result is Error{kAmbiguous, ...} when any fails):
  ///  * the ZNCC peak must reach min_peak;
  ///  * second-best separated peak / peak must stay below max_peak_ratio (periodic motion);
  ///  * each signal's standard deviation over its valid samples must exceed min_signal_std
  ///    (rad or m; constant-speed motion gives a flat signal).
  double min_peak = 0.5;
  double max_peak_ratio = 0.9;
  /// ... unless the second peak fits clearly worse: its misfit 1 - second_peak exceeds this
  /// factor times the peak's max(1 - peak, 1e-4) (a smooth non-periodic signal correlates at
  /// 0.9-0.96 with itself at other lags while its true peak reaches 0.9997; periodic motion
  /// repeats its peak to within noise). Must be >= 1; infinity restores the ratio test alone.
  double distinct_misfit_factor = 10.0;
  double min_signal_std = 1e-6;
  /// The main lobe of the peak ends at the first local minimum on each side that lies at least
  /// lobe_drop below the peak; the second peak is the best lag outside the lobe.
  double lobe_drop = 0.05;
  /// Estimate a linear clock drift too (two-parameter search).
  bool estimate_drift = false;
  /// Coarse drift grid: [-max_drift, max_drift] (dimensionless; 1e-6 = 1 ppm) in steps that move
  /// the offset by at most step/2 over the overlap.
  double max_drift = 500e-6;
  /// The coarse drift grid runs on at most this many seconds (the middle) of the eye signal, so a
  /// long log needs no finer grid (step h / (2 T) with T this long: 21 ppm, 49 candidates for
  /// +-500 ppm at the defaults); the segment fit over the whole overlap refines the drift.
  double drift_search_duration = 120.0;
  /// Segments of the overlap for the uncertainty (offset only) and for the drift fit. Fewer are
  /// used when a segment would hold less than min_segment_duration (s) of signal.
  int segments = 8;
  double min_segment_duration = 4.0;
  /// Use FFTW for the full search when (lags x samples) exceeds this; direct sums below.
  double fft_threshold = 2e6;
  /// Remove isolated outlier poses from both streams first (reject_outlier_poses with this
  /// threshold, in robust standard deviations); 0 disables. An outlier pose spoils every window
  /// that touches it (~(D + 2 dt) / h samples) with a spike, and the ZNCC is not robust to spikes:
  /// 2% outliers made every trial fail without this step (measured).
  double outlier_threshold = 6.0;
  /// Threads (std::thread) for the per-stream work (the outlier rejection and the invariant
  /// signals of the hand and the eye log run side by side when >= 2); the result is the same for
  /// any count. Must be >= 1.
  int threads = 1;
};

/// The estimated offset (and drift) with diagnostics.
struct TimeAlignment {
  double offset = 0;        ///< tau (s): eye stamp s was taken at hand time s + tau (+ drift term)
  double offset_sigma = 0;  ///< standard error of tau (s), from the segment spread; NaN when the
                            ///< overlap held fewer than 3 segments
  double drift = 0;         ///< dimensionless clock drift (0 unless estimated)
  double drift_sigma = 0;   ///< standard error of the drift (NaN unless estimated)
  double reference_time = 0;                            ///< s0, the first eye stamp (s, eye clock)
  InvariantSignal signal = InvariantSignal::kRotation;  ///< the signal actually used
  double peak = 0;                                      ///< ZNCC at the best integer lag
  double second_peak = 0;               ///< best ZNCC outside the main lobe (-1 if none)
  double peak_ratio = 0;                ///< max(second_peak, 0) / peak: near 1 means ambiguous
  double peak_curvature = 0;            ///< -(y- - 2 y0 + y+) / h^2 (1/s^2): sharpness of the peak
  std::size_t overlap_samples = 0;      ///< valid sample pairs at the best lag
  int segments_used = 0;                ///< segments that gave an estimate
  std::vector<double> segment_times;    ///< centres of the segments (s, eye clock)
  std::vector<double> segment_offsets;  ///< local offset estimate of each segment (s)
  std::size_t hand_outliers = 0;        ///< hand poses removed as outliers
  /// Their indices into the hand log as given, ascending (reject_outlier_poses' `removed`): a
  /// caller that needs the same rejection (calibrate's refinement) reuses it instead of a second
  /// pass over a long hand log.
  std::vector<std::size_t> hand_outlier_index;
  std::size_t eye_outliers = 0;  ///< eye poses removed as outliers
};

/// The hand-clock time of an eye stamp s under an estimated clock model:
/// s + offset + drift (s - reference_time). Used to re-stamp an eye log onto the hand clock.
inline double to_hand_time(const TimeAlignment& a, double s) {
  return s + a.offset + a.drift * (s - a.reference_time);
}

/// Estimates the time offset (and, with options.estimate_drift, a linear drift) between the hand
/// stream (reference clock) and the eye stream (docs/math.md 7 (ii), steps above). Frames and X, W
/// do not matter (conjugacy invariants); units are seconds on each stream's own clock.
///
/// Uncertainty (documented method): the overlap is cut into K segments (options.segments, each
/// at least min_segment_duration long); in each, a local ZNCC around the global peak with the
/// parabola gives a local offset tau_k at the segment's centre c_k. Without drift,
/// offset_sigma = std(tau_k) / sqrt(K). With drift, the least-squares line
/// tau_k = tau + drift (c_k - s0) gives drift and both standard errors from its residuals
/// (offset_sigma is the intercept's, at s0); the reported offset then comes from a whole-overlap
/// ZNCC on the grid stretched by that drift. Measured on the docs/math.md setup (10 trials), the
/// reported sigma is 1.3-1.8 times the RMS error: conservative.
/// Drift search: a coarse grid over drift (the eye signal resampled linearly on each stretched
/// grid, an FFT search over every lag), the best peak, then two passes of the segment fit on the
/// exactly resampled stretched grid (the second pass runs where the residual stretch is tiny).
/// With drift d the eye window is D / (1 + d) eye-seconds, so both windows span the same hand
/// time.
///
/// Measured (docs/math.md 7 (ii) setup, 10 trials, parabola): RMS offset error 0.0035 / 0.0038 /
/// 0.029 / 0.29 ms at s_p = 0 / 1e-4 / 1e-3 / 5e-3 (docs/math.md: 0.002 / 0.004 / 0.046 / 0.27);
/// kContinuous gave 0.0034 / 0.0045 / 0.11 / 0.34 ms, so the parabola stays the default. Drift
/// 200 ppm over 120 s: RMS drift error 0.04 ppm noise-free, 0.8 ppm at s_p = 1e-3.
///
/// Throws InvalidArgument: invalid stream (PoseStream::validate), window, step, max_offset,
/// max_drift, fractions, thresholds or segment count not positive / finite where required,
/// step > window.
/// Returns Error:
///  * kTooFewSamples: no lag with the required overlap (logs too short or not overlapping in
///    the searched range), or a signal with fewer than min_overlap_samples valid samples;
///  * kAmbiguous: flat signal (std below min_signal_std), weak peak (below min_peak), periodic
///    motion (peak_ratio above max_peak_ratio), or the peak at the edge of the searched offsets
///    (widen max_offset); the message has the numbers. With kAuto both signals' messages;
///  * kDegenerateMotion: with drift, fewer than 3 segments with a clear peak to fit it;
///  * kAmbiguous also: with drift, the segment fit put the drift outside [-max_drift,
///    max_drift] (the segments disagree; the estimate is refused, not clamped);
///  * kNotConverged: with drift, the refined peak left its search window.
[[nodiscard]] Result<TimeAlignment> estimate_time_offset(const PoseStream& hand,
                                                         const PoseStream& eye,
                                                         const TimeAlignmentOptions& options = {});

/// The invariant signal of one stream on its uniform grid (exposed for diagnostics and tests).
struct SampledSignal {
  double origin = 0;          ///< grid origin (s, the stream's clock): its first stamp
  double step = 0;            ///< h (s)
  std::vector<double> value;  ///< g(origin + i h)
  std::vector<char> valid;    ///< 1 if the window [s, s+D] lies inside the stream and no gap
};

/// g(origin + i h) for i = 0, 1, ... while origin + i h + D <= the last stamp (grid points are
/// stretched to origin + i h / (1 + stretch) when stretch != 0). max_gap as in the options
/// (0: factor times the median period). Throws InvalidArgument as estimate_time_offset.
SampledSignal sample_invariant_signal(const PoseStream& stream, InvariantSignal signal,
                                      double window, double step, double max_gap = 0,
                                      double max_gap_factor = 3.0, double stretch = 0);

/// ZNCC of the eye signal against the hand signal at integer lags L in [lag_min, lag_max] (eye
/// sample j against hand sample j + L), normalized per lag over the valid overlap. Lags with
/// fewer than min_overlap valid pairs, or zero variance, get -infinity. use_fft selects the FFTW
/// path (all lags by six real FFT cross-correlations) or direct sums; both give the same values
/// to ~1e-12. Exposed so that tests can check one against the other.
std::vector<double> zncc_lags(const SampledSignal& hand, const SampledSignal& eye, long lag_min,
                              long lag_max, std::size_t min_overlap, bool use_fft);

}  // namespace axxb::invariants
