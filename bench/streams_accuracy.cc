// streams_accuracy: the unsynchronized-streams pipeline (axxb::calibrate::calibrate, no
// correspondence given) against the maximum-likelihood oracle given the TRUE correspondence and
// offset (with its Cramer-Rao bound) and against OpenCV 4.6's cv::calibrateHandEye given the true
// correspondence, on logs simulated by axxb::sim; plus the time offset, large offsets,
// corruptions, clock drift and speed. Prints Markdown for docs/benchmarks.md, section
// "Unsynchronized streams".
//
// Usage: streams_accuracy [--quick] [--trials T] [--duration S] [--noise LIST] [--offset-trials T]
//                         [--drift-trials T] [--seed N]
//   --quick          5 trials per accuracy cell, 2 per offset, 3 drift trials (a fast look)
//   --trials T       trials per accuracy cell (default 20)
//   --duration S     length of both logs in the accuracy cells (default 20 s: 601 eye poses at
//                    30 Hz, the "600 poses" of the speed goal; OpenCV forms all n(n-1)/2 pairs)
//   --noise LIST     comma-separated pose noise levels s (s rad, s m; default 0.001,0.003)
//   --offset-trials  trials per time offset of the large-offset cell (default 5)
//   --drift-trials   trials per drift sign of the drift cell (default 10)
//   --seed N         first seed (default 1000); trial t of every cell uses seed N + t
//
// Simulated logs (axxb::sim::simulate, defaults unless stated): general motion from the
// docs/math.md 7 profile, hand P = T_base_hand at 100 Hz, eye Q = T_world_eye = W P X at 30 Hz on
// its own clock, tau = 0.1234 s (eye stamp s was taken at hand time s + tau), X and W drawn at
// random per trial, pose noise exp(eta) on the right of BOTH streams' poses, eta ~ N(0, diag(s^2
// I3, s^2 I3)) (rad, m). s = 0.001 is the "1 mrad / 1 mm" setup of the goals.
//
// (a) calibrate(hand, eye) with default options: it is told nothing (offset, correspondence,
//     noise levels); wall time around the call (alignment, Batch, Park-Martin, three Ceres
//     stages and ceres::Covariance).
// (b) The ML oracle: for every eye sample k that is not an outlier and whose TRUE capture time
//     c_k (hand clock, from the simulator) lies inside the hand log and off its gaps, P_k =
//     P(c_k) by the same piecewise-geodesic interpolation of the hand log the pipeline uses.
//     Model Q_k = W P_k X exp(eta_k), eta_k ~ N(0, S_k), with
//       S_k = S_eye + ((1 - u_k)^2 + u_k^2) Ad(X^-1) S_hand Ad(X^-1)^T,
//     u_k the interpolation fraction: the interpolated hand pose carries the hand noise of its
//     two samples, (1 - u) e_i + u e_{i+1} to first order, moved into the eye frame by
//     Ad(X^-1). Eye samples 1/30 s apart never share a 100 Hz hand sample, so the eta_k are
//     independent and the likelihood is the product. The oracle minimizes
//     sum_k |L_k^T log^v((W P_k X)^-1 Q_k)|^2 (S_k^-1 = L_k L_k^T) over X and W with Ceres
//     (X = X_0 exp(dx), W = W_0 exp(dw), autodiff, dense QR), started at the truth: an oracle.
//     Its Cramer-Rao bound: r_k = eta_k - dx - Ad((P_k X)^-1) dw to first order, Fisher
//     information F = sum_k J_k^T S_k^-1 J_k, J_k = -[I6, Ad((P_k X)^-1)] (12x12), the bound
//     on cov(dx) is the inverse of the Schur complement F_XX - F_XW F_WW^-1 F_WX; reported as
//     sqrt(mean_trials tr C_omega) (rad) and sqrt(mean_trials tr C_v / |t_X|^2) (relative). It
//     bounds unbiased estimators that take the interpolated hand poses as the regressors (a
//     smoother of the hand log could do better in principle; none of the compared methods does).
// (c) OpenCV calibrateHandEye, each of its five methods, on the oracle's (P_k, Q_k) (the true
//     correspondence): gripper2base = P_k, target2cam = Q_k^-1 (bench_util.h). OpenCV forms all
//     n(n-1)/2 pairs internally. "OpenCV best" = the single method with the lowest RMS over the
//     trials, for rotation and for translation separately (not a per-trial pick).
//     cv::setNumThreads(1): single-threaded like axxb.
//
// Errors: rotation |log(R_true^T R_est)| (rad), translation |t_true - t_est| / |t_true|;
// RMS over trials. Time offset error: tau_est - tau_true (ms).
//
// Other cells (all at s = 0.001 unless stated):
//  * noise-free check: one trial at s = 0, every method (conventions and exactness; the hand
//    interpolation between 100 Hz samples still errs by ~|acceleration| dt^2 / 8);
//  * corrupted: the same trials (seeds) as the first clean cell with, on both streams, (1) 2%
//    outlier poses and one random 5 s gap, (2) 2 ms stamp jitter, (3) both (the oracle skips
//    outliers and gaps and uses the true capture times, so it sees no jitter);
//  * large offsets: tau in {-30, -12.3456, 12.3456, 30} s, eye log 20 s, hand log covering hand
//    time [-32, 52] s, so every offset is inside the whole-overlap search;
//  * drift: +-200 ppm, both logs 120 s, estimate_time_offset with estimate_drift (the code path
//    of `axxb align --drift`, default options).
#include <ceres/ceres.h>

