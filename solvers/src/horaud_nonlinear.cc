// Horaud and Dornaika 1995, simultaneous nonlinear form (docs/math.md 13 (h); Ma and Chirikjian's
// review, Section 3.6.1, Eq. 34), with Ceres.
//
// f(q, t) = lambda_1 sum |R(q) t_B - (R_A - I) t_X - t_A|^2 + lambda_2 sum |n_A - R(q) n_B|^2
//           + lambda_3 (1 - q^T q)^2.
// vec(q t_B conj(q)) = R(q) t_B for a unit q. The paper's penalty lambda_3 keeps q near the
// unit sphere; we instead keep q exactly unit with ceres::EigenQuaternionManifold (the
// lambda_3 -> infinity limit), so the third term vanishes. lambda_1 is applied as
// lambda_translation / L^2 with L^2 = mean |t_A|^2, which makes the two terms unit-free and
// comparable (the paper leaves the weights to the user). Axis terms of motions with angle <
// min_rotation_angle are dropped (no axis). Seeded by options.iterative.seed_method.
#include <ceres/autodiff_cost_function.h>
#include <ceres/manifold.h>
#include <ceres/problem.h>
#include <ceres/solver.h>

#include <cmath>
#include <memory>

#include "ceres_support.h"
#include "common.h"

namespace axxb::solvers {

using lie::Se3d;
using lie::So3d;

namespace {

struct Eq34Residual {
  Eigen::Matrix3d RA;
  Eigen::Vector3d tA, tB, nA, nB;
  double wt, wr;

  template <typename T>
  bool operator()(const T* q_xyzw, const T* t_x, T* residual) const {
    const Eigen::Map<const Eigen::Quaternion<T>> q(q_xyzw);
    const Eigen::Map<const Vector3<T>> t(t_x);
    const Matrix3<T> R = q.toRotationMatrix();
    const Matrix3<T> RAm = RA.cast<T>();
    const Vector3<T> et = R * tB.cast<T>() - (RAm - Matrix3<T>::Identity()) * t - tA.cast<T>();
    const Vector3<T> er = nA.cast<T>() - R * nB.cast<T>();
    for (int k = 0; k < 3; ++k) {
      residual[k] = T(wt) * et(k);
      residual[3 + k] = T(wr) * er(k);
    }
    return true;
  }
};

}  // namespace

void detail::check_horaud_nonlinear_options(const SolveOptions& options) {
  if (const std::optional<std::string> bad = options.horaud_nonlinear.validate()) {
    throw InvalidArgument("horaud-nonlinear: " + *bad);
  }
}

Result<HandEyeSolution> detail::horaud_nonlinear_body(const std::vector<Se3d>& A,
                                                      const std::vector<Se3d>& B,
                                                      const SolveOptions& options) {
  Result<HandEyeSolution> seed = detail::seed_solution(Method::kHoraudNonlinear, A, B, options);
  if (!seed) return seed.error();

  double L2 = 0;
  for (const Se3d& a : A) L2 += a.translation().squaredNorm();
  L2 /= static_cast<double>(A.size());
  if (!(L2 > 0)) L2 = 1;  // no translation at all: the translation term is 0 anyway
  const double wt = std::sqrt(options.horaud_nonlinear.lambda_translation / L2);
  const double wr = std::sqrt(options.horaud_nonlinear.lambda_rotation);

  const Eigen::Quaterniond q0 = seed->X.so3().quaternion();
  double q[4] = {q0.x(), q0.y(), q0.z(), q0.w()};
  double t[3] = {seed->X.translation().x(), seed->X.translation().y(), seed->X.translation().z()};
  ceres::Problem problem;
  for (std::size_t i = 0; i < A.size(); ++i) {
    const detail::AxisAngle a = detail::axis_angle(A[i].so3());
    const detail::AxisAngle b = detail::axis_angle(B[i].so3());
    const bool has_axis = a.angle >= options.degeneracy.min_rotation_angle;
    auto* f = new Eq34Residual{A[i].rotation(),
                               A[i].translation(),
                               B[i].translation(),
                               has_axis ? a.axis : Eigen::Vector3d::Zero(),
                               has_axis ? b.axis : Eigen::Vector3d::Zero(),
                               wt,
                               wr};
    problem.AddResidualBlock(new ceres::AutoDiffCostFunction<Eq34Residual, 6, 4, 3>(f), nullptr, q,
                             t);
  }
  problem.SetManifold(q, new ceres::EigenQuaternionManifold);
  ceres::Solver::Summary summary;
  ceres::Solve(ceres_support::solver_options(options.iterative.max_iterations), &problem, &summary);
  Result<bool> ok = ceres_support::check_summary(summary, "horaud-nonlinear");
  if (!ok) return ok.error();

  HandEyeSolution out;
  const Eigen::Quaterniond qx(q[3], q[0], q[1], q[2]);
  out.X = Se3d(So3d::from_quaternion(qx.normalized()), Eigen::Vector3d(t[0], t[1], t[2]));
  out.method = "horaud-nonlinear";
  detail::add_residual_diagnostics(A, B, &out);
  out.diagnostics["initial_cost"] = summary.initial_cost;
  out.diagnostics["final_cost"] = summary.final_cost;
  out.diagnostics["iterations"] = static_cast<double>(summary.iterations.size());
  out.notes.push_back("seeded by " + std::string(to_string(options.iterative.seed_method)));
  return out;
}

}  // namespace axxb::solvers
