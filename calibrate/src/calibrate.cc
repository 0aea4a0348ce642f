// The calibrate pipeline (calibrate.h): alignment, initial X, correspondence, joint refinement.
#include "axxb/calibrate/calibrate.h"

#include <ceres/ceres.h>

#include <Eigen/SVD>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <memory>
#include <sstream>

#include "axxb/solvers/solvers.h"
#include "eye_model.h"

namespace axxb::calibrate {

using lie::Se3;
using lie::Se3d;
using lie::So3;
using lie::So3d;

const char* to_string(RobustLoss loss) {
  switch (loss) {
    case RobustLoss::kNone:
      return "none";
    case RobustLoss::kHuber:
      return "huber";
    case RobustLoss::kCauchy:
      return "cauchy";
  }
  return "unknown";
}

namespace {

constexpr double kRadToDeg = 180.0 / kPi;
// 1.4826 MAD is the standard deviation of a zero-mean normal distribution.
constexpr double kMadToSigma = 1.482602218505602;

double median(std::vector<double> v) {
  if (v.empty()) return 0;
  const std::size_t mid = v.size() / 2;
  std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(mid), v.end());
  return v[mid];
}

double gap_threshold(const PoseStream& s, double max_gap, double gap_factor) {
  return max_gap > 0 ? max_gap : gap_factor * invariants::median_period(s);
}

void require(bool ok, const std::string& what, double value) {
  if (!ok) {
    std::ostringstream msg;
    msg << "calibrate: " << what << " (got " << value << ")";
    throw InvalidArgument(msg.str());
  }
}

void check_options(const CalibrateOptions& o) {
  require(std::isfinite(o.window) && o.window > 0, "window must be positive and finite", o.window);
  require(std::isfinite(o.motion_step) && o.motion_step > 0,
          "motion_step must be positive and finite", o.motion_step);
  require(std::isfinite(o.max_gap) && o.max_gap >= 0, "max_gap must be >= 0", o.max_gap);
  require(std::isfinite(o.gap_factor) && o.gap_factor > 1, "gap_factor must be > 1", o.gap_factor);
  require(std::isfinite(o.loss_scale) && o.loss_scale > 0, "loss_scale must be positive",
          o.loss_scale);
  require(std::isfinite(o.inlier_threshold) && o.inlier_threshold > 0,
          "inlier_threshold must be positive", o.inlier_threshold);
  require(o.max_iterations > 0, "max_iterations must be positive", o.max_iterations);
  require(o.min_correspondences >= 2, "min_correspondences must be >= 2",
          static_cast<double>(o.min_correspondences));
  require(o.min_sigma_rotation > 0 && o.min_sigma_translation > 0,
          "min_sigma_rotation and min_sigma_translation must be positive",
          std::min(o.min_sigma_rotation, o.min_sigma_translation));
}

using detail::EyeCost;
using detail::from_parameters;
using detail::HandModel;
using detail::NoiseModel;
using detail::Se3RightManifold;
using detail::to_parameters;

// Unweighted residual (omega, t) of every correspondence at (X, W, tau).
// With u given, also the hand-segment fraction of each (NoiseModel).
std::vector<Vector6d> residuals(const HandModel& hand, const PoseStream& eye,
                                const std::vector<std::size_t>& idx, const Se3d& X, const Se3d& W,
                                double tau, std::vector<double>* u = nullptr) {
  std::vector<Vector6d> out(idx.size());
  if (u) u->resize(idx.size());
  for (std::size_t i = 0; i < idx.size(); ++i) {
    const std::size_t k = idx[i];
    double uk = 0;
    const Se3d E = eye.pose[k].inverse() * W * hand.at(eye.t[k] + tau, &uk) * X;
    out[i] << E.so3().log(), E.translation();
    if (u) (*u)[i] = uk;
  }
  return out;
}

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

// Per-component noise variances of the hand poses (rad^2, length unit^2) from the hand log
// alone: each interior sample k against the geodesic through its neighbours,
//   d_k = log^v(interp(H_{k-1}, H_{k+1}, f)^-1 H_k),  f = (t_k - t_{k-1}) / (t_{k+1} - t_{k-1}),
// has variance (1 + (1 - f)^2 + f^2) v for i.i.d. pose noise v; the motion's curvature adds
// about |acceleration| dt^2 / 8 (2e-5 rad at 1 rad/s^2 and 100 Hz: negligible against pose
// noise). Robust scale: 1.4826 MAD of the normalized, pooled components (outlier poses and gap
// neighbours do not count). With orthogonal (hand stamp jitter modelled), only the components
// orthogonal to the local velocity log^v(H_{k-1}^-1 H_{k+1}) count (push_components): the jitter
// moves H_k along it. Returns (0, 0) for fewer than 3 samples.
std::pair<double, double> hand_noise(const PoseStream& s, double gap, bool orthogonal) {
  std::vector<double> a, t;
  for (std::size_t k = 1; k + 1 < s.size(); ++k) {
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
  if (a.empty()) return {0, 0};
  const double sa = kMadToSigma * median(a), st = kMadToSigma * median(t);
  return {sa * sa, st * st};
}

// Standard deviation (s) of i.i.d. stamp jitter on a regular clock from the stamps alone: the
// intervals t_{k+1} - t_k = T + d_{k+1} - d_k have variance 2 j^2, so j = 1.4826 MAD / sqrt(2)
// of the intervals about their median T. Intervals farther than T from it (dropouts, gaps) do not
// count. 0 for fewer than 10 intervals, and below 1e-4 T: that is the rounding of stamps (a
// log shifted by 100 s has intervals that differ by ~1e-14 s), not jitter, and it must not
// switch the noise estimate to its jitter form (push_components) for a 1e-14 s effect; the
// jitter's own effect there, j |velocity|, is far below any pose noise (3 us at 1 rad/s is
// 3 urad). Coarser clock quantization and an irregular (but exactly stamped) clock do count as
// jitter: they are read as noise along the velocity, a conservative reading.
double stamp_jitter(const PoseStream& s) {
  std::vector<double> d;
  for (std::size_t k = 0; k + 1 < s.size(); ++k) d.push_back(s.t[k + 1] - s.t[k]);
  if (d.size() < 10) return 0;
  const double T = median(d);
  std::vector<double> dev;
  for (double x : d) {
    if (std::abs(x - T) < T) dev.push_back(std::abs(x - T));
  }
  if (dev.size() < 10) return 0;
  const double j = kMadToSigma * median(dev) / std::sqrt(2.0);
  return j < 1e-4 * T ? 0.0 : j;
}

// Hand body velocity xi_hand(t) (rad/s, length unit/s) at each time, a central difference
// log^v(P(t - h)^-1 P(t + h)) / 2h over h = 5 hand periods (clipped to the log): one segment's
// log / dt would carry sqrt(2) sigma_hand / dt of noise (0.14 rad/s at 1 mrad and 100 Hz).
std::vector<Vector6d> hand_velocities(const PoseStream& hand, const std::vector<double>& times) {
  const double h = 5 * invariants::median_period(hand);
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

// Splits the total per-component residual variances (total_r, total_t, measured over samples
// whose weights c = (1 - u)^2 + u^2 average mean_c) into eye and hand parts, given the hand log's
// own noise (hand_noise). The eye part keeps at least a tenth of the total: a hand estimate
// inflated by curvature (slow hand logs) must not leave the eye samples with no noise.
NoiseModel split_noise(double total_r, double total_t, double mean_c,
                       std::pair<double, double> hand) {
  NoiseModel n;
  n.eye_r = std::max(total_r - mean_c * hand.first, 0.1 * total_r);
  n.eye_t = std::max(total_t - mean_c * hand.second, 0.1 * total_t);
  n.hand_r = (total_r - n.eye_r) / mean_c;
  n.hand_t = (total_t - n.eye_t) / mean_c;
  return n;
}

ResidualStats stats_of(const std::vector<Vector6d>& r) {
  ResidualStats s;
  s.count = r.size();
  if (r.empty()) return s;
  std::vector<double> a(r.size()), t(r.size());
  double sa = 0, st = 0;
  for (std::size_t i = 0; i < r.size(); ++i) {
    a[i] = r[i].head<3>().norm();
    t[i] = r[i].tail<3>().norm();
    sa += a[i] * a[i];
    st += t[i] * t[i];
  }
  const double n = static_cast<double>(r.size());
  s.rotation_rms_deg = std::sqrt(sa / n) * kRadToDeg;
  s.translation_rms = std::sqrt(st / n);
  s.rotation_max_deg = *std::max_element(a.begin(), a.end()) * kRadToDeg;
  s.translation_max = *std::max_element(t.begin(), t.end());
  s.rotation_median_deg = median(a) * kRadToDeg;
  s.translation_median = median(t);
  return s;
}

// CalibrateOptions::progress, when set.
void progress(const CalibrateOptions& o, const char* stage, double fraction) {
  if (o.progress) o.progress(stage, fraction);
}

// Per-component robust sigma (MAD of the pooled components about zero) of rotation and
// translation residuals; with vel, of the components orthogonal to each sample's velocity
// (push_components).
std::pair<double, double> mad_sigmas(const std::vector<Vector6d>& r,
                                     const std::vector<Vector6d>* vel = nullptr) {
  std::vector<double> a, t;
  a.reserve(3 * r.size());
  t.reserve(3 * r.size());
  for (std::size_t i = 0; i < r.size(); ++i) {
    const Eigen::Vector3d vr = vel ? Eigen::Vector3d((*vel)[i].head<3>()) : Eigen::Vector3d::Zero();
    const Eigen::Vector3d vt = vel ? Eigen::Vector3d((*vel)[i].tail<3>()) : Eigen::Vector3d::Zero();
    push_components(r[i].head<3>(), vel ? &vr : nullptr, &a);
    push_components(r[i].tail<3>(), vel ? &vt : nullptr, &t);
  }
  return {kMadToSigma * median(a), kMadToSigma * median(t)};
}

struct Params {
  double x[7], w[7], tau[1];
};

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
double sandwich_tau_variance(const HandModel& hand, const PoseStream& eye,
                             const std::vector<std::size_t>& idx, const NoiseModel& noise,
                             const std::vector<Vector6d>& vel, const Params& p) {
  const Se3d X = from_parameters(p.x), W = from_parameters(p.w);
  Eigen::Matrix<double, 13, 13> H = Eigen::Matrix<double, 13, 13>::Zero();
  std::vector<Eigen::Matrix<double, 13, 1>> g(idx.size());
  std::vector<std::size_t> seg(idx.size());
  for (std::size_t i = 0; i < idx.size(); ++i) {
    const std::size_t k = idx[i];
    seg[i] = invariants::segment_index(*hand.stream, eye.t[k] + p.tau[0]);
    Eigen::Matrix<double, 6, 13> J;
    const Vector6d r = detail::eye_residual(hand, eye.pose[k].inverse(), eye.t[k], noise, vel[i], X,
                                            W, p.tau[0], &J);
    H += J.transpose() * J;
    g[i] = J.transpose() * r;
  }
  Eigen::Matrix<double, 13, 13> G = Eigen::Matrix<double, 13, 13>::Zero();
  for (std::size_t i = 0; i < idx.size(); ++i) {
    G += g[i] * g[i].transpose();
    for (std::size_t j = i + 1; j < idx.size() && seg[j] <= seg[i] + 1; ++j) {
      G += g[i] * g[j].transpose() + g[j] * g[i].transpose();
    }
  }
  const Eigen::FullPivLU<Eigen::Matrix<double, 13, 13>> lu(H);
  if (!lu.isInvertible()) return std::numeric_limits<double>::quiet_NaN();
  const Eigen::Matrix<double, 13, 13> Hi = lu.inverse();
  return (Hi * G * Hi)(12, 12);
}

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
                     const std::vector<Vector6d>& vel, const Params& p) {
  const std::size_t K = std::min<std::size_t>(20, idx.size() / 30);
  if (K < 4) return std::numeric_limits<double>::quiet_NaN();
  const Se3d X = from_parameters(p.x), W = from_parameters(p.w);
  std::vector<double> tau_b, h_b;
  for (std::size_t b = 0; b < K; ++b) {
    const std::size_t lo = b * idx.size() / K, hi = (b + 1) * idx.size() / K;
    double tau = p.tau[0], h = 0;
    for (int it = 0; it < 10; ++it) {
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
      if (std::abs(step) < 1e-10) break;
    }
    if (h > 0 && std::isfinite(tau)) {
      tau_b.push_back(tau);
      h_b.push_back(h);
    }
  }
  if (tau_b.size() < 4) return std::numeric_limits<double>::quiet_NaN();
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

struct StageOutput {
  RefineStage info;
  bool solver_ok = false;
  std::optional<Matrix6d> cov_X, cov_W;
};

StageOutput run_stage(const std::string& name, const HandModel& hand, const PoseStream& eye,
                      const std::vector<std::size_t>& idx, RobustLoss loss, double loss_scale,
                      const NoiseModel& noise, const std::vector<Vector6d>& vel,
                      const CalibrateOptions& o, Params* p, bool covariance) {
  StageOutput out;
  out.info.name = name;
  out.info.loss = to_string(loss);
  out.info.residual_blocks = idx.size();
  out.info.sigma_rotation = noise.total_sigma_r();
  out.info.sigma_translation = noise.total_sigma_t();

  ceres::Problem problem;
  ceres::LossFunction* lf = nullptr;
  // Ceres applies the loss to the squared norm s = |r|^2; both losses are quadratic below
  // s = loss_scale^2.
  if (loss == RobustLoss::kHuber) lf = new ceres::HuberLoss(loss_scale);
  if (loss == RobustLoss::kCauchy) lf = new ceres::CauchyLoss(loss_scale);
  for (std::size_t i = 0; i < idx.size(); ++i) {
    const std::size_t k = idx[i];
    problem.AddResidualBlock(new EyeCost(&hand, eye.pose[k].inverse(), eye.t[k], noise, vel[i]), lf,
                             p->x, p->w, p->tau);
  }
  problem.SetManifold(p->x, new Se3RightManifold);
  problem.SetManifold(p->w, new Se3RightManifold);
  if (!o.refine_time_offset) problem.SetParameterBlockConstant(p->tau);

  ceres::Solver::Options so;
  so.linear_solver_type = ceres::DENSE_QR;
  so.max_num_iterations = o.max_iterations;
  so.num_threads = 1;
  // Tight tolerances: exact data must come back to ~1e-9; each iteration is cheap.
  so.function_tolerance = 1e-14;
  so.gradient_tolerance = 1e-16;
  so.parameter_tolerance = 1e-12;
  so.logging_type = ceres::SILENT;
  ceres::Solver::Summary summary;
  ceres::Solve(so, &problem, &summary);
  out.info.iterations = static_cast<int>(summary.iterations.size()) - 1;
  out.info.initial_cost = summary.initial_cost;
  out.info.final_cost = summary.final_cost;
  out.info.converged = summary.termination_type == ceres::CONVERGENCE;
  out.info.termination = summary.message;
  out.solver_ok = summary.IsSolutionUsable();
  if (!out.solver_ok || !covariance) return out;

  ceres::Covariance::Options co;
  co.algorithm_type = ceres::DENSE_SVD;
  co.num_threads = 1;
  ceres::Covariance cov(co);
  // tau's standard error comes from sandwich_tau_variance, not from here.
  const std::vector<std::pair<const double*, const double*>> blocks = {{p->x, p->x}, {p->w, p->w}};
  if (!cov.Compute(blocks, &problem)) return out;
  Eigen::Matrix<double, 6, 6, Eigen::RowMajor> C;
  if (cov.GetCovarianceBlockInTangentSpace(p->x, p->x, C.data())) out.cov_X = Matrix6d(C);
  if (cov.GetCovarianceBlockInTangentSpace(p->w, p->w, C.data())) out.cov_W = Matrix6d(C);
  return out;
}

// Motion-consistency gate for the correspondence route: a true pair has equal rotation
// angles and equal screw slides (MATH.md 7), so pairs whose invariants disagree by more than
// 5 robust sigmas (outliers in either log) are dropped before Park-Martin.
void gate_pairs(std::vector<Se3d>* A, std::vector<Se3d>* B) {
  const std::size_t n = A->size();
  std::vector<double> dth(n);
  for (std::size_t i = 0; i < n; ++i) {
    dth[i] = std::abs((*A)[i].so3().angle() - (*B)[i].so3().angle());
  }
  const double s = kMadToSigma * median(dth);
  std::vector<Se3d> A2, B2;
  for (std::size_t i = 0; i < n; ++i) {
    if (dth[i] <= 5 * s + 1e-12) {
      A2.push_back((*A)[i]);
      B2.push_back((*B)[i]);
    }
  }
  *A = std::move(A2);
  *B = std::move(B2);
}

// Per-set gate for the Batch sets (no pairing is available): drop motions whose angle or
// translation norm lies more than 6 robust sigmas above the set's median. The same rule on
// both sets keeps them comparable; random outlier poses make large spurious motions.
std::vector<Se3d> gate_set(const std::vector<Se3d>& M) {
  std::vector<double> a(M.size()), t(M.size());
  for (std::size_t i = 0; i < M.size(); ++i) {
    a[i] = M[i].so3().angle();
    t[i] = M[i].translation().norm();
  }
  const double ma = median(a), mt = median(t);
  std::vector<double> da(M.size()), dt(M.size());
  for (std::size_t i = 0; i < M.size(); ++i) {
    da[i] = std::abs(a[i] - ma);
    dt[i] = std::abs(t[i] - mt);
  }
  const double sa = kMadToSigma * median(da), st = kMadToSigma * median(dt);
  std::vector<Se3d> out;
  for (std::size_t i = 0; i < M.size(); ++i) {
    if (a[i] <= ma + 6 * sa + 1e-12 && t[i] <= mt + 6 * st + 1e-12) out.push_back(M[i]);
  }
  return out;
}

}  // namespace

Correspondences correspond(const PoseStream& hand, const PoseStream& eye, double tau,
                           double max_gap, double gap_factor) {
  hand.validate();
  eye.validate();
  const double gap = gap_threshold(hand, max_gap, gap_factor);
  Correspondences c;
  invariants::StreamCursor cursor(hand);
  for (std::size_t k = 0; k < eye.size(); ++k) {
    const double th = eye.t[k] + tau;
    if (!invariants::contains(hand, th)) {
      ++c.dropped_outside;
      continue;
    }
    const lie::Se3d P = cursor.at(th);
    const std::size_t seg = cursor.segment();
    if (hand.t[seg + 1] - hand.t[seg] > gap) {
      ++c.dropped_gap;
      continue;
    }
    c.eye_index.push_back(k);
    c.hand_pose.push_back(P);
  }
  return c;
}

lie::Se3d average_world(const PoseStream& eye, const Correspondences& c, const lie::Se3d& X) {
  if (c.eye_index.empty()) throw InvalidArgument("average_world: no correspondences");
  Eigen::Matrix3d S = Eigen::Matrix3d::Zero();
  Eigen::Vector3d t = Eigen::Vector3d::Zero();
  const Se3d Xi = X.inverse();
  for (std::size_t i = 0; i < c.eye_index.size(); ++i) {
    const Se3d Wi = eye.pose[c.eye_index[i]] * Xi * c.hand_pose[i].inverse();
    S += Wi.rotation();
    t += Wi.translation();
  }
  return Se3d(So3d::project(S), t / static_cast<double>(c.eye_index.size()));
}

Result<ResidualStats> score(const PoseStream& hand, const PoseStream& eye, const lie::Se3d& X,
                            double tau, const std::optional<lie::Se3d>& W, double max_gap,
                            double gap_factor) {
  const Correspondences c = correspond(hand, eye, tau, max_gap, gap_factor);
  if (c.eye_index.empty()) {
    std::ostringstream msg;
    msg << "no eye sample has a hand pose at tau = " << tau << " s";
    return Error{ErrorCode::kTooFewSamples, msg.str()};
  }
  const Se3d Wu = W ? *W : average_world(eye, c, X);
  std::vector<Vector6d> r(c.eye_index.size());
  for (std::size_t i = 0; i < r.size(); ++i) {
    const Se3d E = eye.pose[c.eye_index[i]].inverse() * Wu * c.hand_pose[i] * X;
    r[i] << E.so3().log(), E.translation();
  }
  return stats_of(r);
}

std::vector<lie::Se3d> windowed_motions(const PoseStream& stream, double window, double step,
                                        double start, double end, double max_gap,
                                        double gap_factor) {
  stream.validate();
  require(std::isfinite(window) && window > 0, "window must be positive and finite", window);
  require(std::isfinite(step) && step > 0, "motion step must be positive and finite", step);
  const double gap = gap_threshold(stream, max_gap, gap_factor);
  start = std::max(start, stream.front());
  end = std::min(end, stream.back());
  std::vector<Se3d> out;
  for (long i = 0;; ++i) {
    const double s = start + static_cast<double>(i) * step;
    if (s + window > end) break;
    const std::size_t k0 = invariants::segment_index(stream, s);
    const std::size_t k1 = invariants::segment_index(stream, s + window);
    bool gap_hit = false;
    for (std::size_t k = k0; k <= k1 && !gap_hit; ++k) {
      gap_hit = stream.t[k + 1] - stream.t[k] > gap;
    }
    if (gap_hit) continue;
    out.push_back(invariants::interpolate(stream, s).inverse() *
                  invariants::interpolate(stream, s + window));
  }
  return out;
}

Result<Calibration> refine(const PoseStream& hand, const PoseStream& eye,
                           const InitialGuess& initial, const CalibrateOptions& o) {
  check_options(o);
  hand.validate();
  eye.validate();
  require(std::isfinite(initial.time_offset), "initial time offset must be finite",
          initial.time_offset);
  const auto t0 = std::chrono::steady_clock::now();

  Correspondences c = correspond(hand, eye, initial.time_offset, o.max_gap, o.gap_factor);
  // An eye sample interpolated next to an outlier hand pose gets a pose close to the good
  // neighbour (a small residual that passes the inlier gate) but the spike's segment velocity as
  // its tau derivative, which then dominates tau's information (measured with 2 % outliers: the
  // reported tau std fell 10x below the clean log's). Such samples are left out, with a margin of
  // one segment for tau moving during the refinement. Only flagged, never re-interpolated, so a
  // good sample flagged on smooth exact data costs a few eye samples, not exactness.
  std::size_t dropped_hand_outlier = 0;
  if (o.alignment.outlier_threshold > 0) {
    const invariants::OutlierRejection rej = invariants::reject_outlier_poses(
        hand, o.alignment.outlier_threshold, o.alignment.max_gap, o.alignment.max_gap_factor);
    if (!rej.removed.empty()) {
      std::vector<char> bad(hand.size(), 0);
      for (std::size_t i : rej.removed) bad[i] = 1;
      Correspondences kept;
      kept.dropped_outside = c.dropped_outside;
      kept.dropped_gap = c.dropped_gap;
      for (std::size_t i = 0; i < c.eye_index.size(); ++i) {
        const std::size_t sg =
            invariants::segment_index(hand, eye.t[c.eye_index[i]] + initial.time_offset);
        bool near_bad = false;
        for (std::size_t j = sg > 0 ? sg - 1 : 0; j <= std::min(sg + 2, hand.size() - 1); ++j) {
          near_bad = near_bad || bad[j];
        }
        if (near_bad) {
          ++dropped_hand_outlier;
          continue;
        }
        kept.eye_index.push_back(c.eye_index[i]);
        kept.hand_pose.push_back(c.hand_pose[i]);
      }
      c = std::move(kept);
    }
  }
  Calibration cal;
  cal.diagnostics.dropped_hand_outlier = dropped_hand_outlier;
  cal.diagnostics.eye_samples = eye.size();
  cal.diagnostics.correspondences = c.eye_index.size();
  cal.diagnostics.dropped_outside = c.dropped_outside;
  cal.diagnostics.dropped_gap = c.dropped_gap;
  cal.diagnostics.initial_time_offset = initial.time_offset;
  cal.correspondences = c.eye_index.size();
  if (c.eye_index.size() < o.min_correspondences) {
    std::ostringstream msg;
    msg << "only " << c.eye_index.size()
        << " eye samples have a hand pose at tau = " << initial.time_offset << " s ("
        << c.dropped_outside << " outside the hand log, " << c.dropped_gap
        << " in hand gaps); need " << o.min_correspondences;
    return Error{ErrorCode::kTooFewSamples, msg.str()};
  }

  const HandModel model(hand);
  Params p;
  to_parameters(initial.X, p.x);
  to_parameters(initial.W ? *initial.W : average_world(eye, c, initial.X), p.w);
  p.tau[0] = initial.time_offset;
  auto current = [&](const std::vector<std::size_t>& idx, std::vector<double>* u = nullptr) {
    return residuals(model, eye, idx, from_parameters(p.x), from_parameters(p.w), p.tau[0], u);
  };
  auto floored = [&](std::pair<double, double> s) {
    return std::make_pair(std::max(s.first, o.min_sigma_rotation),
                          std::max(s.second, o.min_sigma_translation));
  };
  // Noise model (NoiseModel) from residuals r with hand-segment fractions u: the total
  // per-component sigmas from the residual MAD, split with the hand log's own noise.
  // Stamp jitter (NoiseModel::whiten): j from each log's own stamp intervals (stamp_jitter), the
  // eye velocity v_k = Ad(X^-1) xi_hand(s_k + tau0) with the X of the stage about to run.
  const double j_eye = o.model_stamp_jitter ? stamp_jitter(eye) : 0;
  const double j_hand = o.model_stamp_jitter ? stamp_jitter(hand) : 0;
  cal.diagnostics.eye_stamp_jitter = j_eye;
  cal.diagnostics.hand_stamp_jitter = j_hand;
  const bool jitter = j_eye > 0 || j_hand > 0;
  std::vector<Vector6d> xi_hand(c.eye_index.size(), Vector6d::Zero());
  if (jitter) {
    std::vector<double> times(c.eye_index.size());
    for (std::size_t i = 0; i < times.size(); ++i) {
      times[i] = eye.t[c.eye_index[i]] + initial.time_offset;
    }
    xi_hand = hand_velocities(hand, times);
  }
  auto eye_velocities = [&]() {
    const Matrix6d Ad = lie::adjoint(from_parameters(p.x).inverse());
    std::vector<Vector6d> v(xi_hand.size());
    for (std::size_t i = 0; i < v.size(); ++i) v[i] = Ad * xi_hand[i];
    return v;
  };
  // Pose noise from residual components orthogonal to the velocity when jitter is modelled
  // (push_components): the jitter moves the hand samples, the interpolated hand pose and the eye
  // samples along the velocity only. Without jitter, from all components (bit-identical results).
  const std::pair<double, double> hand_var =
      hand_noise(hand, gap_threshold(hand, o.max_gap, o.gap_factor), j_hand > 0);
  auto noise_of = [&](const std::vector<Vector6d>& r, const std::vector<double>& u,
                      const std::vector<Vector6d>& vel) {
    const auto [sr, st] = floored(mad_sigmas(r, jitter ? &vel : nullptr));
    double mean_c = 0;
    for (double x : u) mean_c += (1 - x) * (1 - x) + x * x;
    mean_c /= static_cast<double>(std::max<std::size_t>(u.size(), 1));
    NoiseModel n = split_noise(sr * sr, st * st, mean_c, hand_var);
    n.jitter_eye = j_eye * j_eye;
    n.jitter_hand = j_hand * j_hand;
    return n;
  };
  std::vector<double> u;

  // Stage 1: robust loss over every correspondence, whitening from the initial residual MAD.
  progress(o, "refinement (robust)", 0.35);
  std::vector<Vector6d> vel = eye_velocities();
  NoiseModel noise = noise_of(current(c.eye_index, &u), u, vel);
  StageOutput s1 =
      run_stage("robust", model, eye, c.eye_index, o.loss, o.loss_scale, noise, vel, o, &p, false);
  cal.diagnostics.stages.push_back(s1.info);
  if (!s1.solver_ok) {
    return Error{ErrorCode::kSolverFailure, "refinement (robust stage): " + s1.info.termination};
  }

  // Inlier gate with sigmas re-estimated at the robust solution.
  std::vector<Vector6d> r_all = current(c.eye_index, &u);
  vel = eye_velocities();
  noise = noise_of(r_all, u, vel);
  std::vector<std::size_t> inl;
  std::vector<Vector6d> vel_inl;
  for (std::size_t i = 0; i < r_all.size(); ++i) {
    if (noise.whiten(u[i], vel[i], r_all[i]).norm() <= o.inlier_threshold) {
      inl.push_back(c.eye_index[i]);
      vel_inl.push_back(vel[i]);
    }
  }
  if (inl.size() < o.min_correspondences) {
    std::ostringstream msg;
    msg << "only " << inl.size() << " of " << c.eye_index.size()
        << " correspondences pass the inlier gate (whitened residual <= " << o.inlier_threshold
        << "); need " << o.min_correspondences;
    return Error{ErrorCode::kTooFewSamples, msg.str()};
  }

  // Stage 2: least squares on the inliers (maximum likelihood for Gaussian noise), then the
  // covariance scaled by the a-posteriori variance factor 2 F / (m - p).
  progress(o, "refinement (inliers)", 0.7);
  StageOutput s2 = run_stage("inliers", model, eye, inl, RobustLoss::kNone, o.loss_scale, noise,
                             vel_inl, o, &p, o.compute_covariance);
  cal.diagnostics.stages.push_back(s2.info);
  if (!s2.solver_ok) {
    return Error{ErrorCode::kSolverFailure, "refinement (inlier stage): " + s2.info.termination};
  }
  const double m = 6.0 * static_cast<double>(inl.size());
  const double n_par = o.refine_time_offset ? 13.0 : 12.0;
  const double factor = m > n_par ? 2 * s2.info.final_cost / (m - n_par) : 1.0;

  cal.X = from_parameters(p.x);
  cal.W = from_parameters(p.w);
  cal.time_offset = p.tau[0];
  if (s2.cov_X) cal.covariance = *s2.cov_X * factor;
  if (s2.cov_W) cal.covariance_W = *s2.cov_W * factor;
  if (o.compute_covariance && o.refine_time_offset) {
    const double sandwich = std::sqrt(sandwich_tau_variance(model, eye, inl, noise, vel_inl, p));
    const double blocks = block_tau_std(model, eye, inl, noise, vel_inl, p);
    cal.diagnostics.time_offset_std_sandwich = sandwich;
    cal.diagnostics.time_offset_std_blocks = blocks;
    // The larger of the two (each misses what the other sees; block_tau_std).
    cal.time_offset_std = std::isfinite(blocks) ? std::max(sandwich, blocks) : sandwich;
  }
  if (o.compute_covariance && !cal.covariance) {
    cal.diagnostics.warnings.push_back("ceres::Covariance failed: no covariance for X");
  }

  const std::vector<Vector6d> r_in = current(inl);
  double ssr = 0, sst = 0;
  for (const Vector6d& x : r_in) {
    ssr += x.head<3>().squaredNorm();
    sst += x.tail<3>().squaredNorm();
  }
  cal.sigma_rotation = std::sqrt(ssr / (3.0 * static_cast<double>(r_in.size())));
  cal.sigma_translation = std::sqrt(sst / (3.0 * static_cast<double>(r_in.size())));
  cal.inliers = inl.size();
  cal.inlier_fraction = static_cast<double>(inl.size()) / static_cast<double>(c.eye_index.size());
  cal.residuals = stats_of(r_in);
  cal.residuals_all = stats_of(current(c.eye_index));
  cal.diagnostics.total_seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  progress(o, "done", 1.0);
  return cal;
}

Result<Calibration> calibrate(const PoseStream& hand, const PoseStream& eye,
                              const CalibrateOptions& o) {
  check_options(o);
  hand.validate();
  eye.validate();
  const auto t0 = std::chrono::steady_clock::now();

  // 1. Time offset (no X needed). The pipeline's model has no drift.
  progress(o, "time alignment", 0.0);
  invariants::TimeAlignmentOptions ao = o.alignment;
  ao.estimate_drift = false;
  Result<invariants::TimeAlignment> al = invariants::estimate_time_offset(hand, eye, ao);
  if (!al.ok()) {
    return Error{al.error().code, "time alignment: " + al.error().message};
  }
  const double tau0 = al->offset;
  progress(o, "initial X", 0.15);

  // 2a. Batch on the unordered motion sets of the shared time span.
  BatchStage bs;
  bs.attempted = true;
  const double lo = std::max(hand.front(), eye.front() + tau0);
  const double hi = std::min(hand.back(), eye.back() + tau0);
  const std::vector<Se3d> A =
      gate_set(windowed_motions(hand, o.window, o.motion_step, lo, hi, o.max_gap, o.gap_factor));
  const std::vector<Se3d> B = gate_set(
      windowed_motions(eye, o.window, o.motion_step, lo - tau0, hi - tau0, 0, o.gap_factor));
  bs.n_A = A.size();
  bs.n_B = B.size();
  if (!A.empty() && !B.empty()) {
    batch::BatchOptions bo = o.batch;
    bo.force = false;
    Result<batch::BatchSolution> b = batch::solve_batch(A, B, bo);
    if (b.ok()) {
      bs.ok = true;
      bs.X = b->X;
      bs.diagnostics = b->diagnostics;
    } else {
      bs.error = std::string(to_string(b.error().code)) + ": " + b.error().message;
    }
  } else {
    bs.error = "no windowed motions in the shared time span";
  }

  // 2b. Correspondence route: eye pairs about one window apart and the hand poses at tau0.
  const Correspondences c = correspond(hand, eye, tau0, o.max_gap, o.gap_factor);
  CorrespondenceStage cs;
  {
    std::vector<Se3d> PA, PB;
    std::size_t j = 0;
    for (std::size_t i = 0; i < c.eye_index.size(); ++i) {
      const double si = eye.t[c.eye_index[i]];
      if (j < i + 1) j = i + 1;
      while (j < c.eye_index.size() && eye.t[c.eye_index[j]] < si + o.window) ++j;
      if (j >= c.eye_index.size()) break;
      // Skip pairs across an eye gap: their motion is much longer than the window.
      if (eye.t[c.eye_index[j]] - si > 2 * o.window) continue;
      PA.push_back(c.hand_pose[i].inverse() * c.hand_pose[j]);
      PB.push_back(eye.pose[c.eye_index[i]].inverse() * eye.pose[c.eye_index[j]]);
    }
    if (PA.size() >= 2) gate_pairs(&PA, &PB);
    cs.pairs = PA.size();
    if (PA.size() >= 2) {
      Result<solvers::HandEyeSolution> pm = solvers::solve("park-martin", PA, PB);
      if (pm.ok()) {
        cs.ok = true;
        cs.X = pm->X;
      } else {
        cs.error = std::string(to_string(pm.error().code)) + ": " + pm.error().message;
      }
    } else {
      cs.error = "fewer than 2 motion pairs from the correspondences";
    }
  }

  if (c.eye_index.size() < o.min_correspondences) {
    std::ostringstream msg;
    msg << "only " << c.eye_index.size() << " eye samples have a hand pose at tau = " << tau0
        << " s (" << c.dropped_outside << " outside the hand log, " << c.dropped_gap
        << " in hand gaps); need " << o.min_correspondences;
    return Error{ErrorCode::kTooFewSamples, msg.str()};
  }
  if (!bs.ok && !cs.ok) {
    return Error{ErrorCode::kDegenerateMotion,
                 "no initial X: Batch: " + bs.error + "; Park-Martin: " + cs.error};
  }

  // Pick the seed with the smaller absolute residual (medians, robust to outliers), each
  // median normalized by the smaller of the two.
  auto medians = [&](const Se3d& X, double* mr, double* mt) {
    const Se3d W = average_world(eye, c, X);
    std::vector<double> a(c.eye_index.size()), t(c.eye_index.size());
    for (std::size_t i = 0; i < a.size(); ++i) {
      const Se3d E = eye.pose[c.eye_index[i]].inverse() * W * c.hand_pose[i] * X;
      a[i] = E.so3().angle();
      t[i] = E.translation().norm();
    }
    *mr = median(a) * kRadToDeg;
    *mt = median(t);
  };
  if (bs.ok) medians(*bs.X, &bs.median_rotation_deg, &bs.median_translation);
  if (cs.ok) medians(*cs.X, &cs.median_rotation_deg, &cs.median_translation);
  std::string route = bs.ok ? "batch" : "correspondence";
  if (bs.ok && cs.ok) {
    const double r0 = std::max(std::min(bs.median_rotation_deg, cs.median_rotation_deg), 1e-300);
    const double t0m = std::max(std::min(bs.median_translation, cs.median_translation), 1e-300);
    const double jb = bs.median_rotation_deg / r0 + bs.median_translation / t0m;
    const double jc = cs.median_rotation_deg / r0 + cs.median_translation / t0m;
    if (jc < jb) route = "correspondence";
  }
  InitialGuess g;
  g.X = route == "batch" ? *bs.X : *cs.X;
  g.time_offset = tau0;

  Result<Calibration> r = refine(hand, eye, g, o);
  if (!r.ok()) return r;
  Calibration cal = std::move(r).value();
  CalibrationDiagnostics& d = cal.diagnostics;
  d.alignment = *al;
  d.batch = bs;
  d.correspondence = cs;
  d.initial_route = route;
  if (!bs.ok) d.warnings.push_back("Batch refused (" + bs.error + "); seeded by Park-Martin");
  d.total_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return cal;
}

}  // namespace axxb::calibrate
