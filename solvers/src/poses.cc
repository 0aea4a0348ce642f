// Solving from absolute poses (solve_poses): the motion pairs of a PairMode, with two methods
// that use the poses themselves.
//
// park-martin on all n(n-1)/2 pairs without forming them. The rotation needs the two logs of
// every pair (O(n^2)); with per-pose quaternions q_i, p_i (hand, eye) the relative rotations
// are q_i^* q_j and p_i^* p_j, 16 multiplications each instead of a 3x3 product and a matrix to
// quaternion conversion. The translation normal equations of Eq. 12 are sums over pairs of terms
// that factor into a pose-i part and a pose-j part, so they are O(n) with prefix sums:
//   sum_{i<j} (I - R_A)^T (I - R_A) = sum (2 I - R_A - R_A^T),  sum_{i<j} R_i^T R_j
//       = sum_j C_j^T R_j with C_j = sum_{i<j} R_i;
//   d_ij = t_A - R_X t_B = R_i^T (t_j - t_i) - R_X S_i^T (u_j - u_i)   (P = (R, t), Q = (S, u)),
//   (I - R_A)^T d_ij = d_ij - R_j^T (t_j - t_i) + R_j^T L_i (u_j - u_i),  L_i = R_i R_X S_i^T.
// A second O(n^2) pass computes the residual diagnostics per pair exactly, as the motion path
// does (3 + 16 multiply-adds per pair after per-pose precomputation). The answer equals
// park_martin(relative_motions(P, Q, kAll)) to rounding (tests/solvers/poses_test.cc).
//
// ml on the absolute poses: the noise model of pose logs is Q_i = W P_i X exp(eta_i),
// eta_i ~ N(0, diag(sigma_r^2 I3, sigma_t^2 I3)) (eye poses noisy, hand poses exact; noise on
// the hand as well is folded into eta to first order). Maximum likelihood minimizes
//   sum_i |Wt r_i|^2,  r_i = log^v(Q_i^-1 W P_i X)  (= -eta_i at the truth),
// over X and W (W = T_world_base, a nuisance parameter), with Ceres on right-perturbation SE(3)
// manifolds. Unlike ml on motions, this is the exact likelihood of the data: n(n-1)/2 pairs of a
// pose log are strongly correlated (every B_ij shares noise with the others of pose i and j),
// which the motion model treats as independent. The covariance of X is the X block of the
// inverse information of (X, W) (ceres::Covariance), i.e. W marginalized; at the truth it is the
// Cramer-Rao bound of the model.
#include <ceres/autodiff_cost_function.h>
#include <ceres/loss_function.h>
#include <ceres/problem.h>
#include <ceres/solver.h>

#include <Eigen/SVD>
#include <algorithm>
#include <cmath>

#include "ceres_support.h"
#include "common.h"

