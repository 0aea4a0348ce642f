// axxb/sim/simulate.h: simulated hand-eye logs from two unsynchronized pose streams.
//
// Model (docs/conventions.md; the calibration pipeline's model, docs/math.md 9 (a)):
//   hand log  P(t) = T_base_hand, t on the hand clock (the trajectory of axxb/sim/trajectory.h);
//   eye log   Q = T_world_eye = W P(h) X, X = T_hand_eye, W = T_world_base;
//   an eye pose whose capture time on the eye clock is e was taken at hand-clock time
//     h = e + tau + drift (e - s0),   s0 = the first eye stamp written,
//   so without jitter and drift the eye sample stamped s is Q(s) = W P(s + tau) X.
// Each stream samples its own clock at start + k / rate_hz; the written stamp is the capture
// time plus N(0, jitter_std^2). Samples whose stamp falls into a gap are removed, then each
// remaining one is dropped with dropout_probability; the pose gets right-multiplied noise
// exp(eta), eta ~ N(0, diag(rotation_noise^2 I3, translation_noise^2 I3)) (rad, m), i.i.d. or,
// with noise_correlation_time T > 0, an AR(1) sequence with correlation exp(-|dt| / T), and
// round(outlier_fraction n) samples chosen at random are replaced by a random pose.
// Everything is drawn from std::mt19937_64 engines seeded from `seed`, with hand-written
// uniform and normal transforms (the standard distributions are implementation-defined), so a
// seed gives the same log with any standard library.
#pragma once

#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "axxb/lie/core.h"
#include "axxb/lie/se3.h"
#include "axxb/sim/trajectory.h"

namespace axxb::sim {

/// A time interval [start, end) in seconds on one stream's clock.
struct Interval {
  double start = 0;
  double end = 0;
};

/// How one stream (hand or eye) is sampled and corrupted. Times in seconds on the stream's own
/// clock; noise sigmas in rad and m.
struct StreamOptions {
  double rate_hz = 100;
  double start = 0;       ///< capture time of the first nominal sample
  double duration = 60;   ///< nominal samples at start + k / rate_hz, 0 <= k / rate_hz <= duration
  double jitter_std = 0;  ///< stamp = capture time + N(0, jitter_std^2)
  double dropout_probability = 0;   ///< each sample (outside gaps) is dropped with this probability
  double outlier_fraction = 0;      ///< this fraction (rounded) of the written samples are outliers
  double rotation_noise = 1e-3;     ///< sigma of the rotation part of eta (rad)
  double translation_noise = 1e-3;  ///< sigma of the translation part of eta (m)
  /// Correlation time T (s) of the pose noise: eta follows a first-order autoregression over
  /// the written samples in stamp order, eta_i = phi_i eta_{i-1} + sqrt(1 - phi_i^2) n_i with
  /// phi_i = exp(-|c_i - c_{i-1}| / T) (c the capture times) and n_i ~ N(0, diag(sigma^2)), so
  /// each eta_i keeps the marginal N(0, diag(sigma^2)) of the i.i.d. case and
  /// corr(eta_i, eta_j) = exp(-|c_i - c_j| / T). 0: i.i.d. (the same draws, bit for bit).
  double noise_correlation_time = 0;
  std::vector<Interval> gaps;  ///< no stamp of this stream lies in any of these
  int random_gaps = 0;         ///< extra gaps of random_gap_length at uniform random starts
  double random_gap_length = 5.0;

