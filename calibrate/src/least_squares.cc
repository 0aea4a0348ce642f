// The Levenberg-Marquardt solver of the refinement stages (pipeline.h run_stage): the normal
// equations of the whitened eye residuals accumulated sample by sample, in fixed chunks summed in
// order, so that the answer does not depend on the thread count.
// Why not ceres::Problem: the problem has 13 unknowns and one 6-row block per eye sample. Ceres
// held the dense 6n x 13 Jacobian, its QR and per-block Jacobian buffers (~1.5 KB per eye sample),
// and ceres::Covariance (DENSE_SVD) a second dense copy with its thin U; this solver holds a 13x13
// matrix per chunk, and each iteration is one pass over the samples.
#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <algorithm>
#include <atomic>
#include <cmath>
#include <limits>
#include <sstream>
#include <thread>

#include "pipeline.h"

namespace axxb::calibrate::detail {

int thread_count(const CalibrateOptions& o) {
  if (o.threads > 0) return o.threads;
  return std::max(1, static_cast<int>(std::thread::hardware_concurrency()));
}

void parallel_for(std::size_t n, int threads, const std::function<void(std::size_t)>& fn) {
  const std::size_t workers = std::min<std::size_t>(std::max(threads, 1), n);
  if (workers <= 1) {
    for (std::size_t i = 0; i < n; ++i) fn(i);
    return;
  }
  std::atomic<std::size_t> next{0};
  const auto work = [&] {
    for (std::size_t i = next++; i < n; i = next++) fn(i);
  };
  std::vector<std::thread> pool;
  pool.reserve(workers - 1);
  for (std::size_t w = 1; w < workers; ++w) pool.emplace_back(work);
  work();
  for (std::thread& t : pool) t.join();
}

namespace {

// Samples per chunk of the accumulation: large enough that the per-chunk 13x13 sums and the thread
// hand-off cost nothing next to the chunk's residuals, small enough to balance two threads on the
// shortest logs the pipeline accepts; fixed (never derived from the thread count) so that the
// summation order, hence every bit of the answer, is the same for any thread count.
constexpr std::size_t kChunk = 1024;

// Tolerances (the ones the Ceres stages used): exact data must come back to ~1e-9, and each
// iteration is cheap. A step no larger than kParameterTolerance (|x| + kParameterTolerance), a
// relative cost change no larger than kFunctionTolerance, or a gradient max-norm no larger than
// kGradientTolerance ends the stage as converged.
constexpr double kFunctionTolerance = 1e-14;
constexpr double kGradientTolerance = 1e-16;
constexpr double kParameterTolerance = 1e-12;
// Levenberg-Marquardt damping mu (on the clamped diagonal of H): the start (a nearly pure
// Gauss-Newton step; the stages start near the optimum), the bounds of the diagonal
// (Ceres' min/max_lm_diagonal: no column is left undamped or damped to a standstill), and the
// least ratio of actual to predicted decrease for a step to be taken (Ceres'
// min_relative_decrease).
constexpr double kInitialDamping = 1e-4;
constexpr double kMinDiagonal = 1e-6;
constexpr double kMaxDiagonal = 1e32;
constexpr double kMinRelativeDecrease = 1e-3;
// The covariance is refused as rank deficient when an eigenvalue of H = J^T J is below this
// fraction of the largest: ceres::Covariance's DENSE_SVD test on the singular values of J
// (1e-14), squared. H's eigenvalues resolve only to ~1e-16 of the largest, so in practice this
// is the test that H is positive definite.
constexpr double kMinEigenvalueRatio = 1e-28;

using Matrix13 = Eigen::Matrix<double, 13, 13>;
using Vector13 = Eigen::Matrix<double, 13, 1>;

// cost = 1/2 sum rho(|r_k|^2), g = sum rho' J_k^T r_k, H = sum rho' J_k^T J_k at p.
struct Normal {
  double cost = 0;
  Vector13 g = Vector13::Zero();
  Matrix13 H = Matrix13::Zero();
  bool finite() const { return std::isfinite(cost) && g.allFinite() && H.allFinite(); }
  void add(const Normal& o) {
    cost += o.cost;
    g += o.g;
    H += o.H;
  }
};

struct Stage {
  const HandModel& hand;
  const PoseStream& eye;
  const std::vector<std::size_t>& idx;
  RobustLoss loss;
  const NoiseModel& noise;
  const std::vector<Vector6d>& vel;
  double loss_scale;
  bool with_tau;
  int threads;

