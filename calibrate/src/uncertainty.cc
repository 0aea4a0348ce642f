// The standard error of tau (pipeline.h): the sandwich variance of the final least-squares stage
// and the spread of block refits (Calibration::time_offset_std takes the larger).
#include <algorithm>
#include <cmath>
#include <limits>

#include "pipeline.h"

namespace axxb::calibrate::detail {

// Sandwich variance of tau at the solution p of the least-squares stage on the eye samples idx:
// with whitened residuals r_k and their Jacobians J_k (6x13) in the tangent space (X exp(dx),
// W exp(dw), tau + dt), H = sum J_k^T J_k, g_k = J_k^T r_k and G = sum g_k g_l^T over pairs k, l
// whose hand segments are the same or adjacent (they share a hand sample, so their residuals are
// correlated; 0 for a 30 Hz eye and a 100 Hz hand), the covariance is H^-1 G H^-1.
// Why not the model covariance s^2 H^-1 alone: the residuals are heteroscedastic in a way the
// weights do not capture (stamp jitter adds noise along the velocity, so most on the fast samples
// that also carry most of tau's information), and the hand noise enters the tau derivative of the
// interpolated pose; s^2 H^-1 under-reported tau's spread 3-80x with 2 ms jitter or outliers
// (bench/streams_accuracy). The sandwich needs no noise model. NaN when H is singular.
// This neighbour sandwich and block_tau_std below are the estimate for residuals independent
// beyond neighbouring samples (time_offset_std_iid); with correlated_covariance the Bartlett-
// kernel sandwich over eye-time lags (hac.cc) widens it, and this one stays a floor.
// Eye samples per chunk of sample_scores: fixed (never derived from the thread count), so that H
// is summed in the same order for any thread count.
constexpr std::size_t kScoreChunk = 1024;

SampleScores sample_scores(const HandModel& hand, const PoseStream& eye,
                           const std::vector<std::size_t>& idx, const NoiseModel& noise,
                           const std::vector<Vector6d>& vel, const Params& p, int threads) {
  const Se3d X = from_parameters(p.x), W = from_parameters(p.w);
  SampleScores s;
  const std::size_t n = idx.size();
  s.g.resize(n);
  s.t.resize(n);
  s.segment.resize(n);
  const std::size_t chunks = (n + kScoreChunk - 1) / kScoreChunk;
  std::vector<Eigen::Matrix<double, 13, 13>> H(chunks, Eigen::Matrix<double, 13, 13>::Zero());
  parallel_for(chunks, threads, [&](std::size_t c) {
    Eigen::Matrix<double, 6, 13> J;
    for (std::size_t i = c * kScoreChunk; i < std::min(n, (c + 1) * kScoreChunk); ++i) {
      const std::size_t k = idx[i];
      s.t[i] = eye.t[k];
      s.segment[i] = invariants::segment_index(*hand.stream, eye.t[k] + p.tau[0]);
      const Vector6d r =
          eye_residual(hand, eye.pose[k].inverse(), eye.t[k], noise, vel[i], X, W, p.tau[0], &J);
      H[c].noalias() += J.transpose() * J;
      s.g[i].noalias() = J.transpose() * r;
    }
  });
  for (const auto& h : H) s.H += h;
  return s;
}

double sandwich_tau_variance(const SampleScores& s) {
  const std::vector<Eigen::Matrix<double, 13, 1>>& g = s.g;
  const std::vector<std::size_t>& seg = s.segment;
  Eigen::Matrix<double, 13, 13> G = Eigen::Matrix<double, 13, 13>::Zero();
  for (std::size_t i = 0; i < g.size(); ++i) {
    G += g[i] * g[i].transpose();
    for (std::size_t j = i + 1; j < g.size() && seg[j] <= seg[i] + 1; ++j) {
      G += g[i] * g[j].transpose() + g[j] * g[i].transpose();
    }
  }
  const Eigen::FullPivLU<Eigen::Matrix<double, 13, 13>> lu(s.H);
  if (!lu.isInvertible()) return std::numeric_limits<double>::quiet_NaN();
  const Eigen::Matrix<double, 13, 13> Hi = lu.inverse();
  return (Hi * G * Hi)(12, 12);
}

// Blocks of block_tau_std: at most kMaxBlocks (more blocks give a steadier spread, but each must
// hold enough samples, kMinBlockSamples, for its own Gauss-Newton fit of tau to be near-linear);
// at least kMinBlocks for a spread; kBlockIterations Gauss-Newton steps (the fit starts at the
// joint optimum, so 2-3 suffice; the cap only bounds rough blocks), stopped below kBlockStepTol s.
constexpr std::size_t kMaxBlocks = 20;
constexpr std::size_t kMinBlockSamples = 30;
constexpr std::size_t kMinBlocks = 4;
constexpr int kBlockIterations = 10;
constexpr double kBlockStepTol = 1e-10;

// Block estimate of tau's standard error: the inlier samples idx (in time order) in K = min(20,
// n / 30) contiguous blocks; in each, tau_b by Gauss-Newton on tau alone (X, W fixed, started at
// p.tau, up to 10 steps) with information H_b = sum J_tau^2; then, with weights H_b,
//   var = K / (K - 1) sum H_b^2 (tau_b - tau_bar)^2 / (sum H_b)^2,
//   tau_bar = sum H_b tau_b / sum H_b
// (the cluster-robust variance of the information-weighted mean of the block fits).
// Why, besides the sandwich: the cost is piecewise in tau (the interpolated hand pose has a kink
// at every hand sample, and hand noise gives each segment its own slope); with eye stamp jitter of
// the order of the hand period, the samples sit across kinks and the score is rough on the scale
// of tau's own error, so a local variance (the sandwich) under-reports: 2 ms eye jitter, 1 mrad
// hand noise, 400 Hz hand (40 trials): RMS error 0.19 ms against a sandwich std of 0.038 ms;
// with the blocks' std 0.14 ms (still 1.4x low there: the estimator itself is far from the
// jitter's bound j / sqrt(n) = 0.08 ms in that regime). Refitting each block crosses those
// kinks. It leaves out X and W's share (the sandwich has it). NaN for fewer than 4 blocks.
double block_tau_std(const HandModel& hand, const PoseStream& eye,
                     const std::vector<std::size_t>& idx, const NoiseModel& noise,
                     const std::vector<Vector6d>& vel, const Params& p, int threads) {
  const std::size_t K = std::min(kMaxBlocks, idx.size() / kMinBlockSamples);
  if (K < kMinBlocks) return std::numeric_limits<double>::quiet_NaN();
  const Se3d X = from_parameters(p.x), W = from_parameters(p.w);
  // Each block's fit is its own (kept per block, collected in block order below).
  std::vector<double> fit_tau(K), fit_h(K);
  parallel_for(K, threads, [&](std::size_t b) {
    const std::size_t lo = b * idx.size() / K, hi = (b + 1) * idx.size() / K;
    double tau = p.tau[0], h = 0;
    for (int it = 0; it < kBlockIterations; ++it) {
      double g = 0;
      h = 0;
      for (std::size_t i = lo; i < hi; ++i) {
        const std::size_t k = idx[i];
        Eigen::Matrix<double, 6, 13> J;
        const Vector6d r = detail::eye_residual(hand, eye.pose[k].inverse(), eye.t[k], noise,
                                                vel[i], X, W, tau, &J);
        g += J.col(12).dot(r);
        h += J.col(12).squaredNorm();
      }
      if (!(h > 0)) break;
      const double step = -g / h;
      tau += step;
      if (std::abs(step) < kBlockStepTol) break;
    }
    fit_tau[b] = tau;
    fit_h[b] = h;
  });
  std::vector<double> tau_b, h_b;
  for (std::size_t b = 0; b < K; ++b) {
    if (fit_h[b] > 0 && std::isfinite(fit_tau[b])) {
      tau_b.push_back(fit_tau[b]);
      h_b.push_back(fit_h[b]);
    }
  }
  if (tau_b.size() < kMinBlocks) return std::numeric_limits<double>::quiet_NaN();
  double sh = 0, sht = 0;
  for (std::size_t b = 0; b < tau_b.size(); ++b) {
    sh += h_b[b];
    sht += h_b[b] * tau_b[b];
  }
  const double mean = sht / sh;
  double v = 0;
  for (std::size_t b = 0; b < tau_b.size(); ++b) {
    v += h_b[b] * h_b[b] * (tau_b[b] - mean) * (tau_b[b] - mean);
  }
  const double n = static_cast<double>(tau_b.size());
  return std::sqrt(n / (n - 1) * v / (sh * sh));
}

}  // namespace axxb::calibrate::detail
