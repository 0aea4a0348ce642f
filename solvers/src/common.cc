// Shared pieces of the solvers: pair formation, the one degeneracy check, the translation
// least squares of Eq. 12 and the residual diagnostics.
#include "common.h"

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <sstream>

namespace axxb::solvers {

using lie::Se3d;
using lie::So3d;

std::optional<std::string> DegeneracyOptions::validate() const {
  if (!(min_rotation_angle >= 0) || !(rotation_noise >= 0)) {
    return "min_rotation_angle and rotation_noise must be >= 0";
  }
  return std::nullopt;
}

std::optional<std::string> IterativeOptions::validate() const {
  // A Ceres method as the seed would recurse into itself.
  if (seed_method == Method::kMl || seed_method == Method::kHoraudNonlinear) {
    return "seed_method must be a closed-form method, not '" + std::string(to_string(seed_method)) +
           "'";
  }
  return std::nullopt;
}

std::optional<std::string> MlOptions::validate() const {
  if (!(sigma_rotation >= 0) || !(sigma_translation >= 0) || !std::isfinite(sigma_rotation) ||
      !std::isfinite(sigma_translation)) {
    return "sigma_rotation and sigma_translation must be finite and >= 0 (0: estimate)";
  }
  if (loss != RobustLoss::kNone && !(loss_scale > 0)) return "loss_scale must be positive";
  return std::nullopt;
}

std::optional<std::string> HoraudNonlinearOptions::validate() const {
  if (!(lambda_translation >= 0) || !(lambda_rotation >= 0) ||
      !(lambda_translation + lambda_rotation > 0)) {
    return "the lambdas must be >= 0 and not both 0";
  }
  return std::nullopt;
}

std::optional<std::string> GradientOptions::validate() const {
  if (!(rate > 0) || !(horizon > 0) || !(max_time > 0) || !(tolerance > 0)) {
    return "gradient.rate, gradient.horizon, gradient.max_time and gradient.tolerance must be "
           "positive";
  }
  return std::nullopt;
}

std::optional<std::string> SolveOptions::validate() const {
  const std::pair<const char*, std::optional<std::string>> families[] = {
      {"degeneracy", degeneracy.validate()},
      {"iterative", iterative.validate()},
      {"ml", ml.validate()},
      {"horaud_nonlinear", horaud_nonlinear.validate()},
      {"gradient", gradient.validate()}};
  for (const auto& [family, bad] : families) {
    if (bad) return std::string(family) + ": " + *bad;
  }
  return std::nullopt;
}

namespace detail {

void require_same_size(const std::vector<Se3d>& A, const std::vector<Se3d>& B, const char* method) {
  if (A.size() != B.size()) {
    throw InvalidArgument(std::string(method) + ": " + std::to_string(A.size()) +
                          " hand motions A but " + std::to_string(B.size()) +
                          " eye motions B; they must be paired one to one");
  }
}

AxisAngle axis_angle(const So3d& R) {
  const Eigen::Vector3d w = R.log();
  const double theta = w.norm();
  if (theta == 0) return {Eigen::Vector3d::UnitZ(), 0.0};
  return {w / theta, theta};
}

void add_residual_diagnostics(const std::vector<Se3d>& A, const std::vector<Se3d>& B,
                              HandEyeSolution* out) {
  const Eigen::Matrix3d& R = out->X.rotation();
  const Eigen::Vector3d& t = out->X.translation();
  double rot = 0, tr = 0;
  for (std::size_t i = 0; i < A.size(); ++i) {
    // |R_A R_X - R_X R_B|_F = 2 sqrt(2) sin(theta/2) for residual angle theta: two 3x3
    // products and an asin, no log (this runs inside park-martin's timed path).
    const double f = (A[i].rotation() * R - R * B[i].rotation()).norm();
    const double theta = 2 * std::asin(std::min(1.0, f / (2 * std::sqrt(2.0))));
    rot += theta * theta;
    tr += (A[i].rotation() * t + A[i].translation() - R * B[i].translation() - t).squaredNorm();
  }
  const double n = static_cast<double>(std::max<std::size_t>(A.size(), 1));
  out->diagnostics["rotation_residual_rms"] = std::sqrt(rot / n);
  out->diagnostics["translation_residual_rms"] = std::sqrt(tr / n);
}

Result<HandEyeSolution> finish_with_translation(const std::string& method, const So3d& R_X,
                                                const std::vector<Se3d>& A,
                                                const std::vector<Se3d>& B,
                                                const SolveOptions& options) {
  Result<Eigen::Vector3d> t = translation_least_squares(A, B, R_X.matrix(), options);
  if (!t) return with_context(t.error(), method);
  HandEyeSolution out;
  out.X = Se3d(R_X, *t);
  out.method = method;
  add_residual_diagnostics(A, B, &out);
  return out;
}

Result<HandEyeSolution> seed_solution(Method method, const std::vector<Se3d>& A,
                                      const std::vector<Se3d>& B, const SolveOptions& options) {
  const std::string name = to_string(method), seed_name = to_string(options.iterative.seed_method);
  if (const std::optional<std::string> bad = options.iterative.validate()) {
    throw InvalidArgument(name + ": " + *bad);
  }
  Result<HandEyeSolution> seed = solve_method(options.iterative.seed_method, A, B, options);
  if (!seed) return with_context(seed.error(), name + ": seed " + seed_name + " failed");
  return seed;
}

void note_skipped(int skipped, std::size_t n, double min_angle, HandEyeSolution* out) {
  if (skipped == 0) return;
  std::ostringstream msg;
  msg << "skipped " << skipped << " of " << n << " motions with rotation angle < " << min_angle
      << " rad for the rotation estimate (no usable axis); they still enter the translation";
  out->notes.push_back(msg.str());
}

Result<MotionCheck> check_statistics(const Eigen::Matrix3d& sum_alpha_alpha, double max_angle,
                                     int rotating, std::size_t n, const SolveOptions& options) {
  if (n < 2) {
    return Error{ErrorCode::kTooFewSamples,
                 std::to_string(n) +
                     " motion pair(s): AX = XB needs at least 2 motions with non-parallel "
                     "rotation axes (one pair leaves the rotation of X about its axis and the "
                     "translation of X along it unobservable)"};
  }
  MotionCheck c;
  c.max_angle = max_angle;
  c.rotating_motions = rotating;
  const Eigen::Matrix3d S = sum_alpha_alpha / static_cast<double>(n);
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(S);
  const Eigen::Vector3d ev = es.eigenvalues().cwiseMax(0.0);  // ascending
  c.rms_angle_along = Eigen::Vector3d(std::sqrt(ev(2)), std::sqrt(ev(1)), std::sqrt(ev(0)));
  c.dominant_axis = es.eigenvectors().col(2);
  const double threshold =
      std::max(options.degeneracy.min_rotation_angle, 3 * options.degeneracy.rotation_noise);
  std::ostringstream msg;
  if (c.max_angle < options.degeneracy.min_rotation_angle) {
    msg << "all " << n << " motions are pure translations (largest rotation angle " << c.max_angle
        << " rad < min_rotation_angle " << options.degeneracy.min_rotation_angle
        << "): R_X is determined only by the translations (t_A = R_X t_B) and t_X is not "
           "determined at all; add rotations about two non-parallel axes";
    return Error{ErrorCode::kDegenerateMotion, msg.str()};
  }
  if (c.rms_angle_along(0) < threshold) {
    msg << "too little rotation: RMS rotation angle " << c.rms_angle_along(0) << " rad < "
        << threshold << " (max(min_rotation_angle, 3 rotation_noise)): the rotation axes, and "
        << "with them R_X and t_X, are not determined above the noise";
    return Error{ErrorCode::kDegenerateMotion, msg.str()};
  }
  const double parallel_threshold = std::max(threshold, 1e-6 * c.rms_angle_along(0));
  if (c.rms_angle_along(1) < parallel_threshold) {
    const Eigen::Vector3d& d = c.dominant_axis;
    msg << "all rotation axes are parallel to (" << d(0) << ", " << d(1) << ", " << d(2)
        << ") in the hand frame (rotation spread off that axis " << c.rms_angle_along(1)
        << " rad < " << parallel_threshold
        << "): the rotation of X about this axis and the translation of X along it are "
           "unobservable; add motions about a second, non-parallel axis";
    return Error{ErrorCode::kDegenerateMotion, msg.str()};
  }
  return c;
}

Result<Eigen::Vector3d> solve_translation_normal_equations(const Eigen::Matrix3d& N,
                                                           const Eigen::Vector3d& r,
                                                           const SolveOptions& options) {
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(N);
  const Eigen::Vector3d ev = es.eigenvalues();
  if (!(ev(2) > 0) || !(ev(0) > options.degeneracy.translation_rank_tolerance * ev(2))) {
    const Eigen::Vector3d d = es.eigenvectors().col(0);
    std::ostringstream msg;
    msg << "translation equations (I - R_A) t_X = t_A - R_X t_B are rank deficient "
        << "(eigenvalues " << ev(0) << " / " << ev(2) << "): t_X along (" << d(0) << ", " << d(1)
        << ", " << d(2) << ") in the hand frame is unobservable";
    return Error{ErrorCode::kDegenerateMotion, msg.str()};
  }
  return Eigen::Vector3d(es.eigenvectors() * (es.eigenvectors().transpose() * r).cwiseQuotient(ev));
}

}  // namespace detail

MotionPairs relative_motions(const std::vector<Se3d>& P, const std::vector<Se3d>& Q,
                             PairMode mode) {
  detail::require_same_size(P, Q, "relative_motions");
  MotionPairs out;
  const std::size_t n = P.size();
  if (n < 2) return out;
  if (mode == PairMode::kConsecutive) {
    out.A.reserve(n - 1);
    out.B.reserve(n - 1);
    for (std::size_t i = 0; i + 1 < n; ++i) {
      out.A.push_back(P[i].inverse() * P[i + 1]);
      out.B.push_back(Q[i].inverse() * Q[i + 1]);
    }
  } else {
    out.A.reserve(n * (n - 1) / 2);
    out.B.reserve(n * (n - 1) / 2);
    for (std::size_t i = 0; i < n; ++i) {
      const Se3d Pi = P[i].inverse(), Qi = Q[i].inverse();
      for (std::size_t j = i + 1; j < n; ++j) {
        out.A.push_back(Pi * P[j]);
        out.B.push_back(Qi * Q[j]);
      }
    }
  }
  return out;
}

Result<MotionCheck> check_motions(const std::vector<Se3d>& A, const std::vector<Se3d>& B,
                                  const SolveOptions& options) {
  detail::require_same_size(A, B, "check_motions");
  if (const std::optional<std::string> bad = options.degeneracy.validate()) {
    throw InvalidArgument("check_motions: " + *bad);
  }
  const std::size_t n = A.size();
  Eigen::Matrix3d S = Eigen::Matrix3d::Zero();
  double max_angle = 0;
  int rotating = 0;
  for (const Se3d& a : A) {
    const Eigen::Vector3d w = a.so3().log();
    const double th = w.norm();
    max_angle = std::max(max_angle, th);
    if (th >= options.degeneracy.min_rotation_angle) ++rotating;
    S.noalias() += w * w.transpose();
  }
  return detail::check_statistics(S, max_angle, rotating, n, options);
}

Result<Eigen::Vector3d> translation_least_squares(const std::vector<Se3d>& A,
                                                  const std::vector<Se3d>& B,
                                                  const Eigen::Matrix3d& R_X,
                                                  const SolveOptions& options) {
  detail::require_same_size(A, B, "translation_least_squares");
  // Normal equations of the stacked 3n x 3 system: the 3x3 accumulation needs no heap and the
  // conditioning is that of sum (I - R_A)^T (I - R_A) = sum (2 I - R_A - R_A^T), whose
  // eigenvalues 2 (1 - cos theta) per axis-perpendicular direction are checked below.
  Eigen::Matrix3d N = Eigen::Matrix3d::Zero();
  Eigen::Vector3d r = Eigen::Vector3d::Zero();
  for (std::size_t i = 0; i < A.size(); ++i) {
    const Eigen::Matrix3d C = Eigen::Matrix3d::Identity() - A[i].rotation();
    const Eigen::Vector3d d = A[i].translation() - R_X * B[i].translation();
    N.noalias() += C.transpose() * C;
    r.noalias() += C.transpose() * d;
  }
  return detail::solve_translation_normal_equations(N, r, options);
}

}  // namespace axxb::solvers
