// uncertainty_coverage: does the covariance calibrate() reports hold? On logs simulated by
// axxb::sim with i.i.d. pose noise and with AR(1) pose noise of correlation time 0.2 s and 1 s
// (StreamOptions::noise_correlation_time, both streams), the error of X and tau is measured
// against the reported uncertainty, for Calibration::covariance_iid / time_offset_std_iid (the
// i.i.d. estimate), Calibration::covariance / time_offset_std (the correlation-robust one,
// docs/uncertainty.md) and the same covariance before the halves' scale factor (covariance /
// diagnostics.covariance_estimator.halves_scale). Then the bundled robot-arm logs split in
// halves, as the built-in check does and as a user would (each half's eye log calibrated alone
// with default options). Prints Markdown for docs/benchmarks.md, "Uncertainty coverage".
//
// Usage: uncertainty_coverage [--trials T] [--duration S] [--seed N] [--data DIR]
//   --trials T    trials per cell (default 200); trial t uses seed N + t in every cell
//   --duration S  length of both logs (default 60 s: 1801 eye poses at 30 Hz)
//   --data DIR    the data directory holding robot_arm_real/ (default: the source tree's)
//
// Per trial: delta = log(X_est^-1 X_true) (X_true = X_est exp(delta), the covariance's
// convention), d2 = delta^T C^-1 delta, inside the 95 % ellipsoid when d2 <= 12.59 (chi-square,
// 6 dof); tau: z^2 = (tau_est - tau_true)^2 / std^2, inside when z^2 <= 3.84 (1 dof). A
// covariance that holds gives mean d2 / dof near 1 and 95 % inside. Logs: the simulator's
// defaults (general motion, hand 100 Hz, eye 30 Hz, 1 mrad / 1 mm on both streams, tau =
// 0.1234 s, X and W drawn per trial); calibrate() with force (a refused answer is still
// scored) and default options otherwise (split halves and their scale on).
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "axxb/calibrate/calibrate.h"
#include "axxb/io/pose_io.h"
#include "axxb/sim/simulate.h"

