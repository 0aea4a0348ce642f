// Heller, Henrion and Pajdla 2014, "Hand-eye and robot-world calibration by global polynomial
// optimization", ICRA (docs/math.md 13 (i); Ma and Chirikjian's review, Section 3.6.2, Eqs. 35-38):
// X globally optimal in the L2 sense of Eq. 35, with no initial guess, through a convex (LMI)
// relaxation solved by CSDP, with a certificate.
//
// Formulation. For 4x4 matrices, |A_i X - X B_i|_F^2 = |R_A R - R R_B|_F^2 +
// |R_A t + t_A - R t_B - t|^2 (the bottom rows cancel), so Eq. 35's cost is, with r = vec(R_X)
// (column stacking) and t = t_X,
//   f(r, t) = (1/n) sum_i |K_i r|^2 + |(R_A - I) t - (t_B^T (x) I3) r + t_A|^2 / L^2,
//   K_i = I3 (x) R_A - R_B^T (x) I3,
// a quadratic form z^T Q z in z = (r, t, 1). The 1/n and the length scale L
// (detail::global_length_scale: translations measured in units of the RMS motion translation)
// change neither the minimizer's rotation for exact data nor its equivariance; they keep the
// two terms comparable and CSDP's tolerances meaningful. For fixed r the cost is a convex
// quadratic in t, minimized in closed form (Schur complement of Q_tt = (1/n) sum (R_A - I)^T
// (R_A - I), i.e. the Eq. 12 least squares), which leaves a 10x10 form f(r) = y^T M y in
// y = (r, 1). Eq. 36 parametrizes R_X = (u, v, u x v) with u^T u = v^T v = 1, u^T v = 0; here
// all nine entries are unknowns with the equivalent quadratic constraints
//   R^T R = I (6), R R^T = I (5: its trace is implied by R^T R = I),
//   c_0 x c_1 = c_2, c_1 x c_2 = c_0, c_2 x c_0 = c_1 (9; columns c_j, homogenized by y_10),
//   y_10^2 = 1,
// all linear in Y = y y^T. The R R^T and the three cross products are redundant for the
// non-convex problem but tighten the relaxation (Briales and Gonzalez-Jimenez 2017; Giamou et
// al. 2019, "Certifiably globally optimal extrinsic calibration from per-sensor egomotion", who
// show it tight for hand-eye in practice). Eq. 37 (quaternion) and Eq. 38 (dual quaternion) are
// the other parametrizations Heller et al. relax; they need a moment order of at least 2 (the
// cost is quartic in q), whereas the rotation-matrix form is quadratic, so its order-1 (Shor)
// relaxation is the cheapest LMI relaxation of Eq. 35: one 10x10 PSD matrix, 21 equalities:
//   min tr(M Y)  s.t.  tr(A_k Y) = b_k,  Y >= 0.
//
// Certificate. When the relaxation is tight its solution is Y* = y* y*^T (rank 1) and
// tr(M Y*) is the global minimum. Reported: the eigenvalues lambda_1 >= lambda_2 of Y and
// their ratio (rank test, threshold kTightRankRatio), CSDP's primal and dual objectives and
// relative gap. The dual objective is a lower bound on the global minimum for any data, so
// cost(X returned) - lower bound bounds how far X is from the global optimum
// ("optimality_gap_bound"), whether or not the rank test passes. The bound holds up to CSDP's
// dual infeasibility (~1e-8 relative): measured values are -4e-9 to -8e-8 on exact and noisy
// data, i.e. the returned X's cost equals the lower bound to that accuracy.
//
// Recovery. y from the leading eigenvector (scaled so y_10 = 1), R_X the SO(3) projection of
// its reshape, then a few Newton steps of f on SO(3) (R exp(w), exact Hessian) from there: the
// SDP solution is accurate only to CSDP's tolerance (~1e-8 relative), and the Newton steps
// reach the minimizer of the same cost to rounding; the certificate bounds the cost of the
// point they reach. t_X from the closed form (Eq. 12 least squares).
//
// Not tight (lambda_2 / lambda_1 > kTightRankRatio): the method refuses, never returning the
// projection of a high-rank Y, and the message gives relaxation_tight = 0, the eigenvalues, the
// recovered X's cost and the lower bound. Two cases:
//  * the recovered X's cost is within kCertifiedGap of the lower bound: the relaxation's value
//    is the global minimum but its solution is a mixture of several global minimizers (seen:
//    two half-turns about orthogonal axes without translation, where R_X n_B = +-n_A gives four
//    exact rotations and Y has four equal eigenvalues): kAmbiguous, X is not determined;
//  * otherwise the relaxation is not tight in value: kSolverFailure.
// A rank-1 Y whose rounded X misses the bound by more than kCertifiedGap (CSDP stopped early)
// is refused with kSolverFailure too: a returned X is always certified.
// Hence every returned X has relaxation_tight = 1 (kept as a diagnostic for the JSON reader).
#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <cmath>
#include <sstream>

