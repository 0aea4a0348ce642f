// Zhao 2011, "Hand-eye calibration using convex optimization", ICRA (docs/math.md 13 (j); Ma and
// Chirikjian's review, Section 3.6.3, Eqs. 39-40): the L-infinity (minimax) form of the Kronecker
// system of Eq. 29 as a second-order cone program, solved with CSDP.
//
// Eq. 40: min delta s.t. |C_i x - d_i| <= delta (i = 1..n), x = (vec(R_X), t_X), with C_i, d_i
// of Eq. 29 (lie::kronecker_system: C_i = [I9 - R_B (x) R_A, 0; t_B^T (x) I3, I3 - R_A],
// d_i = (0_9; t_A)). Each cone is the LMI [delta I12, u_i; u_i^T, delta] >= 0 (u_i = C_i x -
// d_i; its Schur complement is delta^2 - |u_i|^2 >= 0 for delta > 0), so the SOCP is CSDP's
// dual form in the 13 free variables (x, delta), one 13x13 block per pair.
//
// Scale of vec(R). The rotation rows of Eq. 29 are homogeneous in vec(R_X), so Eq. 40 says
// nothing about |vec(R_X)| through them: x = 0 is feasible with delta = max |t_A_i|, and the
// translation rows (t_B^T (x) I3) vec(R) + (I - R_A) t = t_A, whose right side is not zero, are
// what fix the scale. Zhao keeps Eq. 40 as it stands (an SOCP in (x, delta) with no further
// constraint: orthonormality is not convex, and any linear normalization l^T vec(R) = c would
// need a guess of R_X, which the method is meant to do without); the Kronecker solution is
// orthogonalized afterwards (as in Andreff et al., Eq. 32). We follow that, and make the scale
// condition explicit: translations are divided by the length scale L
// (detail::global_length_scale) so that translation rows weigh like rotation rows, and when the
// SOCP's rotation block comes out shrunk, |vec(R)| / sqrt(3) < kMinRotationScale (it is 1 for a
// rotation; it goes to 0 when the t_A vanish, e.g. every motion a rotation about the hand
// origin), the data do not fix R_X through Eq. 40 and the method refuses (kDegenerateMotion)
// instead of projecting a near-zero matrix. Reported as "rotation_scale".
//
// After the SOCP: R_X = SO(3) projection of the reshaped vec(R) (Eq. 32). The SOCP's t_X was
// fitted jointly with the unprojected vec(R), so it is re-solved for the projected R_X by the
// same criterion (a second, 4-variable SOCP: min delta s.t. |C_i (vec R_X, t) - d_i| <= delta
// over t), keeping the result L-infinity optimal for the rotation actually returned.
//
// Uniqueness. The optimal value delta is unique, the optimal X need not be: only the worst
// pairs' cones are active at a minimax optimum, and moving x along directions those pairs do not
// see (e.g. t_X along the rotation axis of a single dominant pair, where I - R_A has rank 2)
// leaves delta unchanged while the other cones stay inactive. CSDP then returns a point of that
// optimal face which depends on its path: measured with 3-20 motions at 1e-3 noise, reversing
// the pair order moved X by up to 1.6e-4 (rad / input units) with delta equal to 1e-9; on exact
// data the face is the single point X (recovered to <= 5e-15).
//
// Diagnostics: "delta" = the optimum of Eq. 40 (in units of L for the translation rows; a lower
// bound on max_i |C_i x - d_i| over every X in SE(3), since the SOCP relaxes R_X in SO(3) to
// any 3x3 matrix), "delta_final" = max_i |C_i x - d_i| at the returned X (same units),
// "duality_gap" / "translation_duality_gap" (CSDP's relative gaps of the two SOCPs), "primal_
// objective" / "dual_objective" of the first SOCP, "length_scale", "rotation_scale".
#include <Eigen/SVD>
#include <cmath>
#include <sstream>

#include "axxb/lie/kronecker.h"
#include "common.h"
#include "csdp_problem.h"