namespace {

using axxb::Matrix6d;
using axxb::Vector6d;
using axxb::calibrate::Calibration;
using axxb::invariants::PoseStream;

// 95 % quantiles of chi-square with 6 and 1 degrees of freedom.
constexpr double kChi2_6_95 = 12.5916;
constexpr double kChi2_1_95 = 3.8415;

struct Tally {
  double sum_d2 = 0, sum_z2 = 0;
  int inside_x = 0, inside_tau = 0, n = 0;
  void add(double d2, double z2) {
    if (!std::isfinite(d2) || !std::isfinite(z2)) return;
    sum_d2 += d2;
    sum_z2 += z2;
    inside_x += d2 <= kChi2_6_95;
    inside_tau += z2 <= kChi2_1_95;
    ++n;
  }
};

double mahalanobis2(const Vector6d& d, const std::optional<Matrix6d>& C) {
  if (!C) return NAN;
  return d.dot(C->ldlt().solve(d));
}

PoseStream to_stream(const axxb::sim::StreamSamples& s) {
  PoseStream p;
  p.t = s.stamps;
  p.pose = s.poses;
  return p;
}

// One cell: `trials` simulated logs at correlation time T; prints a table row per estimator.
void cell(double T, int trials, double duration, std::uint64_t seed) {
  Tally iid, hac, unscaled;
  int failed = 0;
  double bandwidth = 0;
  for (int t = 0; t < trials; ++t) {
    axxb::sim::SimulationOptions o;
    o.seed = seed + static_cast<std::uint64_t>(t);
    o.hand.duration = o.eye.duration = duration;
    o.hand.noise_correlation_time = o.eye.noise_correlation_time = T;
    auto s = axxb::sim::simulate(o);
    if (!s.ok()) {
      ++failed;
      continue;
    }
    axxb::calibrate::CalibrateOptions co;
    co.force = true;
    auto r = axxb::calibrate::calibrate(to_stream(s->hand), to_stream(s->eye), co);
    if (!r.ok()) {
      ++failed;
      continue;
    }
    const Vector6d delta = (r->X.inverse() * s->X).log();
    const double dt = r->time_offset - s->options.time_offset;
    iid.add(mahalanobis2(delta, r->covariance_iid), dt * dt / std::pow(r->time_offset_std_iid, 2));
    const double z2 = dt * dt / std::pow(r->time_offset_std, 2);
    hac.add(mahalanobis2(delta, r->covariance), z2);
    const double s2 = r->diagnostics.covariance_estimator.halves_scale;
    if (r->covariance) unscaled.add(mahalanobis2(delta, *r->covariance / s2), z2);
    bandwidth += r->diagnostics.covariance_estimator.bandwidth_s;
  }
  for (const auto& [name, x] : {std::pair{"covariance_iid", &iid},
                                std::pair{"covariance before the halves' scale", &unscaled},
                                std::pair{"covariance", &hac}}) {
    std::printf("| %s | %s | %d | %.2f | %.0f %% | %.2f | %.0f %% |\n",
                T > 0 ? (std::to_string(T).substr(0, 3) + " s").c_str() : "i.i.d.", name, x->n,
                x->sum_d2 / (6.0 * x->n), 100.0 * x->inside_x / x->n, x->sum_z2 / x->n,
                100.0 * x->inside_tau / x->n);
  }
  std::fprintf(stderr, "T = %g: %d failed, mean bandwidth %.2f s\n", T, failed,
               bandwidth / std::max(trials - failed, 1));
}

PoseStream read_stream(const std::string& path) {
  const axxb::io::PoseLog log = axxb::io::read_pose_file(path);
  PoseStream s;
  s.t = log.stamps;
  s.pose = log.poses;
  return s;
}

// The eye samples of s before (first) or from (!first) the middle of its time span.
PoseStream half_of(const PoseStream& s, bool first) {
  const double split = 0.5 * (s.t.front() + s.t.back());
  PoseStream h;
  for (std::size_t k = 0; k < s.t.size(); ++k) {
    if ((s.t[k] < split) == first) {
      h.t.push_back(s.t[k]);
      h.pose.push_back(s.pose[k]);
    }
  }
  return h;
}

double d2_of(const Calibration& a, const Calibration& b, const std::optional<Matrix6d>& Ca,
             const std::optional<Matrix6d>& Cb) {
  if (!Ca || !Cb) return NAN;
  const Vector6d d = (a.X.inverse() * b.X).log();
  return d.dot((*Ca + *Cb).ldlt().solve(d));
}

void real_halves(const std::string& data) {
  const PoseStream hand = read_stream(data + "/robot_arm_real/hand.tum");
  const PoseStream eye = read_stream(data + "/robot_arm_real/eye.tum");
  auto r = axxb::calibrate::calibrate(hand, eye);
  if (!r.ok() || !r->halves) {
    std::printf("robot arm: calibrate failed\n");
    return;
  }
  const axxb::calibrate::HalvesAgreement& h = *r->halves;
  std::printf(
      "\nRobot arm (data/robot_arm_real) split at the middle of the eye log: halves "
      "differ by %.3f deg, %.1f mm (%zu / %zu inliers); bandwidth of the whole log %.2f s, its "
      "halves' scale factor %.2f.\n\n",
      h.rotation_deg, h.translation * 1000, h.inliers_first, h.inliers_second,
      r->diagnostics.covariance_estimator.bandwidth_s,
      r->diagnostics.covariance_estimator.halves_scale);
  // As a user would: each half's eye log calibrated alone (own alignment, bandwidth, halves).
  axxb::calibrate::CalibrateOptions co;
  co.force = true;
  auto a = axxb::calibrate::calibrate(hand, half_of(eye, true), co);
  auto b = axxb::calibrate::calibrate(hand, half_of(eye, false), co);
  if (!a.ok() || !b.ok()) {
    std::printf("robot arm: a half failed to calibrate\n");
    return;
  }
  const auto unscaled = [](const Calibration& c) -> std::optional<Matrix6d> {
    if (!c.covariance) return std::nullopt;
    return *c.covariance / c.diagnostics.covariance_estimator.halves_scale;
  };
  const auto tau_z = [&](double sa, double sb) {
    return (a->time_offset - b->time_offset) / std::hypot(sa, sb);
  };
  std::printf(
      "| estimator | built-in check (halves refitted at the whole log's bandwidth): d2 | "
      "tau_z | each half calibrated alone: d2 (goal <= 16.8) | tau_z (goal within 3) |\n");
  std::printf("|---|---|---|---|---|\n");
  std::printf("| covariance_iid | %.1f | %.2f | %.1f | %.2f |\n", h.d2_iid, h.tau_z_iid,
              d2_of(*a, *b, a->covariance_iid, b->covariance_iid),
              tau_z(a->time_offset_std_iid, b->time_offset_std_iid));
  std::printf("| covariance before the halves' scale | %.1f | %.2f | %.1f | %.2f |\n", h.d2,
              h.tau_z, d2_of(*a, *b, unscaled(*a), unscaled(*b)),
              tau_z(a->time_offset_std, b->time_offset_std));
  std::printf("| covariance (each half's own halves' scale: %.2f, %.2f) | - | - | %.1f | %.2f |\n",
              a->diagnostics.covariance_estimator.halves_scale,
              b->diagnostics.covariance_estimator.halves_scale,
              d2_of(*a, *b, a->covariance, b->covariance),
              tau_z(a->time_offset_std, b->time_offset_std));
}

}  // namespace

int main(int argc, char** argv) {
  int trials = 200;
  double duration = 60;
  std::uint64_t seed = 5000;
  std::string data = AXXB_SOURCE_DIR "/data";
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (i + 1 >= argc) {
      std::fprintf(stderr,
                   "usage: uncertainty_coverage [--trials T] [--duration S] [--seed N] "
                   "[--data DIR]\n");
      return 2;
    }
    const char* v = argv[++i];
    if (a == "--trials")
      trials = std::atoi(v);
    else if (a == "--duration")
      duration = std::atof(v);
    else if (a == "--seed")
      seed = std::strtoull(v, nullptr, 10);
    else if (a == "--data")
      data = v;
    else
      return 2;
  }
  std::printf("%d trials per cell, %g s logs.\n\n", trials, duration);
  std::printf(
      "| pose noise | estimator | trials | X: mean d2/dof | X: inside 95 %% | tau: mean "
      "z^2 | tau: inside 95 %% |\n|---|---|---|---|---|---|---|\n");
  for (double T : {0.0, 0.2, 1.0}) cell(T, trials, duration, seed);
  real_halves(data);
  return 0;
}