#include <Eigen/Dense>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <vector>

#include "axxb/calibrate/calibrate.h"
#include "axxb/invariants/stream.h"
#include "axxb/invariants/time_alignment.h"
#include "axxb/lie/metrics.h"
#include "axxb/lie/se3.h"
#include "axxb/sim/simulate.h"
#include "bench_util.h"

namespace {

using axxb::Matrix6d;
using axxb::Vector6d;
using axxb::bench::median;
using axxb::bench::rms;
using axxb::invariants::PoseStream;
using axxb::lie::Se3;
using axxb::lie::Se3d;
using Clock = std::chrono::steady_clock;

double seconds_since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

struct Config {
  int trials = 20;
  double duration = 20;
  std::vector<double> noise = {0.001, 0.003};
  int offset_trials = 5;
  int drift_trials = 10;
  std::uint64_t seed = 1000;
};

PoseStream to_stream(const axxb::sim::StreamSamples& s) {
  PoseStream p;
  p.t = s.stamps;
  p.pose = s.poses;
  return p;
}

axxb::sim::SimulationOptions base_options(double s, double duration, std::uint64_t seed) {
  axxb::sim::SimulationOptions o;
  o.seed = seed;
  o.hand = axxb::sim::StreamOptions::at_rate(100);
  o.eye = axxb::sim::StreamOptions::at_rate(30);
  for (axxb::sim::StreamOptions* st : {&o.hand, &o.eye}) {
    st->duration = duration;
    st->rotation_noise = s;
    st->translation_noise = s;
  }
  return o;
}

axxb::sim::SimulationResult simulate_or_die(const axxb::sim::SimulationOptions& o) {
  auto r = axxb::sim::simulate(o);
  if (!r.ok()) {
    std::fprintf(stderr, "simulate failed: %s\n", r.error().message.c_str());
    std::exit(1);
  }
  return std::move(r).value();
}

struct Errors {
  double rot = NAN, tra = NAN;
};
Errors errors(const Se3d& truth, const Se3d& est) {
  if (!est.translation().allFinite()) return {};
  return {axxb::lie::rotation_error(truth.so3(), est.so3()),
          axxb::lie::translation_error(truth.translation(), est.translation())};
}

// ---------------------------------------------------------------- (b) the ML oracle
struct OracleData {
  std::vector<Se3d> P, Q;
  std::vector<Matrix6d> info;  // S_k^-1
};

OracleData oracle_data(const axxb::sim::SimulationResult& s, const PoseStream& hand) {
  const auto& ho = s.options.hand;
  const auto& eo = s.options.eye;
  Vector6d se, sh;
  se << Eigen::Vector3d::Constant(eo.rotation_noise * eo.rotation_noise),
      Eigen::Vector3d::Constant(eo.translation_noise * eo.translation_noise);
  sh << Eigen::Vector3d::Constant(ho.rotation_noise * ho.rotation_noise),
      Eigen::Vector3d::Constant(ho.translation_noise * ho.translation_noise);
  const Matrix6d Ad = axxb::lie::adjoint(s.X.inverse());
  const Matrix6d Sh = Ad * sh.asDiagonal() * Ad.transpose();
  const double gap = 3 * axxb::invariants::median_period(hand);
  std::vector<char> hand_outlier(hand.size(), 0), eye_outlier(s.eye.stamps.size(), 0);
  for (std::size_t i : s.hand.outlier_indices) hand_outlier[i] = 1;
  for (std::size_t i : s.eye.outlier_indices) eye_outlier[i] = 1;
  OracleData d;
  for (std::size_t k = 0; k < s.eye.stamps.size(); ++k) {
    const double c = s.eye.capture_times[k];
    if (eye_outlier[k] || !axxb::invariants::contains(hand, c)) continue;
    const std::size_t i = axxb::invariants::segment_index(hand, c);
    const double dt = hand.t[i + 1] - hand.t[i];
    if (dt > gap || hand_outlier[i] || hand_outlier[i + 1]) continue;
    const double u = (c - hand.t[i]) / dt;
    const Matrix6d S = Matrix6d(se.asDiagonal()) + ((1 - u) * (1 - u) + u * u) * Sh;
    d.P.push_back(axxb::invariants::interpolate(hand, c));
    d.Q.push_back(s.eye.poses[k]);
    // Noise-free cell: unit weights (any weights give the exact answer there).
    d.info.push_back(S.norm() > 0 ? Matrix6d(S.inverse()) : Matrix6d(Matrix6d::Identity()));
  }
  return d;
}

struct OracleCost {
  Se3d P, Q, X0, W0;
  Matrix6d M;  // L^T with S^-1 = L L^T: |M r|^2 = r^T S^-1 r

