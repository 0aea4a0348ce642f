// Andreff, Horaud and Espiau 2001, "Robot hand-eye calibration using structure-from-motion"
// (docs/math.md 13 (g); Ma and Chirikjian's review, Section 3.5, Eqs. 29-33; observability: Ma and
// Chirikjian's review, Section 4.1 and the paper's Table 1).
//
// With column stacking, vec(R_A R_X R_B^T) = (R_B (x) R_A) vec(R_X) (docs/math.md 8, item 14), so
// R_A R_X = R_X R_B is (I9 - R_B (x) R_A) vec(R_X) = 0 (Eq. 29, first block row). Stacking all
// pairs (Eq. 30), vec(R_X) is the null vector: the eigenvector of the smallest eigenvalue of
// the 9x9 normal matrix sum K_i^T K_i (its eigenvalues are the squared singular values of the
// stacked 9n x 9 matrix, and the accumulation needs no 9n x 9 storage). The reshaped 3x3
// matrix is a multiple of R_X for exact data; Eq. 32 orthogonalizes it (SVD polar factor,
// equal to R (R^T R)^-1/2) and Eq. 33 fixes the sign so that det = +1 (after Eq. 32
// |det| = 1, so Eq. 33 reduces to the sign). t_X from Eq. 31 (stacked least squares).
//
// Observability. The eigenvalues of R_B (x) R_A are products of eigenvalues of the two
// rotations, all on the unit circle, so each singular value of one I9 - R_B (x) R_A lies in
// [0, 2]; likewise for I3 - R_A. Counting the singular values of the stacked systems that are
// ~0 tells which parts of X the motions fix: Eq. 30's null space has dimension 1 for two or
// more non-parallel axes, 3 for rotations about a single axis (5 if those are half-turns) and
// 9 for pure translations; Eq. 31's rank is 3, 2 (t_X along the common axis free) or 0.
#include <Eigen/Eigenvalues>
#include <cmath>
#include <sstream>

#include "common.h"

namespace axxb::solvers {

using lie::Se3d;
using lie::So3d;

namespace {

using Matrix9d = Eigen::Matrix<double, 9, 9>;

Matrix9d kronecker_block(const Eigen::Matrix3d& RB, const Eigen::Matrix3d& RA) {
  Matrix9d K;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) K.block<3, 3>(3 * i, 3 * j) = -RB(i, j) * RA;
  K += Matrix9d::Identity();
  return K;
}

std::string vector_text(const Eigen::Vector3d& v) {
  std::ostringstream s;
  s << "(" << v(0) << ", " << v(1) << ", " << v(2) << ")";
  return s.str();
}

struct Normal {
  Matrix9d rotation;
  Eigen::Matrix3d translation;
  Eigen::Matrix3d axes;              // sum alpha alpha^T
  Eigen::Matrix3d eye_translations;  // sum t_B t_B^T
};

Normal accumulate(const std::vector<Se3d>& A, const std::vector<Se3d>& B) {
  Normal N{Matrix9d::Zero(), Eigen::Matrix3d::Zero(), Eigen::Matrix3d::Zero(),
           Eigen::Matrix3d::Zero()};
  for (std::size_t i = 0; i < A.size(); ++i) {
    const Matrix9d K = kronecker_block(B[i].rotation(), A[i].rotation());
    N.rotation.noalias() += K.transpose() * K;
    const Eigen::Matrix3d C = Eigen::Matrix3d::Identity() - A[i].rotation();
    N.translation.noalias() += C.transpose() * C;
    const Eigen::Vector3d w = A[i].so3().log();
    N.axes.noalias() += w * w.transpose();
    N.eye_translations.noalias() += B[i].translation() * B[i].translation().transpose();
  }
  return N;
}

Observability analyse(const Normal& N, std::size_t n, const SolveOptions& options) {
  Observability o;
  const double dn = static_cast<double>(n);
  const double threshold =
      std::max(2 * options.andreff.observability_tolerance, 3 * options.degeneracy.rotation_noise);
  Eigen::SelfAdjointEigenSolver<Matrix9d> er(N.rotation);
  o.rotation_singular_values = (er.eigenvalues().cwiseMax(0.0) / dn).cwiseSqrt();
  o.rotation_nullity = 0;
  for (int k = 0; k < 9; ++k)
    if (o.rotation_singular_values(k) < threshold) ++o.rotation_nullity;
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> et(N.translation);
  o.translation_singular_values = (et.eigenvalues().cwiseMax(0.0) / dn).cwiseSqrt();
  o.translation_rank = 0;
  for (int k = 0; k < 3; ++k) {
    if (o.translation_singular_values(k) >= threshold) {
      ++o.translation_rank;
    } else {
      o.translation_free_directions.push_back(et.eigenvectors().col(k));
    }
  }
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eb(N.eye_translations);
  const Eigen::Vector3d tb = eb.eigenvalues().cwiseMax(0.0).cwiseSqrt();
  o.translation_direction_rank = 0;
  for (int k = 0; k < 3; ++k)
    if (tb(k) > 1e-9 * tb(2) && tb(k) > 0) ++o.translation_direction_rank;

  std::ostringstream s;
  if (o.rotation_nullity <= 1) {
    o.rotation_free_dof = 0;
    s << "R_X is determined (the null space of Eq. 30 is " << o.rotation_nullity
      << "-dimensional; its smallest non-zero singular value is " << o.rotation_singular_values(1)
      << ")";
  } else if (o.rotation_nullity < 9) {
    o.rotation_free_dof = 1;
    Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> ea(N.axes);
    o.rotation_free_axis = Eigen::Vector3d(ea.eigenvectors().col(2));
    s << "the rotation of X about the axis " << vector_text(*o.rotation_free_axis)
      << " (hand frame) is not determined: all rotations share that axis (the null space of "
         "Eq. 30 has dimension "
      << o.rotation_nullity << ")";
  } else {
    o.rotation_free_dof = 3;
    s << "the rotation equations (Eq. 30) are void: the motions are pure translations; ";
    if (o.translation_direction_rank >= 2) {
      s << "R_X is determined only through t_A = R_X t_B (the eye translations span "
        << o.translation_direction_rank << " directions)";
    } else {
      s << "the eye translations span " << o.translation_direction_rank
        << " direction(s), too few to fix R_X from t_A = R_X t_B";
    }
  }
  o.summary.push_back(s.str());
  if (o.translation_rank == 3) {
    o.summary.push_back("t_X is determined (Eq. 31 has rank 3) once R_X is");
  } else if (o.translation_rank == 0) {
    o.summary.push_back("t_X is not determined in any direction (Eq. 31 has rank 0: no rotation)");
  } else {
    for (const Eigen::Vector3d& d : o.translation_free_directions) {
      o.summary.push_back("t_X along " + vector_text(d) +
                          " (hand frame) is not determined (Eq. 31 has rank " +
                          std::to_string(o.translation_rank) + ")");
    }
  }
  return o;
}

std::string joined(const std::vector<std::string>& lines) {
  std::string out;
  for (const std::string& l : lines) out += (out.empty() ? "" : "; ") + l;
  return out;
}

}  // namespace

