#include "axxb/stats/mean.h"

#include <Eigen/SVD>
#include <cmath>
#include <optional>
#include <sstream>

namespace axxb::stats {

using lie::Se3d;
using lie::So3d;

double smooth_angle_weight(double theta, double start, double end) {
  if (theta <= start) return 1.0;
  if (theta >= end) return 0.0;
  return 0.5 * (1.0 + std::cos(kPi * (theta - start) / (end - start)));
}

namespace {

Error too_spread(const std::string& why) {
  return Error{ErrorCode::kTooSpread,
               why +
                   "; the group mean is not unique for data this spread (use more concentrated "
                   "motions, e.g. a shorter window, or enable smooth weights)"};
}

// log^v of the rotation of a unit quaternion, theta in [0, pi] (as So3::log, docs/math.md 1).
Eigen::Vector3d quaternion_log(Eigen::Quaterniond r) {
  if (r.w() < 0) r.coeffs() = -r.coeffs();
  const double n2 = r.vec().squaredNorm(), w = r.w();
  if (n2 < lie::detail::kTinyThetaSq * w * w) return (2.0 / w) * r.vec();
  const double nv = std::sqrt(n2);
  return (2.0 * std::atan2(nv, w) / nv) * r.vec();
}

// The caller's weight of pose i (1 when no weights are given).
double base_weight(const std::vector<double>& weights, std::size_t i) {
  return weights.empty() ? 1.0 : weights[i];
}

void check_weights(std::size_t n, const std::vector<double>& weights) {
  if (n == 0) throw InvalidArgument("mean_and_covariance: the set of poses is empty");
  if (!weights.empty() && weights.size() != n) {
    throw InvalidArgument("mean_and_covariance: " + std::to_string(weights.size()) +
                          " weights for " + std::to_string(n) + " poses");
  }
  double weight_sum = 0;
  for (double w : weights) {
    if (!(w >= 0) || !std::isfinite(w))
      throw InvalidArgument("mean_and_covariance: weight is negative or not finite");
    weight_sum += w;
  }
  if (!weights.empty() && !(weight_sum > 0))
    throw InvalidArgument("mean_and_covariance: all weights are zero");
}

// The residuals of every pose at the current rotation mean: w[i] = log^v(R^T R_i) and its
// weight wt[i] (the caller's, times the smooth weight when enabled).
struct Residuals {
  std::vector<Eigen::Vector3d> w;
  std::vector<double> wt;
};

// 1. Polar start. Equivariant: polar(sum G^T R_i G) = G^T polar(sum R_i) G (docs/math.md 3).
//    *sigma_min is the smallest singular value of the weighted rotation sum, which the
//    spread gate of an unconverged mean needs.
Result<So3d> polar_start(const std::vector<Se3d>& poses, const std::vector<double>& weights,
                         double* sigma_min) {
  Eigen::Matrix3d S = Eigen::Matrix3d::Zero();
  for (std::size_t i = 0; i < poses.size(); ++i) S += base_weight(weights, i) * poses[i].rotation();
  Eigen::JacobiSVD<Eigen::Matrix3d> svd(S, Eigen::ComputeFullU | Eigen::ComputeFullV);
  if (!(svd.singularValues()(1) > 1e-9 * svd.singularValues()(0))) {
    return too_spread("the rotations sum to a matrix of rank < 2");
  }
  *sigma_min = svd.singularValues()(2);
  return So3d::project(S);
}

// 2. Fixed point on the rotation; weights (if smooth) re-evaluated at every step. On return
//    *res holds the residuals at the returned *R, and out's iteration fields are set.
std::optional<Error> rotation_fixed_point(const std::vector<Se3d>& poses,
                                          const MeanOptions& options,
                                          const std::vector<double>& weights, So3d* R,
                                          Residuals* res, MeanResult* out) {
  const std::size_t n = poses.size();
  std::vector<Eigen::Vector3d>& w = res->w;
  std::vector<double>& wt = res->wt;
  w.resize(n);
  wt.resize(n);
  // The residual rotations R^T R_i are formed as quaternion products q_R^* q_i, with each q_i
  // converted once: Shepperd's conversion of a 3x3 product per sample and iteration was most of
  // the cost of a mean over 1e6 motions. The log is So3::log's formula (atan2, w >= 0).
  std::vector<Eigen::Quaterniond> q(n);
  for (std::size_t i = 0; i < n; ++i) q[i] = poses[i].so3().quaternion();
  const auto evaluate = [&]() {
    const Eigen::Quaterniond qRt = R->quaternion().conjugate();
    Eigen::Vector3d sum = Eigen::Vector3d::Zero();
    double total = 0;
    for (std::size_t i = 0; i < n; ++i) {
      w[i] = quaternion_log(qRt * q[i]);
      wt[i] = base_weight(weights, i);
      if (options.smooth_weights) {
        wt[i] *= smooth_angle_weight(w[i].norm(), options.weight_start, options.weight_end);
      }
      sum += wt[i] * w[i];
      total += wt[i];
    }
    return std::make_pair(sum, total);
  };
  for (;;) {
    const auto [sum, total] = evaluate();
    if (!(total > 0)) return too_spread("every sample lies beyond the smooth-weight cut-off angle");
    const Eigen::Vector3d delta = sum / total;
    out->last_step = delta.norm();
    if (out->converged || out->iterations >= options.max_iterations) break;
    // The converged step is applied too, then the residuals are evaluated once more at the
    // final R: stopping one step early left the two means of a conjugate pair 1e-12 apart.
    out->converged = out->last_step < options.tolerance;
    *R = *R * So3d::exp(delta);
    ++out->iterations;
  }
  return std::nullopt;
}

// An unconverged mean: kTooSpread when the data fail the spread gate with the caller's weights,
// else kNotConverged. With smooth weights, uniform-like data make the iteration wander instead
// of settling on a meaningless point: report the cause (too spread) rather than the symptom.
// The concentration is taken with the caller's weights, because the smooth weights at a
// wandering R select a cap of samples that looks concentrated even for uniform data.
Error not_converged(std::size_t n, const std::vector<double>& weights, double sigma_min,
                    const MeanOptions& options, const MeanResult& out) {
  std::ostringstream msg;
  msg << "rotation mean did not converge in " << options.max_iterations << " iterations (last step "
      << out.last_step << " rad)";
  double base_total = 0, base_sq = 0;
  for (std::size_t i = 0; i < n; ++i) {
    base_total += base_weight(weights, i);
    base_sq += base_weight(weights, i) * base_weight(weights, i);
  }
  const double base_concentration = sigma_min / base_total;
  const double base_gate =
      std::max(options.min_concentration, 2.0 / std::sqrt(base_total * base_total / base_sq));
  if (!out.unique && base_concentration < base_gate) {
    msg << "; rotations too spread: concentration " << base_concentration << " < " << base_gate;
    return too_spread(msg.str());
  }
  return Error{ErrorCode::kNotConverged, msg.str()};
}

// 3. Spread diagnostics (into out) and the uniqueness gate. *total is the sum of the final
//    weights, the covariance's normalization.
std::optional<Error> spread_gate(const std::vector<Se3d>& poses, const Residuals& res,
                                 const std::vector<double>& weights, double sigma_min,
                                 const MeanOptions& options, MeanResult* out, double* total) {
  const std::size_t n = poses.size();
  double total_sq = 0;
  *total = 0;
  Eigen::Matrix3d Sw = Eigen::Matrix3d::Zero();
  for (std::size_t i = 0; i < n; ++i) {
    *total += res.wt[i];
    total_sq += res.wt[i] * res.wt[i];
    Sw += res.wt[i] * poses[i].rotation();
    if (res.wt[i] > 0) out->max_residual_angle = std::max(out->max_residual_angle, res.w[i].norm());
  }
  out->effective_count = *total * *total / total_sq;
  out->concentration = Eigen::JacobiSVD<Eigen::Matrix3d>(Sw / *total).singularValues()(2);
  out->unique = out->max_residual_angle < 0.5 * kPi;
  const double gate = std::max(options.min_concentration, 2.0 / std::sqrt(out->effective_count));
  if (!out->converged && out->last_step >= options.accept_tolerance) {
    return not_converged(n, weights, sigma_min, options, *out);
  }
  if (!out->unique && out->concentration < gate) {
    std::ostringstream msg;
    msg << "rotations too spread: concentration " << out->concentration << " < " << gate
        << " and residual angles up to " << out->max_residual_angle << " rad";
    return too_spread(msg.str());
  }
  if (out->max_residual_angle > 0.9 * kPi) {
    std::ostringstream msg;
    msg << "residual angles reach " << out->max_residual_angle
        << " rad, near pi: log is discontinuous there and noise can move samples across the cut "
           "locus (consider smooth weights)";
    out->warnings.push_back(msg.str());
  }
  return std::nullopt;
}

// 4. Closed-form translation given R (docs/math.md 2): the symmetric part of J^-1 is positive
//    definite for angles < pi, so the weighted sum is invertible. *Jinv receives J_l^-1(w_i),
//    which the covariance reuses.
Eigen::Vector3d mean_translation(const std::vector<Se3d>& poses, const So3d& R,
                                 const Residuals& res, std::vector<Eigen::Matrix3d>* Jinv) {
  const std::size_t n = poses.size();
  const Eigen::Matrix3d Rt = R.matrix().transpose();
  Eigen::Matrix3d Jsum = Eigen::Matrix3d::Zero();
  Eigen::Vector3d rhs = Eigen::Vector3d::Zero();
  Jinv->resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    (*Jinv)[i] = lie::left_jacobian_inverse<double>(res.w[i]);
    if (res.wt[i] == 0) continue;
    Jsum += res.wt[i] * (*Jinv)[i];
    rhs += res.wt[i] * ((*Jinv)[i] * (Rt * poses[i].translation()));
  }
  return R.matrix() * Jsum.partialPivLu().solve(rhs);
}

// 5. Covariance in (omega, v) about the mean (R, t), normalized by the weight sum total.
Matrix6d mean_covariance(const std::vector<Se3d>& poses, const So3d& R, const Eigen::Vector3d& t,
                         const Residuals& res, const std::vector<Eigen::Matrix3d>& Jinv,
                         double total) {
  const Eigen::Matrix3d Rt = R.matrix().transpose();
  Matrix6d C = Matrix6d::Zero();
  for (std::size_t i = 0; i < poses.size(); ++i) {
    if (res.wt[i] == 0) continue;
    Vector6d x;
    x << res.w[i], Jinv[i] * (Rt * (poses[i].translation() - t));
    C.noalias() += res.wt[i] * (x * x.transpose());
  }
  return C / total;
}

}  // namespace

Result<MeanResult> mean_and_covariance(const std::vector<Se3d>& poses, const MeanOptions& options,
                                       const std::vector<double>& weights) {
  check_weights(poses.size(), weights);
  double sigma_min = 0;
  Result<So3d> start = polar_start(poses, weights, &sigma_min);
  if (!start) return start.error();
  So3d R = *start;

  MeanResult out;
  Residuals res;
  if (std::optional<Error> e = rotation_fixed_point(poses, options, weights, &R, &res, &out)) {
    return *e;
  }
  double total = 0;
  if (std::optional<Error> e = spread_gate(poses, res, weights, sigma_min, options, &out, &total)) {
    return *e;
  }
  std::vector<Eigen::Matrix3d> Jinv;
  const Eigen::Vector3d t = mean_translation(poses, R, res, &Jinv);
  out.mean = Se3d(R, t);
  out.covariance = mean_covariance(poses, R, t, res, Jinv, total);
  return out;
}

}  // namespace axxb::stats