namespace axxb::solvers {

using lie::Se3d;
using lie::So3d;

namespace {

// |vec(R)| / sqrt(3) below which Eq. 40 is taken not to have fixed the scale of R_X. Measured
// on 10-100 motions with ~0.5 translations: 0.999-1.000 at 1e-3 rad / 1e-3 noise, 0.97-0.99 at
// 0.02-0.05, 0.39-0.49 at 0.3 rad (the shrinkage bias of Eq. 40 grows with the noise), exactly
// 0 when every t_A is 0.
constexpr double kMinRotationScale = 0.5;

using Vector12d = Eigen::Matrix<double, 12, 1>;

struct Cone {
  Eigen::MatrixXd G;  // u_i = G z - c (m x p)
  Eigen::VectorXd c;  // m
};

struct LinfSolution {
  Eigen::VectorXd z;
  double delta;
  double relative_gap;
  double primal_objective;
  double dual_objective;
};

// min delta s.t. |G_i z - c_i| <= delta for all i (cones of dimension m), as CSDP's dual:
// variables y = (z, delta), Z = sum_k y_k A_k - C >= 0 with one (m+1)x(m+1) block per cone:
//   A_k (k < p): block i has G_i(:, k) in column m (and row m by symmetry),
//   A_delta:     block i is I,
//   C:           block i has c_i in column m,
// so Z's block i is [delta I_m, G_i z - c_i; (G_i z - c_i)^T, delta].
Result<LinfSolution> solve_linf(const std::vector<Cone>& cones, int p) {
  const int n = static_cast<int>(cones.size());
  const int m = static_cast<int>(cones.front().c.size());
  detail::SdpProblem sdp(std::vector<int>(n, m + 1));
  for (int k = 0; k < p; ++k) sdp.add_constraint(0.0);
  const int kd = sdp.add_constraint(1.0);  // a^T y = delta is minimized
  for (int b = 0; b < n; ++b) {
    const Cone& cone = cones[b];
    for (int k = 0; k < p; ++k) {
      for (int j = 0; j < m; ++j) {
        if (cone.G(j, k) != 0) sdp.add_constraint_entry(k, b, j, m, cone.G(j, k));
      }
    }
    for (int j = 0; j <= m; ++j) sdp.add_constraint_entry(kd, b, j, j, 1.0);
    for (int j = 0; j < m; ++j) {
      if (cone.c(j) != 0) sdp.add_objective_entry(b, j, m, cone.c(j));
    }
  }
  Result<detail::SdpSolution> sol = sdp.solve();
  if (!sol) return sol.error();
  LinfSolution out;
  out.z = sol->y.head(p);
  out.delta = sol->y(p);
  out.relative_gap = sol->relative_gap;
  out.primal_objective = sol->primal_objective;
  out.dual_objective = sol->dual_objective;
  return out;
}

}  // namespace

Result<HandEyeSolution> detail::zhao_linf_body(
    const std::vector<Se3d>& A, const std::vector<Se3d>& B,
    const SolveOptions& /*options: only the preamble reads them*/) {
  const double L = detail::global_length_scale(A, B);
  const std::size_t n = A.size();

  std::vector<lie::KroneckerSystem<double>> sys;
  sys.reserve(n);
  for (std::size_t i = 0; i < n; ++i) {
    sys.push_back(lie::kronecker_system(Se3d(A[i].so3(), A[i].translation() / L),
                                        Se3d(B[i].so3(), B[i].translation() / L)));
  }

  // Eq. 40.
  std::vector<Cone> cones(n);
  for (std::size_t i = 0; i < n; ++i) {
    cones[i].G = sys[i].C;
    cones[i].c = sys[i].d;
  }
  Result<LinfSolution> full = solve_linf(cones, 12);
  if (!full) return with_context(full.error(), "zhao-linf: Eq. 40");
  const Eigen::Matrix<double, 9, 1> r = full->z.head<9>();
  const double scale = r.norm() / std::sqrt(3.0);
  const Eigen::Matrix3d Rraw = Eigen::Map<const Eigen::Matrix3d>(r.data());
  Eigen::JacobiSVD<Eigen::Matrix3d> svd(Rraw);
  if (!(scale >= kMinRotationScale) ||
      !(svd.singularValues()(1) > 1e-6 * svd.singularValues()(0))) {
    std::ostringstream msg;
    msg << "zhao-linf: the SOCP of Eq. 40 shrank vec(R_X) to |vec(R)|/sqrt(3) = " << scale
        << " (1 for a rotation; refused below " << kMinRotationScale
        << "): only the translation rows fix that scale in Eq. 40, and here shrinking vec(R) "
           "lowers the largest residual more than it costs them (translations, RMS "
        << L
        << ", small against the rotation residuals: rotations about the hand origin, or noise "
           "of the order of the motions); R_X is not determined by Eq. 40, use heller-global "
           "or ml";
    return Error{ErrorCode::kDegenerateMotion, msg.str()};
  }
  const So3d R_X = So3d::project(Rraw);  // Eq. 32

  // t_X for the projected R_X by the same L-infinity criterion. The rotation rows of C_i x -
  // d_i are now the constant rho_i = (I9 - R_B (x) R_A) vec(R_X), which enters the cone only
  // through |rho_i|: each cone shrinks to |(|rho_i|, (I - R_A) t - (t_A - R_X t_B))| <= delta,
  // a 5x5 block instead of 13x13.
  Eigen::Matrix<double, 9, 1> rx;
  rx = Eigen::Map<const Eigen::Matrix<double, 9, 1>>(R_X.matrix().data());
  for (std::size_t i = 0; i < n; ++i) {
    const Vector12d c = sys[i].d - sys[i].C.leftCols<9>() * rx;
    cones[i].G = Eigen::MatrixXd::Zero(4, 3);
    cones[i].G.bottomRows<3>() = sys[i].C.bottomRightCorner<3, 3>();
    cones[i].c = Eigen::VectorXd(4);
    cones[i].c << c.head<9>().norm(), c.tail<3>();
  }
  Result<LinfSolution> tr = solve_linf(cones, 3);
  if (!tr) return with_context(tr.error(), "zhao-linf: translation");

  HandEyeSolution out;
  out.method = "zhao-linf";
  out.X = Se3d(R_X, L * Eigen::Vector3d(tr->z));
  detail::add_residual_diagnostics(A, B, &out);
  double final_delta = 0;
  Eigen::Matrix<double, 12, 1> x;
  x << rx, tr->z;
  for (std::size_t i = 0; i < n; ++i) {
    final_delta = std::max(final_delta, (sys[i].C * x - sys[i].d).norm());
  }
  auto& d = out.diagnostics;
  d["length_scale"] = L;
  d["delta"] = full->delta;
  d["delta_final"] = final_delta;
  d["primal_objective"] = full->primal_objective;
  d["dual_objective"] = full->dual_objective;
  d["duality_gap"] = full->relative_gap;
  d["translation_duality_gap"] = tr->relative_gap;
  d["rotation_scale"] = scale;
  return out;
}

}  // namespace axxb::solvers