  Normal evaluate(const Params& p) const {
    const Se3d X = from_parameters(p.x), W = from_parameters(p.w);
    const std::size_t chunks = (idx.size() + kChunk - 1) / kChunk;
    std::vector<Normal> part(chunks);
    parallel_for(chunks, threads, [&](std::size_t c) {
      Normal& n = part[c];
      Eigen::Matrix<double, 6, 13> J;
      for (std::size_t i = c * kChunk; i < std::min(idx.size(), (c + 1) * kChunk); ++i) {
        const std::size_t k = idx[i];
        const Vector6d r =
            eye_residual(hand, eye.pose[k].inverse(), eye.t[k], noise, vel[i], X, W, p.tau[0], &J);
        // rho' scales both g and H (iteratively reweighted Gauss-Newton: both losses have
        // rho'' <= 0, which Ceres drops the same way).
        const auto [rho, d_rho] = evaluate_loss(loss, loss_scale, r.squaredNorm());
        n.cost += 0.5 * rho;
        n.g.noalias() += d_rho * (J.transpose() * r);
        n.H.noalias() += d_rho * (J.transpose() * J);
      }
    });
    Normal total;
    for (const Normal& n : part) total.add(n);
    if (!with_tau) {  // tau held: its row and column decoupled, its gradient zero
      total.g(12) = 0;
      total.H.row(12).setZero();
      total.H.col(12).setZero();
    }
    return total;
  }
};

// p (+) dx on the blocks' manifolds.
Params plus(const Params& p, const Vector13& dx) {
  Params q = p;
  const Se3RightManifold m;
  m.Plus(p.x, dx.data(), q.x);
  m.Plus(p.w, dx.data() + 6, q.w);
  q.tau[0] = p.tau[0] + dx(12);
  return q;
}

double parameter_norm(const Params& p) {
  double s = p.tau[0] * p.tau[0];
  for (int i = 0; i < 7; ++i) s += p.x[i] * p.x[i] + p.w[i] * p.w[i];
  return std::sqrt(s);
}

// The damped Gauss-Newton step -(H + mu D)^-1 g, D the clamped diagonal of H (tau's 1 when held).
Vector13 damped_step(const Normal& n, double mu, bool with_tau) {
  Matrix13 A = n.H;
  for (int i = 0; i < 13; ++i) A(i, i) += mu * std::clamp(n.H(i, i), kMinDiagonal, kMaxDiagonal);
  if (!with_tau) A(12, 12) = 1;
  Vector13 dx = -A.ldlt().solve(n.g);
  if (!with_tau) dx(12) = 0;
  return dx;
}

std::string format(const char* what, double value, const char* test, double tol) {
  std::ostringstream s;
  s << what << ": " << value << " " << test << " " << tol << ".";
  return s.str();
}

// A taken step that decreased the cost this many times more than the quadratic model predicted
// is extended: the model's curvature along it is too high. Seen with a 1 kHz hand log, where the
// noise weights change within each 1 ms hand segment: every step fell 1.77x below the model and
// shortened tau's step by only 0.76, so the stages took 40 + 36 iterations (7 + 3 at 200 Hz,
// where the ratio stays near 1.1 and nothing changes).
constexpr double kExtrapolationRatio = 1.5;
// The longest extension, in multiples of the step (doubling: 2, 4, 8).
constexpr double kMaxExtrapolation = 8;

// Doubles the step dx from p while the cost keeps falling (up to kMaxExtrapolation dx); *q, *cand
// hold the step taken (p + dx on entry) and its normal equations.
void extrapolate(const Stage& st, const Params& p, const Vector13& dx, Params* q, Normal* cand) {
  for (double alpha = 2; alpha <= kMaxExtrapolation; alpha *= 2) {
    const Params longer = plus(p, alpha * dx);
    Normal n = st.evaluate(longer);
    if (!n.finite() || !(n.cost < cand->cost)) return;
    *q = longer;
    *cand = std::move(n);
  }
}

// Levenberg-Marquardt from *p (Nielsen's damping update); fills the summary fields of out and
// returns the normal equations at the final *p.
Normal minimize(const Stage& st, int max_iterations, Params* p, StageOutput* out) {
  Normal cur = st.evaluate(*p);
  out->info.initial_cost = out->info.final_cost = cur.cost;
  if (!cur.finite()) {
    out->info.termination = "Residual and Jacobian evaluation failed at the start.";
    return cur;
  }
  out->solver_ok = true;
  double mu = kInitialDamping, nu = 2;
  int it = 0;
  for (;; ++it) {
    if (cur.g.lpNorm<Eigen::Infinity>() <= kGradientTolerance) {
      out->info.converged = true;
      out->info.termination = format("Gradient tolerance reached. Gradient max norm",
                                     cur.g.lpNorm<Eigen::Infinity>(), "<=", kGradientTolerance);
      break;
    }
    if (it >= max_iterations) {
      out->info.termination = "Maximum number of iterations reached.";
      break;
    }
    const Vector13 dx = damped_step(cur, mu, st.with_tau);
    const double x_norm = parameter_norm(*p);
    if (dx.norm() <= kParameterTolerance * (x_norm + kParameterTolerance)) {
      out->info.converged = true;
      out->info.termination =
          format("Parameter tolerance reached. Relative step_norm",
                 dx.norm() / (x_norm + kParameterTolerance), "<=", kParameterTolerance);
      break;
    }
    // A step whose predicted decrease is below the function tolerance cannot pass it (the
    // actual change is then rounding: such steps were rejected one after another, up to 5 passes).
    const double predicted = -(cur.g.dot(dx) + 0.5 * dx.dot(cur.H * dx));
    if (predicted <= kFunctionTolerance * cur.cost) {
      out->info.converged = true;
      out->info.termination = format("Function tolerance reached. Predicted |cost_change|/cost",
                                     predicted / cur.cost, "<=", kFunctionTolerance);
      break;
    }
    Params q = plus(*p, dx);
    Normal cand = st.evaluate(q);
    const double ratio = predicted > 0 ? (cur.cost - cand.cost) / predicted : -1;
    if (!cand.finite() || !(ratio > kMinRelativeDecrease)) {
      mu *= nu;
      nu *= 2;
      continue;
    }
    if (ratio > kExtrapolationRatio) extrapolate(st, *p, dx, &q, &cand);
    *p = q;
    const double actual = cur.cost - cand.cost;
    const double relative = std::abs(actual) / cur.cost;
    cur = cand;
    mu *= std::max(1.0 / 3.0, 1 - std::pow(2 * ratio - 1, 3));
    nu = 2;
    if (relative <= kFunctionTolerance) {
      ++it;
      out->info.converged = true;
      out->info.termination = format("Function tolerance reached. |cost_change|/cost", relative,
                                     "<=", kFunctionTolerance);
      break;
    }
  }
  out->info.iterations = it;
  out->info.final_cost = cur.cost;
  return cur;
}

// The covariances of X and W, the 6x6 blocks of H^-1 (tau's row and column left out when held).
void covariances(const Normal& n, bool with_tau, StageOutput* out) {
  const int m = with_tau ? 13 : 12;
  const Eigen::MatrixXd H = n.H.topLeftCorner(m, m);
  const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(H);
  if (es.info() != Eigen::Success) return;
  const Eigen::VectorXd ev = es.eigenvalues();
  if (!(ev.maxCoeff() > 0) || !(ev.minCoeff() > 0) ||
      ev.minCoeff() / ev.maxCoeff() < kMinEigenvalueRatio) {
    return;
  }
  const Eigen::MatrixXd C =
      es.eigenvectors() * ev.cwiseInverse().asDiagonal() * es.eigenvectors().transpose();
  out->cov_X = Matrix6d(C.topLeftCorner<6, 6>());
  out->cov_W = Matrix6d(C.block<6, 6>(6, 6));
}

}  // namespace

StageOutput run_stage(const std::string& name, const HandModel& hand, const PoseStream& eye,
                      const std::vector<std::size_t>& idx, RobustLoss loss, const NoiseModel& noise,
                      const std::vector<Vector6d>& vel, const CalibrateOptions& o, Params* p,
                      bool covariance) {
  StageOutput out;
  out.info.name = name;
  out.info.loss = to_string(loss);
  out.info.residual_blocks = idx.size();
  out.info.sigma_rotation = noise.total_sigma_r();
  out.info.sigma_translation = noise.total_sigma_t();
  const Stage st{hand,           eye, idx, loss, noise, vel, o.loss_scale, o.refine_time_offset,
                 thread_count(o)};
  const Normal n = minimize(st, o.max_iterations, p, &out);
  if (out.solver_ok && covariance) covariances(n, o.refine_time_offset, &out);
  return out;
}

}  // namespace axxb::calibrate::detail