  template <typename T>
  bool operator()(const T* dx, const T* dw, T* out) const {
    using V6 = Eigen::Matrix<T, 6, 1>;
    const Se3<T> X = X0.cast<T>() * Se3<T>::exp(Eigen::Map<const V6>(dx));
    const Se3<T> W = W0.cast<T>() * Se3<T>::exp(Eigen::Map<const V6>(dw));
    const Se3<T> E = (W * P.cast<T>() * X).inverse() * Q.cast<T>();
    Eigen::Map<V6> r(out);
    r = M.cast<T>() * E.log();
    return true;
  }
};

// The oracle's estimate of X, started at the truth (X0, W0).
Se3d oracle_solve(const OracleData& d, const Se3d& X0, const Se3d& W0) {
  double dx[6] = {0, 0, 0, 0, 0, 0}, dw[6] = {0, 0, 0, 0, 0, 0};
  ceres::Problem problem;
  for (std::size_t k = 0; k < d.P.size(); ++k) {
    const Eigen::LLT<Matrix6d> llt(d.info[k]);
    auto* f = new OracleCost{d.P[k], d.Q[k], X0, W0, llt.matrixL().transpose()};
    problem.AddResidualBlock(new ceres::AutoDiffCostFunction<OracleCost, 6, 6, 6>(f), nullptr, dx,
                             dw);
  }
  ceres::Solver::Options so;
  so.linear_solver_type = ceres::DENSE_QR;
  so.max_num_iterations = 50;
  so.num_threads = 1;
  so.function_tolerance = 1e-14;
  so.gradient_tolerance = 1e-16;
  so.parameter_tolerance = 1e-12;
  so.logging_type = ceres::SILENT;
  ceres::Solver::Summary summary;
  ceres::Solve(so, &problem, &summary);
  if (!summary.IsSolutionUsable()) return Se3d(axxb::lie::So3d(), Eigen::Vector3d::Constant(NAN));
  return X0 * Se3d::exp(Eigen::Map<const Vector6d>(dx));
}

// (tr C_omega, tr C_v) of the Cramer-Rao bound on cov(dx) (file comment), at the truth.
std::pair<double, double> crb_traces(const OracleData& d, const Se3d& X) {
  Matrix6d Fxx = Matrix6d::Zero(), Fxw = Matrix6d::Zero(), Fww = Matrix6d::Zero();
  for (std::size_t k = 0; k < d.P.size(); ++k) {
    const Matrix6d Ad = axxb::lie::adjoint((d.P[k] * X).inverse());
    Fxx += d.info[k];
    Fxw += d.info[k] * Ad;
    Fww += Ad.transpose() * d.info[k] * Ad;
  }
  const Matrix6d C = (Fxx - Fxw * Fww.ldlt().solve(Fxw.transpose())).inverse();
  return {C.topLeftCorner<3, 3>().trace(), C.bottomRightCorner<3, 3>().trace()};
}

// ---------------------------------------------------------------- (c) OpenCV
struct CvMethod {
  const char* name;
  cv::HandEyeCalibrationMethod method;
};
const CvMethod kCvMethods[] = {{"TSAI", cv::CALIB_HAND_EYE_TSAI},
                               {"PARK", cv::CALIB_HAND_EYE_PARK},
                               {"HORAUD", cv::CALIB_HAND_EYE_HORAUD},
                               {"ANDREFF", cv::CALIB_HAND_EYE_ANDREFF},
                               {"DANIILIDIS", cv::CALIB_HAND_EYE_DANIILIDIS}};
constexpr int kNumCv = 5;

// ---------------------------------------------------------------- accuracy cell
struct Series {
  std::vector<double> rot, tra, sec;
  int failed = 0;
  void add(const Errors& e, double seconds = NAN) {
    if (!std::isfinite(e.rot) || !std::isfinite(e.tra)) {
      ++failed;
      return;
    }
    rot.push_back(e.rot);
    tra.push_back(e.tra);
    if (std::isfinite(seconds)) sec.push_back(seconds);
  }
};

struct Cell {
  std::string name;
  double s = 0;
  int trials = 0;
  bool with_opencv = true;
  Series calib, oracle, cv[kNumCv];
  std::vector<double> tau_err;      // calibrate's tau - true (s)
  std::vector<double> tau0_err;     // alignment's tau0 - true (s)
  std::vector<double> tau_std;      // calibrate's time_offset_std (s)
  std::vector<double> tau0_std;     // alignment's offset_sigma (s)
  std::vector<double> cov_rot;      // tr of calibrate's rotation covariance (rad^2)
  std::vector<double> eye_poses;    // eye poses given to OpenCV
  double crb_rot = 0, crb_tra = 0;  // sums of traces (then RMS)
  std::vector<std::string> errors;  // calibrate's refusals
};

void run_trial(Cell* c, const axxb::sim::SimulationOptions& o) {
  const axxb::sim::SimulationResult s = simulate_or_die(o);
  const PoseStream hand = to_stream(s.hand), eye = to_stream(s.eye);
  const double tau = s.options.time_offset;

  const auto t0 = Clock::now();
  const auto r = axxb::calibrate::calibrate(hand, eye);
  const double t_cal = seconds_since(t0);
  if (r.ok()) {
    c->calib.add(errors(s.X, r->X), t_cal);
    c->tau_err.push_back(r->time_offset - tau);
    c->tau0_err.push_back(r->diagnostics.alignment.offset - tau);
    c->tau_std.push_back(r->time_offset_std);
    c->tau0_std.push_back(r->diagnostics.alignment.offset_sigma);
    if (r->covariance) c->cov_rot.push_back(r->covariance->topLeftCorner<3, 3>().trace());
  } else {
    c->calib.add(Errors{});
    c->errors.push_back(r.error().message);
  }

  const OracleData d = oracle_data(s, hand);
  c->oracle.add(errors(s.X, oracle_solve(d, s.X, s.W)));
  if (c->s > 0) {
    const auto [cr, ct] = crb_traces(d, s.X);
    c->crb_rot += cr;
    c->crb_tra += ct / s.X.translation().squaredNorm();
  }

  if (!c->with_opencv) return;
  c->eye_poses.push_back(static_cast<double>(d.P.size()));
  const axxb::bench::CvPoses cvp = axxb::bench::to_cv_poses(d.P, d.Q);
  for (int m = 0; m < kNumCv; ++m) {
    const auto t1 = Clock::now();
    const Se3d X = axxb::bench::cv_solve(cvp, kCvMethods[m].method);
    const double t = seconds_since(t1);
    c->cv[m].add(errors(s.X, X), t);
  }
}

// Corruptions applied to both streams of a cell.
enum Corruption { kClean = 0, kOutliersGaps = 1, kJitter = 2 };

Cell run_cell(const std::string& name, double s, const Config& cfg, int corrupt, bool with_opencv,
              int trials) {
  Cell c;
  c.name = name;
  c.s = s;
  c.trials = trials;
  c.with_opencv = with_opencv;
  for (int t = 0; t < trials; ++t) {
    axxb::sim::SimulationOptions o =
        base_options(s, cfg.duration, cfg.seed + static_cast<std::uint64_t>(t));
    for (axxb::sim::StreamOptions* st : {&o.hand, &o.eye}) {
      if (corrupt & kOutliersGaps) {
        st->outlier_fraction = 0.02;
        st->random_gaps = 1;
        st->random_gap_length = 5.0;
      }
      if (corrupt & kJitter) st->jitter_std = 0.002;
    }
    run_trial(&c, o);
    std::fprintf(stderr, "\r%s: trial %d/%d", name.c_str(), t + 1, trials);
  }
  std::fprintf(stderr, "\n");
  return c;
}

// Index of the OpenCV method with the lowest RMS over the trials (rotation or translation).
int best_cv(const Cell& c, bool rotation) {
  int best = 0;
  for (int m = 1; m < kNumCv; ++m) {
    const double a = rotation ? rms(c.cv[m].rot) : rms(c.cv[m].tra);
    const double b = rotation ? rms(c.cv[best].rot) : rms(c.cv[best].tra);
    if (a < b) best = m;
  }
  return best;
}

void print_cell(const Cell& c) {
  const double crb_r = std::sqrt(c.crb_rot / c.trials), crb_t = std::sqrt(c.crb_tra / c.trials);
  const bool noisy = c.s > 0;
  std::printf("#### %s: noise %.3g rad / %.3g mm, %d trials\n\n", c.name.c_str(), c.s, 1000 * c.s,
              c.trials);
  if (c.with_opencv) {
    std::printf("Eye poses with a true correspondence (OpenCV's input): median %.0f.\n",
                median(c.eye_poses));
  }
  if (noisy) {
    std::printf("Cramer-Rao bound on the RMS: rotation %.3e rad, translation %.3e (relative).\n\n",
                crb_r, crb_t);
  } else {
    std::printf("Noise-free: the CRB is 0 (ratios not shown).\n\n");
  }
  std::printf(
      "| method | rot RMS (rad) | rot median | tran RMS (rel.) | tran median | rot RMS / CRB | "
      "tran RMS / CRB | median time (ms) | failed |\n|---|---|---|---|---|---|---|---|---|\n");
  auto row = [&](const std::string& name, const Series& s) {
    char tm[32] = "-";
    if (!s.sec.empty()) std::snprintf(tm, sizeof tm, "%.4g", 1e3 * median(s.sec));
    std::printf("| %s | %.3e | %.3e | %.3e | %.3e | %.3f | %.3f | %s | %d |\n", name.c_str(),
                rms(s.rot), median(s.rot), rms(s.tra), median(s.tra), rms(s.rot) / crb_r,
                rms(s.tra) / crb_t, tm, s.failed);
  };
  row("(a) axxb calibrate (no correspondence)", c.calib);
  row("(b) ML oracle (true correspondence and offset)", c.oracle);
  if (c.with_opencv) {
    for (int m = 0; m < kNumCv; ++m) {
      row(std::string("(c) OpenCV ") + kCvMethods[m].name + " (true correspondence)", c.cv[m]);
    }
  }
  std::printf("\n");
  if (!noisy) {
    std::printf("Time offset: calibrate RMS error %.3g ms.\n\n", 1e3 * rms(c.tau_err));
    return;
  }
  // The alignment's offset_sigma is NaN when fewer than 3 segments gave an estimate (gaps):
  // its RMS and ratio are over the trials where it is defined.
  std::vector<double> tau0_err_def, tau0_std_def;
  for (std::size_t i = 0; i < c.tau0_std.size() && i < c.tau0_err.size(); ++i) {
    if (std::isfinite(c.tau0_std[i])) {
      tau0_err_def.push_back(c.tau0_err[i]);
      tau0_std_def.push_back(c.tau0_std[i]);
    }
  }
  std::printf(
      "Time offset: calibrate RMS error %.4f ms (max |err| %.4f ms), reported std RMS %.4f ms, "
      "ratio observed / reported %.2f; alignment stage (ZNCC) RMS error %.4f ms, its "
      "offset_sigma RMS %.4f ms, ratio %.2f (offset_sigma defined in %zu of %zu trials).\n",
      1e3 * rms(c.tau_err),
      c.tau_err.empty() ? NAN
                        : 1e3 * std::abs(*std::max_element(
                                    c.tau_err.begin(), c.tau_err.end(),
                                    [](double a, double b) { return std::abs(a) < std::abs(b); })),
      1e3 * rms(c.tau_std), rms(c.tau_err) / rms(c.tau_std), 1e3 * rms(c.tau0_err),
      1e3 * rms(tau0_std_def), rms(tau0_err_def) / rms(tau0_std_def), tau0_std_def.size(),
      c.tau0_std.size());
  std::printf(
      "Covariance of X: rotation RMS error / sqrt(mean tr C_rot) reported by calibrate = %.2f.\n",
      rms(c.calib.rot) / std::sqrt([&] {
        double s = 0;
        for (double x : c.cov_rot) s += x;
        return c.cov_rot.empty() ? NAN : s / static_cast<double>(c.cov_rot.size());
      }()));
  for (const std::string& e : c.errors) std::printf("calibrate refused: %s\n", e.c_str());
  std::printf("\n");
}

// ---------------------------------------------------------------- large offsets
struct OffsetRow {
  double tau = 0;
  std::vector<double> err, rot;
  int failed = 0;
};

OffsetRow run_offset(double tau, const Config& cfg, int trials) {
  OffsetRow row;
  row.tau = tau;
  for (int t = 0; t < trials; ++t) {
    axxb::sim::SimulationOptions o = base_options(0.001, 20, cfg.seed + 500 + t);
    o.time_offset = tau;
    o.hand.start = -32;
    o.hand.duration = 84;
    const axxb::sim::SimulationResult s = simulate_or_die(o);
    const auto r = axxb::calibrate::calibrate(to_stream(s.hand), to_stream(s.eye));
    if (!r.ok()) {
      ++row.failed;
      std::printf("offset %.4f s trial %d refused: %s\n", tau, t, r.error().message.c_str());
      continue;
    }
    row.err.push_back(r->time_offset - tau);
    row.rot.push_back(errors(s.X, r->X).rot);
  }
  return row;
}

// ---------------------------------------------------------------- drift
struct DriftRow {
  double ppm = 0;
  std::vector<double> err_ppm, std_ppm, off_err;
  int failed = 0;
};

DriftRow run_drift(double ppm, const Config& cfg, int trials) {
  DriftRow row;
  row.ppm = ppm;
  for (int t = 0; t < trials; ++t) {
    axxb::sim::SimulationOptions o = base_options(0.001, 120, cfg.seed + 700 + t);
    o.drift_ppm = ppm;
    const axxb::sim::SimulationResult s = simulate_or_die(o);
    axxb::invariants::TimeAlignmentOptions ao;
    ao.estimate_drift = true;
    const auto a = axxb::invariants::estimate_time_offset(to_stream(s.hand), to_stream(s.eye), ao);
    if (!a.ok()) {
      ++row.failed;
      std::printf("drift %.0f ppm trial %d refused: %s\n", ppm, t, a.error().message.c_str());
      continue;
    }
    row.err_ppm.push_back(1e6 * a->drift - ppm);
    row.std_ppm.push_back(1e6 * a->drift_sigma);
    // Both models refer to s0 = the first eye stamp.
    row.off_err.push_back(a->offset - s.options.time_offset);
  }
  return row;
}

double max_abs(const std::vector<double>& v) {
  double m = 0;
  for (double x : v) m = std::max(m, std::abs(x));
  return v.empty() ? NAN : m;
}

std::vector<double> parse_list(const char* s) {
  std::vector<double> v;
  for (const char* p = s; *p;) {
    char* end = nullptr;
    v.push_back(std::strtod(p, &end));
    if (end == p) break;
    p = *end == ',' ? end + 1 : end;
  }
  return v;
}

const char* yes(bool b) { return b ? "**met**" : "**not met**"; }

}  // namespace