namespace axxb::solvers {

using lie::Se3d;
using lie::So3d;

namespace {

// log^v of a unit quaternion with the So3::log numerics (principal branch, w >= 0).
inline Eigen::Vector3d log_unit(const Eigen::Quaterniond& q) {
  const double s = q.w() < 0 ? -1.0 : 1.0;
  const double w = s * q.w();
  const Eigen::Vector3d v = s * q.vec();
  const double n2 = v.squaredNorm();
  if (n2 < lie::detail::kTinyThetaSq * w * w) return (2 / w) * v;
  const double n = std::sqrt(n2);
  return (2 * std::atan2(n, w) / n) * v;
}

// Rotation angle of a unit quaternion, in [0, pi].
inline double angle_unit(const Eigen::Quaterniond& q) {
  return 2 * std::atan2(q.vec().norm(), std::abs(q.w()));
}

std::vector<Eigen::Quaterniond> quaternions(const std::vector<Se3d>& H) {
  std::vector<Eigen::Quaterniond> q;
  q.reserve(H.size());
  for (const Se3d& h : H) q.push_back(h.so3().quaternion());
  return q;
}

// Pair residual diagnostics ("rotation_residual_rms", "translation_residual_rms" as in
// solvers.h) over the pairs of mode, without forming the motions. Residual of pair (i, j):
// rotation angle of R_A R_X R_B^T R_X^T, whose quaternion is conjugate to y_i z_j with
// y_i = p'_i q_i^*, z_j = q_j p'_j^*, p' = (w_p, R_X v_p) (the eye rotation expressed in the
// hand frame); translation R_A t + t_A - R_X t_B - t = R_i^T a_j - M_i u_j + k_i with
// a_j = R_j t + t_j, M_i = R_X S_i^T, k_i = M_i u_i - R_i^T t_i - t.
void pair_residual_diagnostics(const std::vector<Se3d>& P, const std::vector<Se3d>& Q,
                               PairMode mode, const std::vector<Eigen::Quaterniond>& qP,
                               const std::vector<Eigen::Quaterniond>& qQ, HandEyeSolution* out) {
  const std::size_t n = P.size();
  const Eigen::Matrix3d& R = out->X.rotation();
  const Eigen::Vector3d& t = out->X.translation();
  std::vector<Eigen::Quaterniond> y(n), z(n);
  std::vector<Eigen::Matrix3d> RiT(n), M(n);
  std::vector<Eigen::Vector3d> a(n), k(n);
  for (std::size_t i = 0; i < n; ++i) {
    Eigen::Quaterniond pp = qQ[i];
    pp.vec() = R * qQ[i].vec();
    y[i] = pp * qP[i].conjugate();
    z[i] = qP[i] * pp.conjugate();
    RiT[i] = P[i].rotation().transpose();
    M[i] = R * Q[i].rotation().transpose();
    a[i] = P[i].rotation() * t + P[i].translation();
    k[i] = M[i] * Q[i].translation() - RiT[i] * P[i].translation() - t;
  }
  double rot = 0, tr = 0, count = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const std::size_t j_end = mode == PairMode::kAll ? n : std::min(n, i + 2);
    for (std::size_t j = i + 1; j < j_end; ++j) {
      const double th = angle_unit(y[i] * z[j]);
      rot += th * th;
      tr += (RiT[i] * a[j] - M[i] * Q[j].translation() + k[i]).squaredNorm();
      ++count;
    }
  }
  out->diagnostics["rotation_residual_rms"] = std::sqrt(rot / std::max(count, 1.0));
  out->diagnostics["translation_residual_rms"] = std::sqrt(tr / std::max(count, 1.0));
}

Result<HandEyeSolution> park_martin_all_pairs(const std::vector<Se3d>& P,
                                              const std::vector<Se3d>& Q,
                                              const SolveOptions& options) {
  const std::size_t n = P.size();
  const std::vector<Eigen::Quaterniond> qP = quaternions(P), qQ = quaternions(Q);
  Eigen::Matrix3d S = Eigen::Matrix3d::Zero(), Mab = Eigen::Matrix3d::Zero();
  double max_angle = 0;
  int rotating = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const Eigen::Quaterniond qi = qP[i].conjugate(), pi = qQ[i].conjugate();
    Eigen::Matrix3d Si = Eigen::Matrix3d::Zero(), Mi = Eigen::Matrix3d::Zero();
    for (std::size_t j = i + 1; j < n; ++j) {
      const Eigen::Vector3d alpha = log_unit(qi * qP[j]);
      const Eigen::Vector3d beta = log_unit(pi * qQ[j]);
      const double th = alpha.norm();
      max_angle = std::max(max_angle, th);
      if (th >= options.degeneracy.min_rotation_angle) ++rotating;
      Si.noalias() += alpha * alpha.transpose();
      Mi.noalias() += beta * alpha.transpose();
    }
    S += Si;  // per-row partial sums: n terms of similar size instead of n^2 / 2 (rounding)
    Mab += Mi;
  }
  const std::size_t pairs = n * (n - 1) / 2;
  Result<std::pair<So3d, double>> rot =
      detail::park_martin_rotation(S, Mab, max_angle, rotating, pairs, options);
  if (!rot) return rot.error();
  const So3d& R_X = rot->first;
  const Eigen::Matrix3d& R = R_X.matrix();

