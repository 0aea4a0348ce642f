// The noise model of the refinement (pipeline.h, eye_model.h NoiseModel): each log's stamp
// jitter and pose noise from the log alone, and the residual noise split into eye and hand parts.
#include <algorithm>
#include <cmath>

#include "pipeline.h"

namespace axxb::calibrate::detail {

namespace {

// Pushes |x| per component of a 3-block residual x for a pooled MAD. With a direction d (a
// velocity, when stamp jitter is modelled) only the two components orthogonal to d: stamp jitter
// moves a residual along the velocity (NoiseModel), so the orthogonal ones see the pose noise
// alone. Why: the MAD of all components is then that of a heavy-tailed scale mixture, and
// subtracting the typical jitter variance from it left the pose noise at its floor (2 ms jitter:
// whitened residual norms 1.4x too large, 6% of clean samples failed the inlier gate, and the
// time offset's std under-reported 1.7x; bench/streams_accuracy).
void push_components(const Eigen::Vector3d& x, const Eigen::Vector3d* d, std::vector<double>* out) {
  const double n = d ? d->norm() : 0.0;
  if (!(n > 0)) {
    for (int i = 0; i < 3; ++i) out->push_back(std::abs(x(i)));
    return;
  }
  const Eigen::Vector3d e = *d / n;
  // Any orthonormal basis of the plane: an isotropic Gaussian has N(0, s^2) components in each.
  const Eigen::Vector3d a = e.unitOrthogonal(), b = e.cross(a);
  out->push_back(std::abs(x.dot(a)));
  out->push_back(std::abs(x.dot(b)));
}

// Hand samples per chunk of hand_noise's parallel pass (the medians do not depend on the order
// the components are pooled in, so any chunking gives the same numbers).
constexpr std::size_t kHandNoiseChunk = 16384;

// hand_noise's components of the interior samples k in [k0, k1) into *a, *t.
void hand_noise_components(const PoseStream& s, double gap, bool orthogonal, std::size_t k0,
                           std::size_t k1, std::vector<double>* a_out, std::vector<double>* t_out) {
  std::vector<double>& a = *a_out;
  std::vector<double>& t = *t_out;
  for (std::size_t k = k0; k < k1; ++k) {
    const double d0 = s.t[k] - s.t[k - 1], d1 = s.t[k + 1] - s.t[k];
    if (d0 > gap || d1 > gap) continue;
    const double f = d0 / (d0 + d1);
    const Se3d pred = lie::interpolate(s.pose[k - 1], s.pose[k + 1], f);
    const Vector6d d =
        (pred.inverse() * s.pose[k]).log() / std::sqrt(1 + (1 - f) * (1 - f) + f * f);
    const Vector6d v =
        orthogonal ? (s.pose[k - 1].inverse() * s.pose[k + 1]).log() : Vector6d(Vector6d::Zero());
    const Eigen::Vector3d vr = v.head<3>(), vt = v.tail<3>();
    push_components(d.head<3>(), orthogonal ? &vr : nullptr, &a);
    push_components(d.tail<3>(), orthogonal ? &vt : nullptr, &t);
  }
}

// Per-component noise variances of the hand poses (rad^2, length unit^2) from the hand log
// alone: each interior sample k against the geodesic through its neighbours,
//   d_k = log^v(interp(H_{k-1}, H_{k+1}, f)^-1 H_k),  f = (t_k - t_{k-1}) / (t_{k+1} - t_{k-1}),
// has variance (1 + (1 - f)^2 + f^2) v for i.i.d. pose noise v; the motion's curvature adds
// about |acceleration| dt^2 / 8 (2e-5 rad at 1 rad/s^2 and 100 Hz: negligible against pose
// noise). Robust scale: 1.4826 MAD of the normalized, pooled components (outlier poses and gap
// neighbours do not count). With orthogonal (hand stamp jitter modelled), only the components
// orthogonal to the local velocity log^v(H_{k-1}^-1 H_{k+1}) count (push_components): the jitter
// moves H_k along it. Returns (0, 0) for fewer than 3 samples.
std::pair<double, double> hand_noise(const PoseStream& s, double gap, bool orthogonal,
                                     int threads) {
  const std::size_t chunks = (s.size() + kHandNoiseChunk - 1) / kHandNoiseChunk;
  std::vector<std::vector<double>> pa(chunks), pt(chunks);
  parallel_for(chunks, threads, [&](std::size_t c) {
    hand_noise_components(s, gap, orthogonal, std::max<std::size_t>(1, c * kHandNoiseChunk),
                          std::min(s.size() - 1, (c + 1) * kHandNoiseChunk), &pa[c], &pt[c]);
  });
  std::vector<double> a, t;
  for (std::size_t c = 0; c < chunks; ++c) {
    a.insert(a.end(), pa[c].begin(), pa[c].end());
    t.insert(t.end(), pt[c].begin(), pt[c].end());
    pa[c] = {};
    pt[c] = {};
  }
  if (a.empty()) return {0, 0};
  const double sa = stats::mad_sigma_about_zero(a), st = stats::mad_sigma_about_zero(t);
  return {sa * sa, st * st};
}

// Stamp jitter below this fraction of the median period is the rounding of stamps, not jitter
// (a log shifted by 100 s has intervals that differ by ~1e-14 s).
constexpr double kJitterRoundingFraction = 1e-4;
// Fewer stamp intervals than this give no jitter estimate.
constexpr std::size_t kMinJitterIntervals = 10;

// Standard deviation (s) of i.i.d. stamp jitter on a regular clock from the stamps alone: the
// intervals t_{k+1} - t_k = T + d_{k+1} - d_k have variance 2 j^2, so j = 1.4826 MAD / sqrt(2)
// of the intervals about their median T. Intervals farther than T from it (dropouts, gaps) do not
// count. 0 for too few intervals, and below kJitterRoundingFraction T: that must not switch the
// noise estimate to its jitter form (push_components) for a 1e-14 s effect; the jitter's own
// effect there, j |velocity|, is far below any pose noise (3 us at 1 rad/s is 3 urad). Coarser
// clock quantization and an irregular (but exactly stamped) clock do count as jitter: they are
// read as noise along the velocity, a conservative reading.
double stamp_jitter(const PoseStream& s) {
  std::vector<double> d;
  for (std::size_t k = 0; k + 1 < s.size(); ++k) d.push_back(s.t[k + 1] - s.t[k]);
  if (d.size() < kMinJitterIntervals) return 0;
  const double T = stats::median(d);
  std::vector<double> dev;
  for (double x : d) {
    if (std::abs(x - T) < T) dev.push_back(std::abs(x - T));
  }
  if (dev.size() < kMinJitterIntervals) return 0;
  const double j = stats::kMadToSigma * stats::median(dev) / std::sqrt(2.0);
  return j < kJitterRoundingFraction * T ? 0.0 : j;
}

// Half-width, in hand periods, of the central difference of the hand velocity: one segment's
// log / dt would carry sqrt(2) sigma_hand / dt of noise (0.14 rad/s at 1 mrad and 100 Hz).
constexpr double kVelocityHalfWidthPeriods = 5;

// Hand body velocity xi_hand(t) (rad/s, length unit/s) at each time, a central difference
// log^v(P(t - h)^-1 P(t + h)) / 2h over h = kVelocityHalfWidthPeriods hand periods (clipped to
// the log).
std::vector<Vector6d> hand_velocities(const PoseStream& hand, double period,
                                      const std::vector<double>& times) {
  const double h = kVelocityHalfWidthPeriods * period;
  std::vector<Vector6d> out(times.size());
  for (std::size_t i = 0; i < times.size(); ++i) {
    const double a = std::max(hand.front(), times[i] - h);
    const double b = std::min(hand.back(), times[i] + h);
    out[i] = b > a ? Vector6d((invariants::interpolate(hand, a).inverse() *
                               invariants::interpolate(hand, b))
                                  .log() /
                              (b - a))
                   : Vector6d::Zero();
  }
  return out;
}

// The eye part of the residual variance keeps at least this fraction of the total: a hand
// estimate inflated by curvature (slow hand logs) must not leave the eye samples with no noise.
constexpr double kMinEyeNoiseFraction = 0.1;

// Splits the total per-component residual variances (total_r, total_t, measured over samples
// whose weights c = (1 - u)^2 + u^2 average mean_c) into eye and hand parts, given the hand log's
// own noise (hand_noise).
NoiseModel split_noise(double total_r, double total_t, double mean_c,
                       std::pair<double, double> hand) {
  NoiseModel n;
  n.eye_r = std::max(total_r - mean_c * hand.first, kMinEyeNoiseFraction * total_r);
  n.eye_t = std::max(total_t - mean_c * hand.second, kMinEyeNoiseFraction * total_t);
  n.hand_r = (total_r - n.eye_r) / mean_c;
  n.hand_t = (total_t - n.eye_t) / mean_c;
  return n;
}

// Per-component robust sigma (MAD of the pooled components about zero) of rotation and
// translation residuals; with vel, of the components orthogonal to each sample's velocity
// (push_components).
std::pair<double, double> mad_sigmas(const std::vector<Vector6d>& r,
                                     const std::vector<Vector6d>* vel) {
  std::vector<double> a, t;
  a.reserve(3 * r.size());
  t.reserve(3 * r.size());
  for (std::size_t i = 0; i < r.size(); ++i) {
    const Eigen::Vector3d vr = vel ? Eigen::Vector3d((*vel)[i].head<3>()) : Eigen::Vector3d::Zero();
    const Eigen::Vector3d vt = vel ? Eigen::Vector3d((*vel)[i].tail<3>()) : Eigen::Vector3d::Zero();
    push_components(r[i].head<3>(), vel ? &vr : nullptr, &a);
    push_components(r[i].tail<3>(), vel ? &vt : nullptr, &t);
  }
  return {stats::mad_sigma_about_zero(a), stats::mad_sigma_about_zero(t)};
}

}  // namespace

HandLog::HandLog(const PoseStream& hand, const CalibrateOptions& o,
                 const std::vector<std::size_t>* outliers)
    : stream(hand), model(hand), period(invariants::median_period(hand)) {
  gap = gap_threshold(period, o.max_gap, o.gap_factor);
  if (o.alignment.outlier_threshold > 0) {
    std::vector<std::size_t> removed;
    if (!outliers) {
      removed = invariants::outlier_pose_indices(hand, o.alignment.outlier_threshold,
                                                 o.alignment.max_gap, o.alignment.max_gap_factor);
    }
    const std::vector<std::size_t>& r = outliers ? *outliers : removed;
    if (!r.empty()) outlier.assign(hand.size(), 0);
    for (std::size_t i : r) outlier[i] = 1;
  }
  jitter = o.model_stamp_jitter ? stamp_jitter(hand) : 0;
  // Pose noise from the components orthogonal to the velocity when hand jitter is modelled
  // (push_components); without jitter from all components (bit-identical results).
  var = hand_noise(hand, gap, jitter > 0, thread_count(o));
}

LogNoise log_noise(const HandLog& hand, const PoseStream& eye, const Correspondences& c,
                   double tau0, const CalibrateOptions& o) {
  LogNoise n;
  n.jitter_eye = o.model_stamp_jitter ? stamp_jitter(eye) : 0;
  n.jitter_hand = hand.jitter;
  n.hand_velocity.assign(c.eye_index.size(), Vector6d::Zero());
  if (n.jitter()) {
    std::vector<double> times(c.eye_index.size());
    for (std::size_t i = 0; i < times.size(); ++i) times[i] = eye.t[c.eye_index[i]] + tau0;
    n.hand_velocity = hand_velocities(hand.stream, hand.period, times);
  }
  n.hand_var = hand.var;
  return n;
}

std::vector<Vector6d> eye_velocities(const LogNoise& n, const Se3d& X) {
  const Matrix6d Ad = lie::adjoint(X.inverse());
  std::vector<Vector6d> v(n.hand_velocity.size());
  for (std::size_t i = 0; i < v.size(); ++i) v[i] = Ad * n.hand_velocity[i];
  return v;
}

NoiseModel fit_noise(const std::vector<Vector6d>& r, const std::vector<double>& u,
                     const std::vector<Vector6d>& vel, const LogNoise& n,
                     const CalibrateOptions& o) {
  auto [sr, st] = mad_sigmas(r, n.jitter() ? &vel : nullptr);
  sr = std::max(sr, o.min_sigma_rotation);
  st = std::max(st, o.min_sigma_translation);
  double mean_c = 0;
  for (double x : u) mean_c += (1 - x) * (1 - x) + x * x;
  mean_c /= static_cast<double>(std::max<std::size_t>(u.size(), 1));
  NoiseModel m = split_noise(sr * sr, st * st, mean_c, n.hand_var);
  m.jitter_eye = n.jitter_eye * n.jitter_eye;
  m.jitter_hand = n.jitter_hand * n.jitter_hand;
  return m;
}

}  // namespace axxb::calibrate::detail