  /// The defaults above with another rate.
  static StreamOptions at_rate(double rate) {
    StreamOptions s;
    s.rate_hz = rate;
    return s;
  }
};

/// Everything simulate() needs. The defaults give a realistic 60 s log: hand 100 Hz, eye
/// 30 Hz, tau = 0.1234 s, 1 mrad / 1 mm noise on both streams, general motion.
struct SimulationOptions {
  std::uint64_t seed = 1;
  ProfileOptions motion;
  StreamOptions hand = StreamOptions::at_rate(100.0);
  StreamOptions eye = StreamOptions::at_rate(30.0);
  double time_offset = 0.1234;  ///< tau (s): eye stamp s was taken at hand time s + tau
  double drift_ppm = 0;         ///< eye-to-hand clock rate error, 1e-6 per ppm
  /// Ground truth; drawn at random when empty: X with a uniform rotation and |t| uniform in
  /// [0.05, 0.2] m, W with a uniform rotation and |t| in [0.5, 2] m, and the hand pose at
  /// t = hand.start with a uniform rotation and |t| in [0.3, 0.8] m.
  std::optional<lie::Se3d> X;
  std::optional<lie::Se3d> W;
  std::optional<lie::Se3d> initial_pose;
  /// When set, used instead of a profile drawn from `motion`.
  std::optional<VelocityProfile> profile;
  IntegratorOptions integrator;
};

/// One simulated stream. The first four vectors are parallel and sorted by stamp.
struct StreamSamples {
  std::vector<double> stamps;                ///< as written (s, the stream's clock), sorted
  std::vector<lie::Se3d> poses;              ///< as written: noise and outliers applied
  std::vector<double> capture_times;         ///< hand-clock time at which each pose was taken (s)
  std::vector<lie::Se3d> true_poses;         ///< noise-free pose at the capture time
  std::vector<std::size_t> outlier_indices;  ///< into stamps/poses, increasing
  std::vector<Interval> gaps;                ///< all gaps applied (given and random)
  std::size_t nominal_count = 0;             ///< samples before gaps and dropouts
  std::size_t gap_count = 0;                 ///< removed because the stamp fell into a gap
  std::size_t dropout_count = 0;             ///< removed by random dropouts
};

/// A simulated pair of logs and the truth behind them.
struct SimulationResult {
  SimulationOptions options;        ///< as given, with X, W, initial_pose and profile filled in
  lie::Se3d X;                      ///< T_hand_eye
  lie::Se3d W;                      ///< T_world_base
  double drift_reference_time = 0;  ///< s0 of the drift model (the first eye stamp)
  StreamSamples hand;               ///< hand.poses ~ P(capture time)
  StreamSamples eye;                ///< eye.poses ~ W P(capture time) X
  IntegrationStats integration;

  /// The exact hand trajectory P(t) (t on the hand clock) behind both streams.
  Trajectory trajectory() const;
};

/// Simulates a hand and an eye log (model in the file comment).
/// Throws InvalidArgument on bad options: rate <= 0, duration < 0, negative jitter or noise,
/// a probability or fraction outside [0, 1], a gap with end < start, random_gaps < 0, a
/// random_gap_length <= 0 or > duration, non-finite tau or drift, |drift_ppm| >= 1e5, or a bad
/// motion, profile or integrator option. Returns kTooFewSamples when gaps and dropouts leave a
/// stream with no sample, and kSolverFailure when CVODE fails.
[[nodiscard]] Result<SimulationResult> simulate(const SimulationOptions& options);

/// Writes DIR/hand.tum, DIR/eye.tum and DIR/truth.json, creating DIR (and its parents) if
/// needed. TUM lines are "t tx ty tz qx qy qz qw" with 17 significant digits and w >= 0 after
/// one '#' comment line. truth.json holds X and W as {"matrix" (4x4 row-major), "translation",
/// "quaternion_xyzw"}, time_offset (s), drift (dimensionless) and drift_ppm,
/// drift_reference_time, the rates, noise, seed, every option, the velocity profile, the
/// initial pose, and per-stream counts and outlier indices. The three files are written as one
/// set (axxb::io::write_files_atomic): all to temporaries first, then renamed, truth.json last,
/// so a failed write (a full disk) leaves the previous set untouched. Throws InvalidArgument
/// ("PATH: reason") when the directory cannot be created or a file cannot be written.
void write_simulation(const SimulationResult& result, const std::string& directory);

/// The JSON text of truth.json (what write_simulation writes), for callers that store it
/// elsewhere.
std::string truth_json(const SimulationResult& result);

}  // namespace axxb::sim