  // Translation normal equations by prefix sums (file comment).
  Eigen::Matrix3d sum_RA = Eigen::Matrix3d::Zero();  // sum_{i<j} R_i^T R_j
  Eigen::Vector3d rhs = Eigen::Vector3d::Zero();
  Eigen::Matrix3d C = Eigen::Matrix3d::Zero();   // sum_{i<j} R_i
  Eigen::Matrix3d G = Eigen::Matrix3d::Zero();   // sum_{i<j} L_i
  Eigen::Vector3d T = Eigen::Vector3d::Zero();   // sum_{i<j} t_i
  Eigen::Vector3d H = Eigen::Vector3d::Zero();   // sum_{i<j} L_i u_i
  Eigen::Matrix3d D = Eigen::Matrix3d::Zero();   // sum_{i<j} R_i^T (as a matrix of column sums)
  Eigen::Vector3d Dt = Eigen::Vector3d::Zero();  // sum_{i<j} R_i^T t_i
  Eigen::Matrix3d E = Eigen::Matrix3d::Zero();   // sum_{i<j} S_i^T
  Eigen::Vector3d Eu = Eigen::Vector3d::Zero();  // sum_{i<j} S_i^T u_i
  for (std::size_t j = 0; j < n; ++j) {
    const Eigen::Matrix3d& Rj = P[j].rotation();
    const Eigen::Vector3d& tj = P[j].translation();
    const Eigen::Matrix3d& Sj = Q[j].rotation();
    const Eigen::Vector3d& uj = Q[j].translation();
    const double cj = static_cast<double>(j);  // number of i < j
    sum_RA.noalias() += C.transpose() * Rj;
    // sum_{i<j} d_ij = D t_j - Dt - R (E u_j - Eu)
    const Eigen::Vector3d sum_d = D * tj - Dt - R * (E * uj - Eu);
    // sum_{i<j} R_j^T (t_j - t_i) and sum_{i<j} R_j^T L_i (u_j - u_i)
    rhs += sum_d - Rj.transpose() * (cj * tj - T) + Rj.transpose() * (G * uj - H);
    const Eigen::Matrix3d Lj = Rj * R * Sj.transpose();
    C += Rj;
    G += Lj;
    T += tj;
    H.noalias() += Lj * uj;
    D += Rj.transpose();
    Dt.noalias() += Rj.transpose() * tj;
    E += Sj.transpose();
    Eu.noalias() += Sj.transpose() * uj;
  }
  const Eigen::Matrix3d N =
      2.0 * static_cast<double>(pairs) * Eigen::Matrix3d::Identity() - sum_RA - sum_RA.transpose();
  Result<Eigen::Vector3d> t = detail::solve_translation_normal_equations(N, rhs, options);
  if (!t) return with_context(t.error(), "park-martin");

  HandEyeSolution out;
  out.X = Se3d(R_X, *t);
  out.method = "park-martin";
  pair_residual_diagnostics(P, Q, PairMode::kAll, qP, qQ, &out);
  out.diagnostics["m_singular_value_ratio"] = rot->second;
  return out;
}

struct PoseResidual {
  Se3d P, Q_inv;
  double wr, wt;

  template <typename T>
  bool operator()(const T* x, const T* w, T* residual) const {
    const lie::Se3<T> X = pose<T>(x), W = pose<T>(w);
    const Vector6<T> r = (Q_inv.cast<T>() * W * P.cast<T>() * X).log();
    for (int k = 0; k < 3; ++k) {
      residual[k] = T(wr) * r(k);
      residual[3 + k] = T(wt) * r(3 + k);
    }
    return true;
  }

  template <typename T>
  static lie::Se3<T> pose(const T* x) {
    const Eigen::Map<const Eigen::Quaternion<T>> q(x);
    return lie::Se3<T>(lie::So3<T>::unchecked(q.normalized().toRotationMatrix()),
                       Vector3<T>(x[4], x[5], x[6]));
  }
};

// One Ceres solve of the pose model with weights 1/sr, 1/st from (x, w) in place; the covariance
// of X (W marginalized) into *cov when cov is given.
Result<ceres::Solver::Summary> solve_pose_model(const std::vector<Se3d>& P,
                                                const std::vector<Se3d>& Q,
                                                const SolveOptions& options, double sr, double st,
                                                double* x, double* w, HandEyeSolution* cov) {
  ceres::Problem problem;
  for (std::size_t i = 0; i < P.size(); ++i) {
    auto* f = new PoseResidual{P[i], Q[i].inverse(), 1 / sr, 1 / st};
    problem.AddResidualBlock(new ceres::AutoDiffCostFunction<PoseResidual, 6, 7, 7>(f),
                             ceres_support::ceres_loss(options.ml.loss, options.ml.loss_scale), x,
                             w);
  }
  problem.SetManifold(x, new ceres_support::Se3RightManifold);
  problem.SetManifold(w, new ceres_support::Se3RightManifold);
  ceres::Solver::Summary summary;
  ceres::Solve(ceres_support::solver_options(options.iterative.max_iterations), &problem, &summary);
  Result<bool> ok = ceres_support::check_summary(summary, "ml");
  if (!ok) return ok.error();
  if (cov != nullptr) {
    cov->covariance =
        ceres_support::tangent_covariance(&problem, x, options.ml.loss != RobustLoss::kNone,
                                          "the information matrix of (X, W)", &cov->notes);
  }
  return summary;
}

