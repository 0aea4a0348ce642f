// Steps 3-5 of calibrate(): the joint refinement of (X, W, tau) over the eye samples, the
// inlier gate between its two stages, and the answer's covariance and residuals (calibrate.h).
#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <Eigen/LU>
#include <chrono>
#include <cmath>
#include <sstream>

#include "pipeline.h"

namespace axxb::calibrate {

namespace detail {

namespace {

// The state the stages of one refinement share.
struct Refinement {
  Refinement(const HandLog& hand, const PoseStream& eye_in, const CalibrateOptions& opt,
             Correspondences corr)
      : eye(eye_in), o(opt), c(std::move(corr)), model(hand.model), hand_period(hand.period) {}

  const PoseStream& eye;
  const CalibrateOptions& o;
  Correspondences c;  // at the initial offset, hand-outlier neighbours removed
  const HandModel& model;
  double hand_period;  // s
  LogNoise log;
  Params p{};
  NoiseModel noise;
  std::vector<std::size_t> inliers;  // eye indices kept by the gate
  std::vector<Vector6d> inlier_velocity;
  std::vector<char> gate;  // per correspondence: kept by the gate

  Se3d X() const { return from_parameters(p.x); }
  Se3d W() const { return from_parameters(p.w); }
  std::vector<Vector6d> residuals_at(const std::vector<std::size_t>& idx,
                                     std::vector<double>* u = nullptr) const {
    return detail::residuals(model, eye, idx, X(), W(), p.tau[0], u);
  }
};

// Stage 1: robust loss over every correspondence, whitening from the initial residual MAD.
std::optional<Error> robust_stage(Refinement* f, Calibration* cal) {
  std::vector<double> u;
  const std::vector<Vector6d> r = f->residuals_at(f->c.eye_index, &u);
  const std::vector<Vector6d> vel = eye_velocities(f->log, f->X());
  f->noise = fit_noise(r, u, vel, f->log, f->o);
  const StageOutput s = run_stage("robust", f->model, f->eye, f->c.eye_index, f->o.loss, f->noise,
                                  vel, f->o, &f->p, false);
  cal->diagnostics.stages.push_back(s.info);
  if (!s.solver_ok) {
    return Error{ErrorCode::kSolverFailure, "refinement (robust stage): " + s.info.termination};
  }
  return std::nullopt;
}

// The inlier gate, with the noise re-estimated at the robust solution.
std::optional<Error> inlier_gate(Refinement* f) {
  std::vector<double> u;
  const std::vector<Vector6d> r = f->residuals_at(f->c.eye_index, &u);
  const std::vector<Vector6d> vel = eye_velocities(f->log, f->X());
  f->noise = fit_noise(r, u, vel, f->log, f->o);
  f->gate.assign(r.size(), 0);
  for (std::size_t i = 0; i < r.size(); ++i) {
    if (f->noise.whiten(u[i], vel[i], r[i]).norm() <= f->o.inlier_threshold) {
      f->gate[i] = 1;
      f->inliers.push_back(f->c.eye_index[i]);
      f->inlier_velocity.push_back(vel[i]);
    }
  }
  if (f->inliers.size() >= f->o.min_correspondences) return std::nullopt;
  std::ostringstream msg;
  msg << "only " << f->inliers.size() << " of " << f->c.eye_index.size()
      << " correspondences pass the inlier gate (whitened residual <= " << f->o.inlier_threshold
      << "); need " << f->o.min_correspondences;
  return Error{ErrorCode::kTooFewSamples, msg.str()};
}

// The honest covariances (CalibrateOptions::correlated_covariance): the Loewner maximum of the
// i.i.d. ones and the Bartlett-kernel sandwich (hac.cc), tau's std the larger of the two.
void correlated_covariances(const Refinement& f, const SampleScores& scores, Calibration* cal) {
  CovarianceEstimator& e = cal->diagnostics.covariance_estimator;
  const HacCovariance hac =
      hac_covariance(scores, f.hand_period, f.o.refine_time_offset, f.o.covariance_bandwidth);
  if (!hac.ok || !cal->covariance_iid || !cal->covariance_W_iid) {
    cal->diagnostics.warnings.push_back(
        "the correlation-robust covariance failed: the i.i.d. one is reported");
    return;
  }
  e.name = "bartlett_hac";
  e.autocorrelation_time_s = hac.autocorrelation_time;
  e.bandwidth_s = hac.bandwidth;
  e.fixed_b_factor = hac.fixed_b_factor;
  e.equivalent_dof = hac.dof;
  // Scaled so that the Mahalanobis distance of the error has the right mean despite G's
  // sampling noise (an estimated covariance of few degrees of freedom gives heavy tails).
  const double f6 = small_sample_factor(hac.dof, 6);
  e.small_sample_factor_X = f6;
  cal->covariance = loewner_max(*cal->covariance_iid, f6 * hac.cov.topLeftCorner<6, 6>());
  cal->covariance_W = loewner_max(*cal->covariance_W_iid, f6 * hac.cov.block<6, 6>(6, 6));
  const Eigen::LLT<Matrix6d> llt(*cal->covariance_iid);
  if (llt.info() == Eigen::Success) {
    const Matrix6d Li = Matrix6d(llt.matrixL()).inverse();
    e.inflation_X = Eigen::SelfAdjointEigenSolver<Matrix6d>(Li * *cal->covariance * Li.transpose())
                        .eigenvalues()
                        .maxCoeff();
  }
  if (f.o.refine_time_offset) {
    const double s_hac = std::sqrt(small_sample_factor(hac.dof, 1) * hac.cov(12, 12));
    cal->diagnostics.time_offset_std_hac = s_hac;
    if (std::isfinite(s_hac)) cal->time_offset_std = std::max(cal->time_offset_std_iid, s_hac);
  }
}

// tau's standard error without the correlation model: the larger of the neighbour sandwich and
// the block refits (each misses what the other sees; uncertainty.cc).
void iid_time_offset_std(const Refinement& f, const SampleScores& scores, Calibration* cal) {
  const double sandwich = std::sqrt(sandwich_tau_variance(scores));
  const double blocks =
      block_tau_std(f.model, f.eye, f.inliers, f.noise, f.inlier_velocity, f.p, thread_count(f.o));
  cal->diagnostics.time_offset_std_sandwich = sandwich;
  cal->diagnostics.time_offset_std_blocks = blocks;
  cal->time_offset_std_iid = std::isfinite(blocks) ? std::max(sandwich, blocks) : sandwich;
  cal->time_offset_std = cal->time_offset_std_iid;
}

// Stage 2: least squares on the inliers (maximum likelihood for Gaussian noise), and the
// covariances scaled by the a-posteriori variance factor 2 F / (m - p).
std::optional<Error> inlier_stage(Refinement* f, Calibration* cal) {
  const CalibrateOptions& o = f->o;
  const StageOutput s = run_stage("inliers", f->model, f->eye, f->inliers, RobustLoss::kNone,
                                  f->noise, f->inlier_velocity, o, &f->p, o.compute_covariance);
  cal->diagnostics.stages.push_back(s.info);
  if (!s.solver_ok) {
    return Error{ErrorCode::kSolverFailure, "refinement (inlier stage): " + s.info.termination};
  }
  const double m = 6.0 * static_cast<double>(f->inliers.size());
  const double n_par = o.refine_time_offset ? 13.0 : 12.0;
  const double factor = m > n_par ? 2 * s.info.final_cost / (m - n_par) : 1.0;
  if (s.cov_X) cal->covariance = cal->covariance_iid = *s.cov_X * factor;
  if (s.cov_W) cal->covariance_W = cal->covariance_W_iid = *s.cov_W * factor;
  if (o.compute_covariance && !cal->covariance) {
    cal->diagnostics.warnings.push_back("the information matrix is singular: no covariance for X");
  }
  if (cal->covariance) cal->diagnostics.covariance_estimator.name = "iid";
  return std::nullopt;
}

// After the inlier stage: tau's standard error and (by default) the correlation-robust
// versions of the covariances.
void uncertainty_stage(const Refinement& f, Calibration* cal) {
  const CalibrateOptions& o = f.o;
  const bool tau_std = o.compute_covariance && o.refine_time_offset;
  const bool hac = o.compute_covariance && o.correlated_covariance && cal->covariance;
  if (!tau_std && !hac) return;
  // One pass over the inliers for both sandwiches.
  const SampleScores scores =
      sample_scores(f.model, f.eye, f.inliers, f.noise, f.inlier_velocity, f.p, thread_count(o));
  if (tau_std) iid_time_offset_std(f, scores, cal);
  if (hac) correlated_covariances(f, scores, cal);
}

// The answer: the estimate, its residual statistics and the per-sample trace.
void finish(const Refinement& f, Calibration* cal) {
  cal->X = f.X();
  cal->W = f.W();
  cal->time_offset = f.p.tau[0];
  const std::vector<Vector6d> r_in = f.residuals_at(f.inliers);
  double ssr = 0, sst = 0;
  for (const Vector6d& x : r_in) {
    ssr += x.head<3>().squaredNorm();
    sst += x.tail<3>().squaredNorm();
  }
  cal->sigma_rotation = std::sqrt(ssr / (3.0 * static_cast<double>(r_in.size())));
  cal->sigma_translation = std::sqrt(sst / (3.0 * static_cast<double>(r_in.size())));
  cal->inliers = f.inliers.size();
  cal->inlier_fraction =
      static_cast<double>(f.inliers.size()) / static_cast<double>(f.c.eye_index.size());
  cal->residuals = stats_of(r_in);
  const std::vector<Vector6d> r_all = f.residuals_at(f.c.eye_index);
  cal->residuals_all = stats_of(r_all);
  SampleTrace& t = cal->samples;
  t.gate_sigma_rotation = f.noise.total_sigma_r();
  t.gate_sigma_translation = f.noise.total_sigma_t();
  t.inlier = f.gate;
  for (std::size_t i = 0; i < r_all.size(); ++i) {
    t.eye_index.push_back(f.c.eye_index[i]);
    t.eye_time.push_back(f.eye.t[f.c.eye_index[i]]);
    t.rotation_deg.push_back(r_all[i].head<3>().norm() * kRadToDeg);
    t.translation.push_back(r_all[i].tail<3>().norm());
  }
}

std::string too_few_message(const Correspondences& c, double tau, std::size_t need) {
  std::ostringstream msg;
  msg << "only " << c.eye_index.size() << " eye samples have a hand pose at tau = " << tau << " s ("
      << c.dropped_outside << " outside the hand log, " << c.dropped_gap << " in hand gaps); need "
      << need;
  return msg.str();
}

}  // namespace

Error too_few_correspondences(const Correspondences& c, double tau, std::size_t need) {
  return Error{ErrorCode::kTooFewSamples, too_few_message(c, tau, need)};
}

}  // namespace detail

Result<Calibration> detail::refine_on(const HandLog& hand, const PoseStream& eye,
                                      const InitialGuess& initial, const CalibrateOptions& o,
                                      const Correspondences* c0) {
  const auto t0 = std::chrono::steady_clock::now();
  const double tau0 = initial.time_offset;

  Calibration cal;
  CalibrationDiagnostics& d = cal.diagnostics;
  detail::StageClock clock(&d.stage_seconds);
  detail::Refinement f(hand, eye, o,
                       c0 ? *c0 : detail::correspond_with_gap(hand.stream, eye, tau0, hand.gap));
  f.c = detail::drop_near_hand_outliers(hand, eye, std::move(f.c), tau0, &d.dropped_hand_outlier);
  d.eye_samples = eye.size();
  d.correspondences = cal.correspondences = f.c.eye_index.size();
  d.dropped_outside = f.c.dropped_outside;
  d.dropped_gap = f.c.dropped_gap;
  d.initial_time_offset = tau0;
  if (f.c.eye_index.size() < o.min_correspondences) {
    return detail::too_few_correspondences(f.c, tau0, o.min_correspondences);
  }
  f.log = detail::log_noise(hand, eye, f.c, tau0, o);
  d.eye_stamp_jitter = f.log.jitter_eye;
  d.hand_stamp_jitter = f.log.jitter_hand;
  d.hand_noise_rotation = std::sqrt(f.log.hand_var.first);
  d.hand_noise_translation = std::sqrt(f.log.hand_var.second);
  detail::to_parameters(initial.X, f.p.x);
  detail::to_parameters(initial.W ? *initial.W : average_world(eye, f.c, initial.X), f.p.w);
  f.p.tau[0] = tau0;
  clock.lap("correspond");

  detail::progress(o, "refinement (robust)", 0.35);
  if (auto e = detail::robust_stage(&f, &cal)) return *e;
  if (auto e = detail::inlier_gate(&f)) return *e;
  detail::progress(o, "refinement (inliers)", 0.7);
  if (auto e = detail::inlier_stage(&f, &cal)) return *e;
  clock.lap("refine");
  detail::uncertainty_stage(f, &cal);
  clock.lap("uncertainty");
  detail::finish(f, &cal);
  clock.lap("residuals");
  d.total_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  detail::progress(o, "done", 1.0);
  return cal;
}

Result<Calibration> refine(const PoseStream& hand, const PoseStream& eye,
                           const InitialGuess& initial, const CalibrateOptions& o) {
  detail::check_options(o);
  hand.validate();
  eye.validate();
  detail::require(std::isfinite(initial.time_offset), "initial time offset must be finite",
                  initial.time_offset);
  std::map<std::string, double> seconds;
  detail::StageClock clock(&seconds);
  const detail::HandLog log(hand, o);
  clock.lap("correspond");
  Result<Calibration> r = detail::refine_on(log, eye, initial, o);
  if (r.ok()) {
    for (const auto& [k, v] : seconds) r->diagnostics.stage_seconds[k] += v;
    r->diagnostics.total_seconds += seconds["correspond"];
  }
  return r;
}

}  // namespace axxb::calibrate
