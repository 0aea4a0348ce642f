// cli/option_limits.h: the bounds the `axxb` options are checked against (cli/common.h validators),
// each with the reason for its value. A value outside its bound exits 2 before any work,
// with a message naming the option and the accepted range (docs/robustness.md).
#pragma once

#include <cstddef>

namespace axxb::cli::limits {

// Durations, windows, steps and offsets in seconds: 1e9 s is 31 years, longer than any log
// (a larger value is a unit mistake, e.g. nanoseconds given as seconds).
inline constexpr double kMaxSeconds = 1e9;

// Points of one invariant-signal grid (span / step) in `align`: each point costs ~100 bytes
// of signal and FFT buffers (measured: step 1e-6 on a 60 s log took 6.3 GB), so 1e7 points
// stay near 1 GB; the default step 5 ms reaches it only for a 14-hour log.
inline constexpr double kMaxGridPoints = 1e7;

// Drift candidates of `align --drift` (2 max_drift / grid step + 1; each is a full offset
// search): the default +-500 ppm needs 49, and 2001 is +-20000 ppm at the default step.
inline constexpr double kMaxDriftCandidates = 2001;

// The drift bound of `align --max-drift` in ppm: the time alignment refuses |drift| >= 0.1.
inline constexpr double kMaxDriftPpm = 1e5 - 1;

// Samples per simulated stream (rate x duration): the simulator keeps ~200 bytes per sample
// in memory and writes ~100 bytes per line, so 1e7 samples are ~2 GB of RAM and 1 GB of file.
inline constexpr double kMaxSimulatedSamples = 1e7;

// Sinusoids per velocity component of `simulate`: every CVODE right-hand-side evaluation sums
// all of them, so the cost grows linearly; 1000 is far more than any smooth motion needs.
inline constexpr int kMaxSinusoids = 1000;

// Oscillations of the fastest simulated sinusoid over the log (duration x max frequency):
// CVODE takes tens of steps per oscillation, so 1e6 of them is minutes of integration.
inline constexpr double kMaxOscillations = 1e6;

// Threads of `calibrate --threads`: more than the cores only adds hand-offs; 1024 is beyond any
// machine it runs on (a larger value is a typo), and each thread costs a stack.
inline constexpr int kMaxThreads = 1024;

// Random gaps per simulated stream: each is drawn and checked against every sample.
inline constexpr int kMaxRandomGaps = 10000;

// Translations of a simulated X, W or initial pose (m): 1e6 m (1000 km) is no hand-eye set-up,
// and keeps every written number far below the reader's 1e150 limit.
inline constexpr double kMaxSimulatedTranslation = 1e6;

// Components of the simulated rotation axis (a direction, normalized by the simulator): any
// scale up to 1e6 normalizes exactly; larger values are typos.
inline constexpr double kMaxAxisComponent = 1e6;

// Sampling rate in Hz (simulate --*-rate, convert --rate): above 1e9 Hz stamps are closer than
// 1 ns, and below 1e-6 Hz (one pose in 11 days) i / rate overflows the seconds a log can hold.
inline constexpr double kMinRate = 1e-6;
inline constexpr double kMaxRate = 1e9;

// |time offset|, |start| and gap ends of a simulated stream (s): a stamp of 1e10 s still
// resolves 2 us (the spacing of doubles there); larger values are unit mistakes.
inline constexpr double kMaxSimulatedTime = 1e10;

// Noise sigmas (rad for rotations, length unit for translations): a rotation sigma above pi
// wraps around, and 1e6 length units is a unit mistake for any pose noise.
inline constexpr double kMaxRotationSigma = 3.141592653589793;
inline constexpr double kMaxTranslationSigma = 1e6;

// Rotation amplitude per simulated sinusoid (rad): ten turns of amplitude is already a
// spinning hand; more only makes CVODE re-anchor more often.
inline constexpr double kMaxRotationAmplitude = 62.83185307179586;

// CVODE tolerances: below 1e-15 the requested precision is finer than a double holds and the
// integrator never meets it; above 1 no digit is asked for.
inline constexpr double kMinTolerance = 1e-15;
inline constexpr double kMaxTolerance = 1;

// Motions formed from N paired poses by `solve --pairs all|selected|vq` (N (N - 1) / 2): each
// is a 4x4 pose pair (~300 bytes), so 1e7 of them are 3 GB before any solver starts.
inline constexpr double kMaxMotionPairs = 1e7;

// `solve --hand-scale / --eye-scale`: a length unit conversion; km to nm is 1e12, and a scale
// beyond 1e12 either way turns metre-scale translations into values near the readers' 1e150 cap
// after a few products.
inline constexpr double kMaxUnitScale = 1e12;

// Clusters of `solve --pairs vq`: each is a motion kept; more than 1e6 is no selection.
inline constexpr double kMaxClusters = 1e6;

}  // namespace axxb::cli::limits