Result<HandEyeSolution> ml_poses(const std::vector<Se3d>& P, const std::vector<Se3d>& Q,
                                 PairMode mode, const SolveOptions& options) {
  detail::check_ml_options(options);
  // The seed runs the degeneracy check on the motions of the mode.
  Result<HandEyeSolution> seed =
      detail::solve_poses_method(options.iterative.seed_method, P, Q, mode, options);
  if (!seed) {
    return with_context(
        seed.error(),
        "ml: seed " + std::string(to_string(options.iterative.seed_method)) + " failed");
  }
  // W0: chordal mean of Q_i X^-1 P_i^-1 (rotation: SVD projection of the summed matrices).
  const Se3d Xi = seed->X.inverse();
  Eigen::Matrix3d sum_R = Eigen::Matrix3d::Zero();
  Eigen::Vector3d sum_t = Eigen::Vector3d::Zero();
  for (std::size_t i = 0; i < P.size(); ++i) {
    const Se3d Wi = Q[i] * Xi * P[i].inverse();
    sum_R += Wi.rotation();
    sum_t += Wi.translation();
  }
  const Se3d W0(So3d::project(sum_R), sum_t / static_cast<double>(P.size()));

  double x[7], w[7];
  ceres_support::to_parameters(seed->X, x);
  ceres_support::to_parameters(W0, w);
  // Sigmas not given: the seed's residual noise, then the answer's (re-solving once when the
  // weighting moved; SolveOptions::ml.sigma_rotation).
  const bool estimate = detail::estimates_sigmas(options);
  HandEyeSolution out;
  ceres::Solver::Summary summary;
  double sr = 0, st = 0;
  const std::optional<Error> failed = detail::weighted_solve(
      options, seed->X,
      [&](const Se3d& X) {
        return pose_residual_covariance(P, Q, X, options.ml.sigma_rotation,
                                        options.ml.sigma_translation);
      },
      [&](double r, double t, HandEyeSolution* cov) -> std::optional<Error> {
        Result<ceres::Solver::Summary> s = solve_pose_model(P, Q, options, r, t, x, w, cov);
        if (!s) return s.error();
        summary = *s;
        return std::nullopt;
      },
      [&] { return ceres_support::from_parameters(x); }, &sr, &st, &out);
  if (failed) return *failed;

  out.X = ceres_support::from_parameters(x);
  out.method = "ml";
  const Se3d W = ceres_support::from_parameters(w);
  pair_residual_diagnostics(P, Q, mode, quaternions(P), quaternions(Q), &out);
  double pr = 0, pt = 0;
  for (std::size_t i = 0; i < P.size(); ++i) {
    const Vector6d r = (Q[i].inverse() * W * P[i] * out.X).log();
    pr += r.head<3>().squaredNorm();
    pt += r.tail<3>().squaredNorm();
  }
  const double np = static_cast<double>(P.size());
  out.diagnostics["pose_rotation_residual_rms"] = std::sqrt(pr / np);
  out.diagnostics["pose_translation_residual_rms"] = std::sqrt(pt / np);
  out.diagnostics["initial_cost"] = summary.initial_cost;
  out.diagnostics["final_cost"] = summary.final_cost;
  out.diagnostics["iterations"] = static_cast<double>(summary.iterations.size());
  // sqrt(mean |D r|^2) in the sigmas used: ~1 when they fit the residuals.
  out.diagnostics["whitened_rms"] = std::sqrt((pr / (sr * sr) + pt / (st * st)) / (6.0 * np));
  out.diagnostics["sigma_rotation"] = sr;
  out.diagnostics["sigma_translation"] = st;
  out.notes.push_back(
      "pose model Q_i = W P_i X exp(eta_i) (W estimated and marginalized), seeded by " +
      std::string(to_string(options.iterative.seed_method)) +
      (estimate ? "; sigmas estimated from the residuals" : ""));
  return out;
}

}  // namespace

namespace detail {

Result<HandEyeSolution> solve_poses_method(Method method, const std::vector<Se3d>& P,
                                           const std::vector<Se3d>& Q, PairMode mode,
                                           const SolveOptions& options) {
  require_same_size(P, Q, "solve_poses");
  if (method == Method::kParkMartin && mode == PairMode::kAll)
    return park_martin_all_pairs(P, Q, options);
  if (method == Method::kMl) return ml_poses(P, Q, mode, options);
  const MotionPairs m = relative_motions(P, Q, mode);
  return solve_method(method, m.A, m.B, options);
}

}  // namespace detail

Result<HandEyeSolution> solve_poses(Method method, const std::vector<Se3d>& P,
                                    const std::vector<Se3d>& Q, PairMode mode,
                                    const SolveOptions& options) {
  Result<HandEyeSolution> r = detail::solve_poses_method(method, P, Q, mode, options);
  if (!r.ok() || (!options.run_verdict && !options.compute_covariance)) return r;
  HandEyeSolution s = std::move(r).value();
  // The pose model whatever the mode: pairs of one log share pose noise (solvers.h).
  const ResidualCovariance noise = pose_residual_covariance(P, Q, s.X);
  detail::attach_noise(noise, &s);
  if (!options.run_verdict) return s;
  s.verdict = solve_poses_verdict(P, Q, s, noise, options);
  return detail::judged(std::move(s), options);
}

}  // namespace axxb::solvers