#include "common.h"
#include "csdp_problem.h"

namespace axxb::solvers {

using lie::Se3d;
using lie::So3d;

namespace {

using Matrix10d = Eigen::Matrix<double, 10, 10>;
using Vector10d = Eigen::Matrix<double, 10, 1>;
using Matrix9d = Eigen::Matrix<double, 9, 9>;
using Vector9d = Eigen::Matrix<double, 9, 1>;
using Matrix13d = Eigen::Matrix<double, 13, 13>;

// Measured with CSDP's default tolerances on random X: lambda_2 / lambda_1 = 1.3e-11 to 3e-10
// for 10-100 motions with noise up to 0.05 rad, at most 1.2e-7 for 2-10 motions with noise up
// to 1 rad and 2e-6 at 3 rad (the interior-point iterate's distance to the rank-1 face scales
// with its duality gap); a mixture of distinct rotations (several global minima, e.g. two
// half-turns about orthogonal axes without translation) gives O(0.1-1).
constexpr double kTightRankRatio = 1e-5;
// Absolute, in the units of the cost (O(1) per pair, see the file comment): CSDP's relative
// gap tolerance 1e-8 times (1 + |objective|) ~ 1e-8, with a margin.
constexpr double kCertifiedGap = 1e-6;

// Index of the homogenizing coordinate in y and Y.
constexpr int kH = 9;

struct Reduced {
  Matrix10d M;  // f(r) = y^T M y, y = (r, 1)
};

Result<Reduced> reduced_cost(const std::vector<Se3d>& A, const std::vector<Se3d>& B, double L,
                             const SolveOptions& options) {
  Matrix13d Q = Matrix13d::Zero();
  const Eigen::Matrix3d I = Eigen::Matrix3d::Identity();
  for (std::size_t i = 0; i < A.size(); ++i) {
    const Eigen::Matrix3d& RA = A[i].rotation();
    const Eigen::Matrix3d& RB = B[i].rotation();
    const Eigen::Vector3d tA = A[i].translation() / L;
    const Eigen::Vector3d tB = B[i].translation() / L;
    Eigen::Matrix<double, 12, 13> G = Eigen::Matrix<double, 12, 13>::Zero();
    // vec(R_A R) = (I (x) R_A) r: block (c, c) is R_A; vec(R R_B) = (R_B^T (x) I) r: block
    // (c, d) is R_B(d, c) I.
    for (int c = 0; c < 3; ++c) {
      G.block<3, 3>(3 * c, 3 * c) += RA;
      for (int d = 0; d < 3; ++d) G.block<3, 3>(3 * c, 3 * d) -= RB(d, c) * I;
      // vec(R t_B) = (t_B^T (x) I) r
      G.block<3, 3>(9, 3 * c) = -tB(c) * I;
    }
    G.block<3, 3>(9, 9) = RA - I;
    G.block<3, 1>(9, 12) = tA;
    Q.noalias() += G.transpose() * G;
  }
  Q /= static_cast<double>(A.size());
  const Eigen::Matrix3d Qtt = Q.block<3, 3>(9, 9);
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> et(Qtt);
  const Eigen::Vector3d ev = et.eigenvalues();
  if (!(ev(2) > 0) || !(ev(0) > options.degeneracy.translation_rank_tolerance * ev(2))) {
    const Eigen::Vector3d d = et.eigenvectors().col(0);
    std::ostringstream msg;
    msg << "heller-global: translation equations rank deficient (eigenvalues of "
           "sum (I - R_A)^T (I - R_A): "
        << ev(0) << " / " << ev(2) << "): t_X along (" << d(0) << ", " << d(1) << ", " << d(2)
        << ") in the hand frame is unobservable";
    return Error{ErrorCode::kDegenerateMotion, msg.str()};
  }
  // y = (r, 1) takes rows/columns 0..8 and 12 of Q.
  Eigen::Matrix<double, 10, 13> P = Eigen::Matrix<double, 10, 13>::Zero();
  for (int k = 0; k < 9; ++k) P(k, k) = 1;
  P(kH, 12) = 1;
  const Matrix10d Qyy = P * Q * P.transpose();
  const Eigen::Matrix<double, 10, 3> Qyt = P * Q.block<13, 3>(0, 9);
  const Eigen::Matrix3d Qtt_inv =
      et.eigenvectors() * ev.cwiseInverse().asDiagonal() * et.eigenvectors().transpose();
  Matrix10d M = Qyy - Qyt * Qtt_inv * Qyt.transpose();
  Reduced out;
  out.M = 0.5 * (M + M.transpose());
  return out;
}

Vector10d lifted(const Eigen::Matrix3d& R) {
  Vector10d y;
  y.head<9>() = Eigen::Map<const Vector9d>(R.data());
  y(kH) = 1;
  return y;
}

double cost(const Matrix10d& M, const Eigen::Matrix3d& R) {
  const Vector10d y = lifted(R);
  return y.dot(M * y);
}

// The 21 equalities of the file comment, in Y = y y^T (one 10x10 block).
void add_rotation_constraints(detail::SdpProblem* sdp) {
  // Columns c_j = r(3j .. 3j+2): c_j . c_k = delta_jk.
  for (int j = 0; j < 3; ++j) {
    for (int k = j; k < 3; ++k) {
      const int c = sdp->add_constraint(j == k ? 1.0 : 0.0);
      for (int m = 0; m < 3; ++m) sdp->add_constraint_term(c, 0, 3 * j + m, 3 * k + m, 1.0);
    }
  }
  // Rows rho_i = (r(i), r(3+i), r(6+i)): rho_i . rho_l = delta_il, without (2, 2): the sum of
  // the three diagonal row constraints equals that of the column ones (both are tr(R^T R) = 3),
  // and linearly dependent constraints make CSDP's Schur complement matrix singular.
  for (int i = 0; i < 3; ++i) {
    for (int l = i; l < 3; ++l) {
      if (i == 2 && l == 2) continue;
      const int c = sdp->add_constraint(i == l ? 1.0 : 0.0);
      for (int m = 0; m < 3; ++m) sdp->add_constraint_term(c, 0, 3 * m + i, 3 * m + l, 1.0);
    }
  }
  // Right-handedness: c_a x c_b = c_c for (a, b, c) cyclic, each component p:
  // c_a(p1) c_b(p2) - c_a(p2) c_b(p1) - c_c(p) y_10 = 0 with (p1, p2) = (p+1, p+2) mod 3.
  const int cyc[3][3] = {{0, 1, 2}, {1, 2, 0}, {2, 0, 1}};
  for (const auto& abc : cyc) {
    const int a = abc[0], b = abc[1], cc = abc[2];
    for (int p = 0; p < 3; ++p) {
      const int p1 = (p + 1) % 3, p2 = (p + 2) % 3;
      const int c = sdp->add_constraint(0.0);
      sdp->add_constraint_term(c, 0, 3 * a + p1, 3 * b + p2, 1.0);
      sdp->add_constraint_term(c, 0, 3 * a + p2, 3 * b + p1, -1.0);
      sdp->add_constraint_term(c, 0, 3 * cc + p, kH, -1.0);
    }
  }
  const int c = sdp->add_constraint(1.0);  // y_10^2 = 1
  sdp->add_constraint_term(c, 0, kH, kH, 1.0);
}

// Newton's method for f(R exp(w)) on SO(3). With g~ = M_rr r + m (unvec: G), J = [vec(R
// hat(e_k))], S = G^T R: gradient 2 J^T g~, Hessian 2 (J^T M_rr J + sym(S) - tr(S) I) (from
// exp(W) = I + W + W^2/2 + ..., W^2 = w w^T - |w|^2 I). A step is taken when it lowers f, or,
// once f no longer resolves the decrease (it changes by the square of the rotation error, so a
// 1e-8 error is invisible against the rounding of f ~ 1e-16), when it lowers |gradient|, which
// is linear in the error and keeps converging to rounding. Stops at a Hessian that is not
// positive definite (not a strict local minimum: the rounded SDP point is kept).
struct Newton {
  Eigen::Vector3d g;
  Eigen::Matrix3d H;
};

Newton newton_terms(const Matrix10d& M, const Eigen::Matrix3d& Rm) {
  const Matrix9d Mrr = M.topLeftCorner<9, 9>();
  const Vector9d gt = Mrr * Eigen::Map<const Vector9d>(Rm.data()) + M.block<9, 1>(0, kH);
  const Eigen::Matrix3d G = Eigen::Map<const Eigen::Matrix3d>(gt.data());
  Eigen::Matrix<double, 9, 3> J;
  for (int k = 0; k < 3; ++k) {
    const Eigen::Matrix3d D = Rm * lie::hat<double>(Eigen::Vector3d::Unit(k));
    J.col(k) = Eigen::Map<const Vector9d>(D.data());
  }
  const Eigen::Matrix3d S = G.transpose() * Rm;
  Newton t;
  t.g = 2 * J.transpose() * gt;
  t.H = 2 * (J.transpose() * Mrr * J + 0.5 * (S + S.transpose()) -
             S.trace() * Eigen::Matrix3d::Identity());
  return t;
}

So3d newton_polish(const Matrix10d& M, const So3d& R0, int* iterations) {
  So3d R = R0;
  double f = cost(M, R.matrix());
  Newton t = newton_terms(M, R.matrix());
  *iterations = 0;
  for (int it = 0; it < 30; ++it) {
    Eigen::LLT<Eigen::Matrix3d> llt(t.H);
    if (llt.info() != Eigen::Success) break;
    Eigen::Vector3d w = -llt.solve(t.g);
    if (!w.allFinite() || w.norm() < 1e-17) break;
    bool taken = false;
    for (int half = 0; half < 8 && !taken; ++half, w *= 0.5) {
      const So3d Rn = R * So3d::exp(w);
      const double fn = cost(M, Rn.matrix());
      const Newton tn = newton_terms(M, Rn.matrix());
      const bool f_resolved = std::abs(fn - f) > 1e-13 * (1 + std::abs(f));
      if (fn < f || (!f_resolved && tn.g.norm() < t.g.norm())) {
        R = Rn;
        f = fn;
        t = tn;
        taken = true;
      }
    }
    if (!taken) break;
    ++*iterations;
  }
  return R;
}

}  // namespace

Result<HandEyeSolution> detail::heller_global_body(const std::vector<Se3d>& A,
                                                   const std::vector<Se3d>& B,
                                                   const SolveOptions& options) {
  const double L = detail::global_length_scale(A, B);
  Result<Reduced> reduced = reduced_cost(A, B, L, options);
  if (!reduced) return reduced.error();
  const Matrix10d& M = reduced->M;

  detail::SdpProblem sdp({10});
  // CSDP maximizes tr(C Y): C = -M.
  for (int i = 0; i < 10; ++i)
    for (int j = i; j < 10; ++j) sdp.add_objective_entry(0, i, j, -M(i, j));
  add_rotation_constraints(&sdp);
  Result<detail::SdpSolution> sol = sdp.solve();
  if (!sol) return with_context(sol.error(), "heller-global");

  const Matrix10d Y = sol->X[0];
  Eigen::SelfAdjointEigenSolver<Matrix10d> es(Y);
  const double l1 = es.eigenvalues()(9), l2 = es.eigenvalues()(8);
  const double rank_ratio = l1 > 0 ? std::max(l2, 0.0) / l1 : 1.0;
  Vector10d v = es.eigenvectors().col(9);
  if (v(kH) < 0) v = -v;
  // For a tight solution v = y / |y| with |y|^2 = |r|^2 + 1 = 4, so v_10 = 1/2.
  if (!(v(kH) > 1e-3)) {
    std::ostringstream msg;
    msg << "heller-global: the SDP solution's leading eigenvector has homogeneous coordinate "
        << v(kH) << " (1/2 for a rotation): no rotation can be read from it (lambda_2/lambda_1 = "
        << rank_ratio << ")";
    return Error{ErrorCode::kSolverFailure, msg.str()};
  }
  const Vector9d r = v.head<9>() / v(kH);
  const Eigen::Matrix3d Rraw = Eigen::Map<const Eigen::Matrix3d>(r.data());
  Eigen::JacobiSVD<Eigen::Matrix3d> svd(Rraw);
  if (!(svd.singularValues()(1) > 1e-6 * svd.singularValues()(0))) {
    return Error{ErrorCode::kSolverFailure,
                 "heller-global: the rotation read from the SDP solution has rank < 2 "
                 "(lambda_2/lambda_1 = " +
                     std::to_string(rank_ratio) + ")"};
  }
  const So3d R_rounded = So3d::project(Rraw);
  int newton_iterations = 0;
  const So3d R_X = newton_polish(M, R_rounded, &newton_iterations);

  const double f = cost(M, R_X.matrix());
  const double lower_bound = -sol->dual_objective;  // CSDP's dual bounds max tr(C Y) above
  const double gap_bound = f - lower_bound;
  const bool tight = rank_ratio <= kTightRankRatio;
  const bool attained = gap_bound <= kCertifiedGap;
  if (!tight || !attained) {
    std::ostringstream msg;
    msg << "heller-global: ";
    if (tight) {
      msg << "the SDP solution has rank 1 (lambda_2/lambda_1 = " << rank_ratio
          << ") but CSDP stopped short of the optimum";
    } else {
      msg << "the SDP relaxation is not tight (relaxation_tight = 0: eigenvalues of Y lambda_1 = "
          << l1 << ", lambda_2 = " << l2 << ", ratio " << rank_ratio << " > " << kTightRankRatio
          << ")";
    }
    msg << "; the rotation rounded from it has cost " << f << " against the lower bound "
        << lower_bound << " (certified only within " << kCertifiedGap << ")";
    if (!tight && attained) {
      msg << ": several rotations minimize Eq. 35 equally well (Y mixes them), so X is not "
             "determined by these motions (e.g. half-turns without translation); add motions";
    } else {
      msg << ": global optimality is not certified; use ml seeded by a closed-form method";
    }
    return Error{!tight && attained ? ErrorCode::kAmbiguous : ErrorCode::kSolverFailure, msg.str()};
  }

  Result<HandEyeSolution> out =
      detail::finish_with_translation("heller-global", R_X, A, B, options);
  if (!out) return out;
  auto& d = out->diagnostics;
  d["length_scale"] = L;
  d["cost"] = f;
  d["sdp_primal_objective"] = -sol->primal_objective;
  d["sdp_dual_objective"] = lower_bound;
  d["sdp_relative_gap"] = sol->relative_gap;
  d["sdp_return_code"] = sol->return_code;
  d["eigenvalue_1"] = l1;
  d["eigenvalue_2"] = l2;
  d["rank_ratio"] = rank_ratio;
  d["relaxation_tight"] = 1;
  d["optimality_gap_bound"] = gap_bound;
  d["newton_iterations"] = newton_iterations;
  d["newton_rotation_change"] = (R_rounded.inverse() * R_X).angle();
  return out;
}

}  // namespace axxb::solvers
