// Ackerman, Cheng, Boctor and Chirikjian 2014, "Online ultrasound sensor calibration using
// gradient descent on the Euclidean group" (ICRA; ref. [37] of Ma and Chirikjian's review,
// Section 3.7, Eqs. 42-46), as a gradient flow integrated with SUNDIALS CVODE.
//
// Why a flow: Eq. 44 with the velocity of Eq. 45 is an explicit Euler step of
// dX/dt = -X hat(alpha grad C(X)). CVODE (BDF, dense Newton) integrates it with error control,
// so there is no step size to tune and the stiff late phase (small gradient, slow directions)
// costs few steps. The state is the chart xi of X = X_0 exp(xi); X_0 is re-anchored whenever
// |xi| exceeds 0.5 so that J_r^-1(xi) stays far from its singularity at |omega| = 2 pi.
// CVODE's messages are captured into the returned Error, never printed.

#include <cmath>
#include <cstdlib>
#include <memory>
#include <sstream>
#include <type_traits>

#include "common.h"
#include "sundials_raii.h"

namespace axxb::solvers {

using lie::Se3d;
using lie::So3d;

namespace {

using Matrix16d = Eigen::Matrix<double, 16, 16>;

struct GradientAndCost {
  Vector6d grad;
  double cost;
};

// C(X) = (1/n) sum_i |A_i X - X B_i|_F^2 is a quadratic form in x = vec(X) (column stacking):
// vec(A X - X B) = K_i x with K_i = I4 (x) A_i - B_i^T (x) I4, so C = x^T Q x / n with
// Q = sum_i K_i^T K_i (16x16, accumulated once per pair). Then every right-hand side costs one
// 16x16 product instead of a pass over the pairs, which keeps the online flow O(n) overall.
// The gradient: d/dt C(X exp(t E)) = 2 <G, E> with G = X^T unvec(Q x) / n, since
// vec(A^T D - D B^T) = K^T vec(D).
Matrix16d pair_quadratic_form(const Se3d& A, const Se3d& B) {
  const Eigen::Matrix4d Am = A.matrix(), Bm = B.matrix();
  Matrix16d K = Matrix16d::Zero();
  for (int j = 0; j < 4; ++j) K.block<4, 4>(4 * j, 4 * j) = Am;  // I4 (x) A
  for (int i = 0; i < 4; ++i)
    for (int j = 0; j < 4; ++j)
      K.block<4, 4>(4 * i, 4 * j) -= Bm(j, i) * Eigen::Matrix4d::Identity();
  return K.transpose() * K;
}

GradientAndCost gradient_and_cost(const Matrix16d& Q, std::size_t n, const Se3d& X) {
  const Eigen::Matrix4d Xm = X.matrix();
  const Eigen::Map<const Eigen::Matrix<double, 16, 1>> x(Xm.data());
  const Eigen::Matrix<double, 16, 1> y = Q * x;
  const double dn = static_cast<double>(std::max<std::size_t>(n, 1));
  const Eigen::Matrix4d G = Xm.transpose() * Eigen::Map<const Eigen::Matrix4d>(y.data()) / dn;
  GradientAndCost out;
  // 2 <G, E_k>: 4 vee(skew(G_3x3)) for rotations, 2 G_(0:3,3) for translations.
  out.grad << 4 * lie::vee_of_skew_part<double>(Eigen::Matrix3d(G.topLeftCorner<3, 3>())),
      2 * G.topRightCorner<3, 1>();
  out.cost = x.dot(y) / dn;
  return out;
}

using sundials::CvodePtr;
using sundials::LinSolPtr;
using sundials::MatrixPtr;
using sundials::NVectorPtr;
using sundials::SunContext;

struct FlowData {
  const Matrix16d* Q;
  std::size_t n;
  Se3d anchor;
  double alpha;
  std::string handler_message;
};

// dxi/dt = J_r^-1(xi) (-alpha grad C(anchor exp(xi))). Never unwinds through C (STYLE.md).
extern "C" int gradient_flow_rhs(sunrealtype, N_Vector y, N_Vector ydot, void* user) {
  try {
    const FlowData* d = static_cast<const FlowData*>(user);
    const Vector6d xi = Eigen::Map<const Vector6d>(N_VGetArrayPointer(y));
    const GradientAndCost g = gradient_and_cost(*d->Q, d->n, d->anchor * Se3d::exp(xi));
    const Vector6d dxi = lie::se3_right_jacobian_inverse<double>(xi) * (-d->alpha * g.grad);
    if (!dxi.allFinite()) return -1;
    Eigen::Map<Vector6d>(N_VGetArrayPointer(ydot)) = dxi;
    return 0;
  } catch (...) {
    return -1;
  }
}

extern "C" void gradient_flow_error_handler(int, const char* module, const char* function,
                                            char* msg, void* user) {
  try {
    static_cast<FlowData*>(user)->handler_message =
        std::string(module) + "/" + function + ": " + msg;
  } catch (...) {
  }
}

Error cvode_error(const char* call, int flag, const FlowData& data) {
  char* name = CVodeGetReturnFlagName(flag);
  std::ostringstream msg;
  msg << "gradient: CVODE " << call << " failed with " << (name ? name : "unknown") << " (" << flag
      << ")";
  std::free(name);
  if (!data.handler_message.empty()) msg << ": " << data.handler_message;
  return Error{ErrorCode::kSolverFailure, msg.str()};
}

}  // namespace

OnlineCalibrator::OnlineCalibrator(const SolveOptions& options)
    : options_(options),
      X_(options.gradient.initial_guess.value_or(Se3d())),
      Q_(Matrix16d::Zero()) {
  if (const std::optional<std::string> bad = options.gradient.validate()) {
    throw InvalidArgument("OnlineCalibrator: " + *bad);
  }
}

double OnlineCalibrator::gradient_norm() const {
  if (n_ == 0) return 0;
  return gradient_and_cost(Q_, n_, X_).grad.norm();
}

double OnlineCalibrator::cost() const {
  if (n_ == 0) return 0;
  return gradient_and_cost(Q_, n_, X_).cost;
}

Result<lie::Se3d> OnlineCalibrator::add(const Se3d& A, const Se3d& B) {
  Q_ += pair_quadratic_form(A, B);
  ++n_;
  Result<double> moved = integrate(options_.gradient.horizon);
  if (!moved) return moved.error();
  return X_;
}

Result<lie::Se3d> OnlineCalibrator::converge() {
  if (n_ == 0) {
    return Error{ErrorCode::kTooFewSamples, "gradient: no motion pairs to converge on"};
  }
  double h = options_.gradient.horizon;
  double last_move = 0;
  while (time_ < options_.gradient.max_time) {
    Result<double> moved = integrate(h);
    if (!moved) return moved.error();
    last_move = *moved;
    if (last_move < options_.gradient.tolerance && gradient_norm() < options_.gradient.tolerance) {
      return X_;
    }
    h *= 2;
  }
  std::ostringstream msg;
  msg << "gradient: not converged after pseudo-time " << time_ << " (last segment moved X by "
      << last_move << ", |grad C| = " << gradient_norm() << "); raise gradient_rate or "
      << "gradient_max_time, or start closer";
  return Error{ErrorCode::kNotConverged, msg.str()};
}

Result<double> OnlineCalibrator::integrate(double duration) {
  SunContext sun;
  FlowData data{&Q_, n_, X_, options_.gradient.rate, {}};
  if (!sun.ctx) return Error{ErrorCode::kSolverFailure, "gradient: SUNContext_Create failed"};
  NVectorPtr y(N_VNew_Serial(6, sun.ctx));
  if (!y) return Error{ErrorCode::kSolverFailure, "gradient: N_VNew_Serial failed"};
  N_VConst(0.0, y.get());
  CvodePtr mem(CVodeCreate(CV_BDF, sun.ctx));
  if (!mem) return Error{ErrorCode::kSolverFailure, "gradient: CVodeCreate failed"};
  void* cv = mem.get();
  int flag = CVodeSetErrHandlerFn(cv, gradient_flow_error_handler, &data);
  if (flag == CV_SUCCESS) flag = CVodeInit(cv, gradient_flow_rhs, 0.0, y.get());
  if (flag != CV_SUCCESS) return cvode_error("CVodeInit", flag, data);
  // Tolerances on xi: absolute 1e-14 lets the flow settle to rounding level (the tests ask
  // 1e-9 on exact data); relative 1e-10 controls the transient.
  flag = CVodeSStolerances(cv, 1e-10, 1e-14);
  if (flag == CV_SUCCESS) flag = CVodeSetUserData(cv, &data);
  MatrixPtr J(SUNDenseMatrix(6, 6, sun.ctx));
  LinSolPtr ls(J ? SUNLinSol_Dense(y.get(), J.get(), sun.ctx) : nullptr);
  if (!ls) return Error{ErrorCode::kSolverFailure, "gradient: dense linear solver failed"};
  if (flag == CV_SUCCESS) flag = CVodeSetLinearSolver(cv, ls.get(), J.get());
  if (flag == CV_SUCCESS) flag = CVodeSetMaxNumSteps(cv, 100000);
  if (flag == CV_SUCCESS) flag = CVodeSetStopTime(cv, duration);
  if (flag != CV_SUCCESS) return cvode_error("setup", flag, data);
  double t = 0, moved = 0;
  while (t < duration) {
    flag = CVode(cv, duration, y.get(), &t, CV_ONE_STEP);
    if (flag < 0) return cvode_error("CVode", flag, data);
    const Vector6d xi = Eigen::Map<const Vector6d>(N_VGetArrayPointer(y.get()));
    if (xi.norm() > 0.5 || t >= duration) {
      data.anchor = data.anchor * Se3d::exp(xi);
      moved += xi.norm();
      if (t < duration) {
        N_VConst(0.0, y.get());
        flag = CVodeReInit(cv, t, y.get());
        if (flag != CV_SUCCESS) return cvode_error("CVodeReInit", flag, data);
      }
    }
  }
  X_ = Se3d(So3d::project(data.anchor.rotation()), data.anchor.translation());
  time_ += duration;
  return moved;
}

Result<HandEyeSolution> detail::gradient_body(const std::vector<Se3d>& A,
                                              const std::vector<Se3d>& B,
                                              const SolveOptions& options) {
  OnlineCalibrator cal(options);
  for (std::size_t i = 0; i < A.size(); ++i) {
    Result<Se3d> x = cal.add(A[i], B[i]);
    if (!x) return x.error();
  }
  Result<Se3d> x = cal.converge();
  if (!x) return x.error();
  HandEyeSolution out;
  out.X = *x;
  out.method = "gradient";
  detail::add_residual_diagnostics(A, B, &out);
  out.diagnostics["pseudo_time"] = cal.time();
  out.diagnostics["gradient_norm"] = cal.gradient_norm();
  out.diagnostics["cost"] = cal.cost();
  out.notes.push_back(options.gradient.initial_guess ? "started from the given initial guess"
                                                     : "started from the identity");
  return out;
}

}  // namespace axxb::solvers