int main(int argc, char** argv) {
  Config cfg;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto next = [&]() -> const char* {
      if (i + 1 >= argc) {
        std::fprintf(stderr, "%s needs a value\n", a.c_str());
        std::exit(2);
      }
      return argv[++i];
    };
    if (a == "--quick") {
      cfg.trials = 5;
      cfg.offset_trials = 2;
      cfg.drift_trials = 3;
    } else if (a == "--trials") {
      cfg.trials = std::atoi(next());
    } else if (a == "--duration") {
      cfg.duration = std::atof(next());
    } else if (a == "--noise") {
      cfg.noise = parse_list(next());
    } else if (a == "--offset-trials") {
      cfg.offset_trials = std::atoi(next());
    } else if (a == "--drift-trials") {
      cfg.drift_trials = std::atoi(next());
    } else if (a == "--seed") {
      cfg.seed = std::strtoull(next(), nullptr, 10);
    } else {
      std::fprintf(stderr,
                   "usage: streams_accuracy [--quick] [--trials T] [--duration S] [--noise LIST] "
                   "[--offset-trials T] [--drift-trials T] [--seed N]\n");
      return 2;
    }
  }
  if (cfg.trials < 1 || cfg.noise.empty() || !(cfg.duration > 5)) {
    std::fprintf(stderr, "need trials >= 1, a noise level and duration > 5 s\n");
    return 2;
  }
  cv::setNumThreads(1);
  const auto t_start = Clock::now();

  std::printf("### Program output: streams_accuracy (OpenCV %s)\n\n", CV_VERSION);
  std::printf(
      "Hand 100 Hz, eye 30 Hz, tau = 0.1234 s, logs of %.0f s, pose noise on both streams, %d "
      "trials per cell, seeds %llu...\n\n",
      cfg.duration, cfg.trials, static_cast<unsigned long long>(cfg.seed));

  // Convention and exactness check: one noise-free trial, every method.
  print_cell(run_cell("Noise-free check", 0.0, cfg, kClean, true, 1));
  std::fflush(stdout);
  std::vector<Cell> cells;
  for (double s : cfg.noise) {
    char name[64];
    std::snprintf(name, sizeof name, "Clean, s = %g", s);
    cells.push_back(run_cell(name, s, cfg, kClean, true, cfg.trials));
    print_cell(cells.back());
    std::fflush(stdout);
  }
  const Cell& clean = cells.front();
  // The same trials (seeds) with corruptions; OpenCV is not run on them.
  const Cell outl = run_cell("2% outliers and one 5 s gap per stream", clean.s, cfg, kOutliersGaps,
                             false, cfg.trials);
  print_cell(outl);
  const Cell jit =
      run_cell("2 ms stamp jitter on both streams", clean.s, cfg, kJitter, false, cfg.trials);
  print_cell(jit);
  const Cell corrupted = run_cell("2% outliers, one 5 s gap and 2 ms jitter per stream", clean.s,
                                  cfg, kOutliersGaps | kJitter, false, cfg.trials);
  print_cell(corrupted);

  std::printf("#### Large offsets (eye log 20 s, hand log [-32, 52] s, s = 0.001)\n\n");
  std::printf(
      "| tau (s) | trials | tau RMS error (ms) | max abs error (ms) | rot RMS (rad) | refused "
      "|\n|---|---|---|---|---|---|\n");
  std::vector<OffsetRow> offsets;
  for (double tau : {-30.0, -12.3456, 12.3456, 30.0}) {
    offsets.push_back(run_offset(tau, cfg, cfg.offset_trials));
    const OffsetRow& r = offsets.back();
    std::printf("| %+.4f | %d | %.4f | %.4f | %.3e | %d |\n", tau, cfg.offset_trials,
                1e3 * rms(r.err), 1e3 * max_abs(r.err), rms(r.rot), r.failed);
    std::fflush(stdout);
  }
  std::printf("\n");

  std::printf("#### Clock drift (both logs 120 s, s = 0.001, estimate_time_offset with drift)\n\n");
  std::printf(
      "| drift (ppm) | trials | drift RMS error (ppm) | max abs error (ppm) | reported drift std "
      "RMS (ppm) | offset RMS error (ms) | refused |\n|---|---|---|---|---|---|---|\n");
  std::vector<DriftRow> drifts;
  for (double ppm : {200.0, -200.0}) {
    drifts.push_back(run_drift(ppm, cfg, cfg.drift_trials));
    const DriftRow& r = drifts.back();
    std::printf("| %+.0f | %d | %.3f | %.3f | %.3f | %.4f | %d |\n", ppm, cfg.drift_trials,
                rms(r.err_ppm), max_abs(r.err_ppm), rms(r.std_ppm), 1e3 * rms(r.off_err), r.failed);
    std::fflush(stdout);
  }
  std::printf("\n");

  // ---------------------------------------------------------------- goals
  std::printf("#### Goals\n\n");
  for (const Cell& c : cells) {
    const double rr = rms(c.calib.rot) / rms(c.oracle.rot);
    const double rt = rms(c.calib.tra) / rms(c.oracle.tra);
    const int br = best_cv(c, true), bt = best_cv(c, false);
    std::printf(
        "* s = %g: (a)/(b) RMS rotation %.3f, translation %.3f: within 1.1x %s. OpenCV best "
        "rotation %s %.3e rad vs (a) %.3e; best translation %s %.3e vs (a) %.3e: (a) below "
        "OpenCV best %s. calibrate refused %d.\n",
        c.s, rr, rt, yes(rr <= 1.1 && rt <= 1.1 && c.calib.failed == 0), kCvMethods[br].name,
        rms(c.cv[br].rot), rms(c.calib.rot), kCvMethods[bt].name, rms(c.cv[bt].tra),
        rms(c.calib.tra),
        yes(rms(c.calib.rot) < rms(c.cv[br].rot) && rms(c.calib.tra) < rms(c.cv[bt].tra)),
        c.calib.failed);
  }
  std::printf("* Time offset at s = %g: RMS error %.4f ms: <= 0.1 ms %s.\n", clean.s,
              1e3 * rms(clean.tau_err), yes(rms(clean.tau_err) <= 1e-4));
  bool offsets_ok = true;
  for (const OffsetRow& r : offsets)
    offsets_ok = offsets_ok && r.failed == 0 && max_abs(r.err) < 1e-3;
  std::printf("* Offsets from -30 s to +30 s (every trial within 1 ms): %s.\n", yes(offsets_ok));
  for (const Cell* k : {&outl, &jit, &corrupted}) {
    std::printf(
        "* %s: calibrate RMS / clean cell's: rotation %.2f, translation %.2f, time offset %.4f / "
        "%.4f ms; calibrate / oracle on the same logs (the oracle skips outliers and gaps and "
        "uses the true capture times): rotation %.2f, translation %.2f; refused %d.\n",
        k->name.c_str(), rms(k->calib.rot) / rms(clean.calib.rot),
        rms(k->calib.tra) / rms(clean.calib.tra), 1e3 * rms(k->tau_err), 1e3 * rms(clean.tau_err),
        rms(k->calib.rot) / rms(k->oracle.rot), rms(k->calib.tra) / rms(k->oracle.tra),
        k->calib.failed);
  }
  double drift_max = 0;
  int drift_failed = 0;
  for (const DriftRow& r : drifts) {
    drift_max = std::max(drift_max, max_abs(r.err_ppm));
    drift_failed += r.failed;
  }
  std::printf("* Drift +-200 ppm over 120 s: max abs error %.3f ppm: within 10 ppm %s.\n",
              drift_max, yes(drift_failed == 0 && drift_max <= 10));
  {
    const double tc = median(clean.calib.sec);
    double fastest = INFINITY;
    int fm = 0;
    for (int m = 0; m < kNumCv; ++m) {
      if (median(clean.cv[m].sec) < fastest) {
        fastest = median(clean.cv[m].sec);
        fm = m;
      }
    }
    const int br = best_cv(clean, true);
    std::printf(
        "* Speed on %.0f poses (s = %g cell, medians over trials): calibrate %.1f ms, fastest "
        "OpenCV method %s %.1f ms (ratio 1/%.1f), OpenCV best-rotation method %s %.1f ms (ratio "
        "1/%.1f): at most 1/10 %s.\n",
        median(clean.eye_poses), clean.s, 1e3 * tc, kCvMethods[fm].name, 1e3 * fastest,
        fastest / tc, kCvMethods[br].name, 1e3 * median(clean.cv[br].sec),
        median(clean.cv[br].sec) / tc, yes(fastest / tc >= 10));
  }
  std::printf("\nTotal run time %.0f s.\n", seconds_since(t_start));
  return 0;
}
