// The covariance of (X, W, tau) that holds under residuals correlated in time (pipeline.h): a
// Newey-West (Bartlett-kernel HAC) sandwich on the per-sample scores of the final least-squares
// stage, with the bandwidth from the residuals' own autocorrelation (docs/uncertainty.md).
#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <Eigen/LU>
#include <algorithm>
#include <cmath>
#include <utility>

#include "pipeline.h"

namespace axxb::calibrate::detail {

namespace {

using Matrix13d = Eigen::Matrix<double, 13, 13>;
using Vector13d = Eigen::Matrix<double, 13, 1>;

// The bandwidth rule (hac_covariance below): Sokal's automatic window for the integrated
// autocorrelation time tau_int(M) = 1 + 2 sum_{l=1..M} rho(l): the smallest M >= kSokalWindow
// tau_int(M). For an exponential autocorrelation of time constant T (tau_int = 2 T / period)
// the window is then 2 kSokalWindow T, and the Bartlett kernel over a window B keeps the share
// 1 - (T / B)(1 - e^(-B / T)) of the long-run variance: 94 % at kSokalWindow = 8. Chosen by
// measurement (bench/uncertainty_coverage, docs/uncertainty.md): 5 (90 % in theory) gave a mean
// d2 / dof of 2.7 at T = 1 s on 60 s logs, because the estimated tau_int is biased low (the
// scores sum to zero, which pulls the long-lag autocorrelation down); 8 gave 2.0, and halved
// the robot-arm split-half d2. A larger window costs variance (fewer equivalent dof). (The lag
// where the residual autocorrelation falls below 1/e was tried first: on data/robot_arm_real it
// is one eye period, because a white part dominates the lag-1 drop while a slow part, ~15 % of
// the variance correlated over ~7 s, carries most of the long-run variance.)
constexpr double kSokalWindow = 8.0;
// At least 3 sample periods: pairs of eye samples on the same or adjacent hand segments share a
// hand pose and are correlated even when the pose noise is i.i.d.
constexpr double kMinBandwidthPeriods = 3.0;
// At most a quarter of the span: beyond it the estimate rests on fewer than ~4 independent
// stretches and the fixed-b correction (1 - b + b^2/3) is large.
constexpr double kMaxBandwidthFraction = 0.25;
// Equivalent degrees of freedom of the Bartlett (Newey-West) estimate of the long-run variance:
// 1.5 N / M, N / M = span / B (nu = 2 / (b int k^2), int k^2 = 2/3 for the triangle, b = B /
// span; Sun 2013, Lazarus, Lewis, Stock and Watson 2018). Priestley's 3 N / M (1981, 6.2.3),
// used before, holds at frequencies away from zero: at zero the periodogram of a real series
// has twice the relative variance. Measured (bench/uncertainty_coverage, 200 trials, 60 s
// logs): mean d2 / dof at AR(1) 1 s fell from 2.19 to 1.19 (63 % -> 84 % inside the 95 %
// ellipsoid), the robot-arm split-half d2 from 49 to 17 (docs/uncertainty.md).
constexpr double kBartlettDofPerWindow = 1.5;

// Sokal's window (above) on the pooled autocorrelation of the scores z (in time order; pooled:
// sum_k z_k . z_{k+l} / sum_k |z_k|^2, the scores whitened by H so that every direction of the
// parameters counts alike). Returns (M, tau_int(M)) in sample lags; M = max_lag when the
// criterion is never met.
std::pair<double, double> sokal_window(const std::vector<Vector13d>& z, std::size_t max_lag) {
  double c0 = 0;
  for (const Vector13d& x : z) c0 += x.squaredNorm();
  if (!(c0 > 0)) return {0, 1};
  double tau_int = 1;
  for (std::size_t l = 1; l <= max_lag && l < z.size(); ++l) {
    double c = 0;
    for (std::size_t i = 0; i + l < z.size(); ++i) c += z[i].dot(z[i + l]);
    tau_int += 2 * c / c0;
    if (static_cast<double>(l) >= kSokalWindow * tau_int) return {static_cast<double>(l), tau_int};
  }
  return {static_cast<double>(max_lag), tau_int};
}

// Bartlett-weighted sum of score outer products: G = sum_{i,j} w(t_i - t_j) g_i g_j^T with
// w(d) = max(0, 1 - |d| / B). The triangle's Fourier transform is non-negative, so G is
// positive semi-definite for any (irregular) stamps.
Matrix13d bartlett_scores(const std::vector<Vector13d>& g, const std::vector<double>& t, double B) {
  Matrix13d G = Matrix13d::Zero();
  for (std::size_t i = 0; i < g.size(); ++i) {
    Vector13d acc = g[i];
    for (std::size_t j = i + 1; j < g.size() && t[j] - t[i] < B; ++j) {
      acc += 2 * (1 - (t[j] - t[i]) / B) * g[j];
    }
    // Symmetrized below: G += g_i acc^T counts each pair (i, j) twice through the factor 2.
    G += g[i] * acc.transpose();
  }
  return 0.5 * (G + G.transpose());
}

}  // namespace

HacCovariance hac_covariance(const SampleScores& s, double hand_period, bool with_tau,
                             double bandwidth) {
  HacCovariance out;
  const std::size_t n = s.g.size();
  if (n < 2) return out;
  // Without tau its score and its row and column of H are 0 (its Jacobian column dropped).
  Matrix13d H = s.H;
  std::vector<Vector13d> g(s.g);
  if (!with_tau) {
    H.row(12).setZero();
    H.col(12).setZero();
    for (Vector13d& x : g) x(12) = 0;
  }
  const std::vector<double>& t = s.t;
  const double span = t.back() - t.front();
  const double period = span / static_cast<double>(n - 1);  // inlier spacing, gaps included
  const double floor_s = kMinBandwidthPeriods * std::max(period, hand_period);
  const double ceiling_s = std::max(kMaxBandwidthFraction * span, floor_s);
  const auto max_lag = static_cast<std::size_t>(ceiling_s / period);
  // Scores whitened by H for the window: z_k = L^-1 g_k, H = L L^T.
  Matrix13d H_white = H;
  if (!with_tau) H_white(12, 12) = 1;  // tau's score is 0 then
  const Eigen::LLT<Matrix13d> llt(H_white);
  std::vector<Vector13d> z(g);
  if (llt.info() == Eigen::Success) {
    for (Vector13d& x : z) x = llt.matrixL().solve(x);
  }
  const auto [window, tau_int] = sokal_window(z, max_lag);
  out.autocorrelation_time = tau_int * period;
  out.bandwidth = bandwidth > 0 ? bandwidth : std::clamp(window * period, floor_s, ceiling_s);
  // Fixed-b correction (Kiefer and Vogelsang 2005): the scores sum to zero at the optimum, so
  // the Bartlett estimate with b = B / span has expectation (1 - b + b^2 / 3) times the
  // long-run variance.
  const double b = std::min(out.bandwidth / span, 1.0);
  out.dof = kBartlettDofPerWindow * span / out.bandwidth;
  out.fixed_b_factor = 1 / (1 - b + b * b / 3);
  const Matrix13d G = bartlett_scores(g, t, out.bandwidth) * out.fixed_b_factor;
  const int m = with_tau ? 13 : 12;
  const Eigen::FullPivLU<Eigen::MatrixXd> lu(H.topLeftCorner(m, m));
  if (!lu.isInvertible()) return out;
  const Eigen::MatrixXd Hi = lu.inverse();
  out.cov = Matrix13d::Zero();
  out.cov.topLeftCorner(m, m) = Hi * G.topLeftCorner(m, m) * Hi;
  out.ok = out.cov.allFinite();
  return out;
}

double small_sample_factor(double dof, int p) {
  // Hotelling: E[d^T S^-1 d] = p nu / (nu - p - 1) for S Wishart with nu dof. The bandwidth
  // ceiling (span / 4) keeps nu >= 6; below p + 2 the mean is infinite (fewer independent
  // stretches than dimensions), so nu is floored there and the factor capped at p + 2 (8 for
  // X; the robot-arm halves, refitted at the full log's bandwidth, reach it).
  const double nu = std::max(dof, static_cast<double>(p) + 2);
  return nu / (nu - p - 1);
}

Matrix6d loewner_max(const Matrix6d& A, const Matrix6d& B) {
  const Eigen::LLT<Matrix6d> llt(0.5 * (A + A.transpose()));
  if (llt.info() != Eigen::Success) return B;
  const Matrix6d L = llt.matrixL();
  const Matrix6d Li = L.inverse();
  const Matrix6d M = Li * (0.5 * (B + B.transpose())) * Li.transpose();
  const Eigen::SelfAdjointEigenSolver<Matrix6d> es(M);
  const Matrix6d U = es.eigenvectors();
  const Vector6d d = es.eigenvalues().cwiseMax(1.0);
  const Matrix6d C = L * U * d.asDiagonal() * U.transpose() * L.transpose();
  return 0.5 * (C + C.transpose());
}

void scale_by_halves(Calibration* cal) {
  if (!cal->halves || !std::isfinite(cal->halves->d2)) return;
  // d2 of the halves' difference is chi-square with 6 dof under their covariances; its ratio to
  // the dof is the Birge ratio, the factor by which the variances understate the scatter of
  // independent parts of the data. Never below 1: agreement better than chance does not shrink
  // what the sandwich estimated.
  constexpr double kDof = 6;
  const double s2 = std::max(1.0, cal->halves->d2 / kDof);
  CovarianceEstimator& e = cal->diagnostics.covariance_estimator;
  e.halves_scale = s2;
  if (cal->covariance) *cal->covariance *= s2;
  if (cal->covariance_W) *cal->covariance_W *= s2;
  e.inflation_X *= s2;
}

}  // namespace axxb::calibrate::detail
