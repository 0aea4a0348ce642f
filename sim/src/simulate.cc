// Two unsynchronized pose streams from one integrated hand trajectory. See axxb/sim/simulate.h.
#include "axxb/sim/simulate.h"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <sstream>

#include "random.h"

namespace axxb::sim {

namespace {

using detail::normal;
using detail::uniform;
using detail::uniform01;

// Purposes of the independent engines (detail::engine). Fixed forever: changing one would
// change every simulated log for a given seed.
enum Purpose : std::uint32_t { kTruth = 1, kProfile = 2, kHand = 3, kEye = 4 };

void require(bool ok, const std::string& stream, const std::string& what, double value) {
  if (!ok) {
    std::ostringstream msg;
    msg << stream << ": " << what << " (got " << value << ")";
    throw InvalidArgument(msg.str());
  }
}

void validate_stream(const StreamOptions& s, const std::string& name) {
  require(std::isfinite(s.rate_hz) && s.rate_hz > 0, name, "rate_hz must be finite and > 0",
          s.rate_hz);
  require(std::isfinite(s.start), name, "start must be finite", s.start);
  require(std::isfinite(s.duration) && s.duration >= 0, name, "duration must be finite and >= 0",
          s.duration);
  require(std::isfinite(s.jitter_std) && s.jitter_std >= 0, name, "jitter_std must be >= 0",
          s.jitter_std);
  require(s.dropout_probability >= 0 && s.dropout_probability <= 1, name,
          "dropout_probability must be in [0, 1]", s.dropout_probability);
  require(s.outlier_fraction >= 0 && s.outlier_fraction <= 1, name,
          "outlier_fraction must be in [0, 1]", s.outlier_fraction);
  require(std::isfinite(s.rotation_noise) && s.rotation_noise >= 0, name,
          "rotation_noise must be >= 0", s.rotation_noise);
  require(std::isfinite(s.translation_noise) && s.translation_noise >= 0, name,
          "translation_noise must be >= 0", s.translation_noise);
  require(std::isfinite(s.noise_correlation_time) && s.noise_correlation_time >= 0, name,
          "noise_correlation_time must be finite and >= 0", s.noise_correlation_time);
  for (const Interval& g : s.gaps) {
    require(std::isfinite(g.start) && std::isfinite(g.end) && g.end >= g.start, name,
            "a gap needs finite start <= end, start", g.start);
  }
  require(s.random_gaps >= 0, name, "random_gaps must be >= 0", s.random_gaps);
  if (s.random_gaps > 0) {
    require(std::isfinite(s.random_gap_length) && s.random_gap_length > 0 &&
                s.random_gap_length <= s.duration,
            name, "random_gap_length must be in (0, duration]", s.random_gap_length);
  }
  // 1e9 samples would not fit in memory anyway; this keeps the count below in range.
  require(s.duration * s.rate_hz < 1e9, name, "duration * rate_hz must be < 1e9",
          s.duration * s.rate_hz);
}

void require_pose(const std::optional<lie::Se3d>& H, const char* what) {
  if (H && !H->matrix().allFinite()) {
    throw InvalidArgument(std::string(what) + " has a non-finite entry");
  }
}

// Nominal capture times, stamps (capture + jitter), gaps and dropouts of one stream, in the
// stream's own clock. Returns (stamp, capture time) pairs sorted by stamp.
struct Drawn {
  std::vector<double> stamps, captures;
};

Drawn draw_stream(const StreamOptions& s, std::mt19937_64& rng, StreamSamples& out) {
  out.gaps = s.gaps;
  for (int g = 0; g < s.random_gaps; ++g) {
    const double a = uniform(rng, s.start, s.start + s.duration - s.random_gap_length);
    out.gaps.push_back({a, a + s.random_gap_length});
  }
  // The count is computed with a small tolerance so that duration * rate that is an integer up
  // to rounding (60 s * 30 Hz) includes its last sample.
  const auto n = static_cast<std::size_t>(std::floor(s.duration * s.rate_hz + 1e-9)) + 1;
  out.nominal_count = n;
  std::vector<std::pair<double, double>> samples;  // (stamp, capture)
  samples.reserve(n);
  for (std::size_t k = 0; k < n; ++k) {
    const double capture = s.start + static_cast<double>(k) / s.rate_hz;
    // Always draw the jitter, even when jitter_std = 0, so that the other draws do not shift
    // when only the jitter option changes.
    const double stamp = capture + s.jitter_std * normal(rng);
    samples.emplace_back(stamp, capture);
  }
  std::stable_sort(samples.begin(), samples.end(),
                   [](const auto& a, const auto& b) { return a.first < b.first; });
  Drawn d;
  for (const auto& [stamp, capture] : samples) {
    const double u = uniform01(rng);
    const bool in_gap = std::any_of(out.gaps.begin(), out.gaps.end(), [&](const Interval& g) {
      return stamp >= g.start && stamp < g.end;
    });
    if (in_gap) {
      ++out.gap_count;
    } else if (u < s.dropout_probability) {
      ++out.dropout_count;
    } else {
      d.stamps.push_back(stamp);
      d.captures.push_back(capture);
    }
  }
  return d;
}

// Noise exp(eta) on the right (i.i.d. or AR(1) in capture time, StreamOptions::
// noise_correlation_time), then outliers: a uniform rotation and a translation uniform in
// the bounding box of the stream's true positions (plausible values, not obviously absurd ones).
void corrupt(const StreamOptions& s, std::mt19937_64& rng, StreamSamples& out) {
  const std::size_t n = out.true_poses.size();
  out.poses.resize(n);
  const double T = s.noise_correlation_time;
  Vector6d eta = Vector6d::Zero();
  for (std::size_t i = 0; i < n; ++i) {
    Vector6d e;
    for (int k = 0; k < 3; ++k) e(k) = s.rotation_noise * normal(rng);
    for (int k = 3; k < 6; ++k) e(k) = s.translation_noise * normal(rng);
    if (T > 0 && i > 0) {
      // Same draws as the i.i.d. case, mixed: the marginal stays N(0, sigma^2) at any phi.
      const double phi = std::exp(-std::abs(out.capture_times[i] - out.capture_times[i - 1]) / T);
      eta = phi * eta + std::sqrt(1 - phi * phi) * e;
    } else {
      eta = e;  // T = 0 takes this branch for every sample: the i.i.d. draws, bit for bit
    }
    out.poses[i] = out.true_poses[i] * lie::Se3d::exp(eta);
  }
  const auto n_out = static_cast<std::size_t>(std::llround(s.outlier_fraction * n));
  if (n_out == 0 || n == 0) return;
  Eigen::Vector3d lo = out.true_poses[0].translation(), hi = lo;
  for (const lie::Se3d& H : out.true_poses) {
    lo = lo.cwiseMin(H.translation());
    hi = hi.cwiseMax(H.translation());
  }
  // Partial Fisher-Yates: the first n_out entries of idx are a uniform random subset.
  std::vector<std::size_t> idx(n);
  std::iota(idx.begin(), idx.end(), 0);
  for (std::size_t i = 0; i < n_out; ++i) {
    const std::size_t j = i + static_cast<std::size_t>(uniform01(rng) * (n - i));
    std::swap(idx[i], idx[std::min(j, n - 1)]);
  }
  idx.resize(n_out);
  std::sort(idx.begin(), idx.end());
  for (std::size_t i : idx) {
    Eigen::Vector3d t;
    for (int k = 0; k < 3; ++k) t(k) = uniform(rng, lo(k), hi(k));
    out.poses[i] = lie::Se3d(detail::uniform_rotation(rng), t);
  }
  out.outlier_indices = std::move(idx);
}

}  // namespace

Trajectory SimulationResult::trajectory() const {
  return Trajectory(*options.profile, *options.initial_pose, options.hand.start,
                    options.integrator);
}

Result<SimulationResult> simulate(const SimulationOptions& options) {
  validate_stream(options.hand, "hand");
  validate_stream(options.eye, "eye");
  if (!std::isfinite(options.time_offset)) throw InvalidArgument("time_offset is not finite");
  if (!std::isfinite(options.drift_ppm) || std::abs(options.drift_ppm) >= 1e5) {
    std::ostringstream msg;
    msg << "drift_ppm must be finite with |drift_ppm| < 1e5 (got " << options.drift_ppm << ")";
    throw InvalidArgument(msg.str());
  }
  require_pose(options.X, "X");
  require_pose(options.W, "W");
  require_pose(options.initial_pose, "initial_pose");

  SimulationResult r;
  r.options = options;
  std::mt19937_64 truth_rng = detail::engine(options.seed, kTruth);
  // Always draw all three, so that giving X does not change the drawn W.
  const lie::Se3d X_draw(detail::uniform_rotation(truth_rng),
                         detail::random_vector(truth_rng, uniform(truth_rng, 0.05, 0.2)));
  const lie::Se3d W_draw(detail::uniform_rotation(truth_rng),
                         detail::random_vector(truth_rng, uniform(truth_rng, 0.5, 2.0)));
  const lie::Se3d P0_draw(detail::uniform_rotation(truth_rng),
                          detail::random_vector(truth_rng, uniform(truth_rng, 0.3, 0.8)));
  r.X = options.X.value_or(X_draw);
  r.W = options.W.value_or(W_draw);
  r.options.X = r.X;
  r.options.W = r.W;
  r.options.initial_pose = options.initial_pose.value_or(P0_draw);
  if (!options.profile) {
    std::mt19937_64 profile_rng = detail::engine(options.seed, kProfile);
    r.options.profile = random_profile(options.motion, profile_rng, options.hand.start);
  }
  const Trajectory trajectory = r.trajectory();  // validates the profile and integrator options

  std::mt19937_64 hand_rng = detail::engine(options.seed, kHand);
  std::mt19937_64 eye_rng = detail::engine(options.seed, kEye);
  const Drawn hand = draw_stream(options.hand, hand_rng, r.hand);
  const Drawn eye = draw_stream(options.eye, eye_rng, r.eye);
  for (const auto& [name, d] : {std::pair<const char*, const Drawn*>{"hand", &hand},
                                std::pair<const char*, const Drawn*>{"eye", &eye}}) {
    if (d->stamps.empty()) {
      return Error{ErrorCode::kTooFewSamples,
                   std::string(name) + " stream has no sample left after gaps and dropouts"};
    }
  }
  r.hand.stamps = hand.stamps;
  r.hand.capture_times = hand.captures;
  r.eye.stamps = eye.stamps;
  r.drift_reference_time = eye.stamps.front();
  const double drift = options.drift_ppm * 1e-6;
  r.eye.capture_times.reserve(eye.captures.size());
  for (double e : eye.captures) {
    r.eye.capture_times.push_back(e + options.time_offset + drift * (e - r.drift_reference_time));
  }

  // One integration for both streams.
  std::vector<double> times = r.hand.capture_times;
  times.insert(times.end(), r.eye.capture_times.begin(), r.eye.capture_times.end());
  Result<std::vector<lie::Se3d>> P = trajectory.evaluate(times, &r.integration);
  if (!P) return P.error();
  const std::size_t nh = r.hand.capture_times.size();
  r.hand.true_poses.assign(P->begin(), P->begin() + static_cast<std::ptrdiff_t>(nh));
  r.eye.true_poses.reserve(r.eye.capture_times.size());
  for (std::size_t i = nh; i < P->size(); ++i) r.eye.true_poses.push_back(r.W * (*P)[i] * r.X);

  corrupt(options.hand, hand_rng, r.hand);
  corrupt(options.eye, eye_rng, r.eye);
  return r;
}

}  // namespace axxb::sim