Observability observability(const std::vector<Se3d>& A, const std::vector<Se3d>& B,
                            const SolveOptions& options) {
  detail::require_same_size(A, B, "observability");
  if (A.empty()) throw InvalidArgument("observability: no motions");
  return analyse(accumulate(A, B), A.size(), options);
}

Error detail::andreff_refusal(const Error& check, const std::vector<Se3d>& A,
                              const std::vector<Se3d>& B, const SolveOptions& options) {
  if (A.size() < 2) return with_context(check, "andreff");  // no motion pair to analyse
  return Error{check.code, "andreff: " + check.message +
                               ". Observability: " + joined(observability(A, B, options).summary)};
}

Result<HandEyeSolution> detail::andreff_body(const std::vector<Se3d>& A, const std::vector<Se3d>& B,
                                             const SolveOptions& options) {
  const Normal N = accumulate(A, B);
  const Observability o = analyse(N, A.size(), options);
  if (o.rotation_free_dof > 0 || o.translation_rank < 3) {
    return Error{ErrorCode::kDegenerateMotion, "andreff: " + joined(o.summary)};
  }
  Eigen::SelfAdjointEigenSolver<Matrix9d> er(N.rotation);
  const Eigen::Matrix<double, 9, 1> v = er.eigenvectors().col(0);
  Eigen::Matrix3d R = Eigen::Map<const Eigen::Matrix3d>(v.data());  // column stacking
  if (R.determinant() < 0) R = -R;                                  // Eq. 33: sign of det
  Result<HandEyeSolution> out =
      detail::finish_with_translation("andreff", So3d::project(R), A, B, options);  // Eq. 32
  if (out) {
    out->diagnostics["observability.rotation_nullity"] = o.rotation_nullity;
    out->diagnostics["observability.rotation_free_dof"] = o.rotation_free_dof;
    out->diagnostics["observability.translation_rank"] = o.translation_rank;
    out->diagnostics["observability.rotation_singular_value_0"] = o.rotation_singular_values(0);
    out->diagnostics["observability.rotation_singular_value_1"] = o.rotation_singular_values(1);
    out->diagnostics["observability.translation_singular_value_0"] =
        o.translation_singular_values(0);
    for (const std::string& line : o.summary) out->notes.push_back(line);
  }
  return out;
}

}  // namespace axxb::solvers
