// axxb/lie/kronecker.h: vec and Kronecker forms of A X = X B (docs/math.md 13 (g); Ma and
// Chirikjian's review, Section 3.5, Eq. 29).
#pragma once

#include <Eigen/Core>

#include "axxb/lie/se3.h"

namespace axxb::lie {

/// Column stacking: vec(M) = (M(:,0); M(:,1); ...). With it, vec(A X B) = (B^T (x) A) vec(X)
/// (docs/math.md 8, item 14: the review's index list is inconsistent; column stacking is required).
template <typename Derived>
Eigen::Matrix<typename Derived::Scalar, Eigen::Dynamic, 1> vec(
    const Eigen::MatrixBase<Derived>& M) {
  using S = typename Derived::Scalar;
  Eigen::Matrix<S, Eigen::Dynamic, Eigen::Dynamic> copy = M;
  return Eigen::Map<const Eigen::Matrix<S, Eigen::Dynamic, 1>>(copy.data(), copy.size());
}

/// Kronecker product A (x) B (block (i, j) is A(i, j) B).
template <typename DA, typename DB>
Eigen::Matrix<typename DA::Scalar, Eigen::Dynamic, Eigen::Dynamic> kron(
    const Eigen::MatrixBase<DA>& A, const Eigen::MatrixBase<DB>& B) {
  Eigen::Matrix<typename DA::Scalar, Eigen::Dynamic, Eigen::Dynamic> K(A.rows() * B.rows(),
                                                                       A.cols() * B.cols());
  for (Eigen::Index i = 0; i < A.rows(); ++i)
    for (Eigen::Index j = 0; j < A.cols(); ++j)
      K.block(i * B.rows(), j * B.cols(), B.rows(), B.cols()) = A(i, j) * B;
  return K;
}

/// The linear system of Eq. 29 for one pair: C (vec(R_X); t_X) = d with
///   C = [I9 - R_B (x) R_A, 0; t_B^T (x) I3, I3 - R_A],  d = (0_9; t_A).
/// The first block row is vec(R_A R_X R_B^T) = vec(R_X), the second R_X t_B + (I - R_A) t_X = t_A.
template <typename T>
struct KroneckerSystem {
  Eigen::Matrix<T, 12, 12> C;
  Eigen::Matrix<T, 12, 1> d;
};

template <typename T>
KroneckerSystem<T> kronecker_system(const Se3<T>& A, const Se3<T>& B) {
  KroneckerSystem<T> s;
  s.C.setZero();
  s.C.template topLeftCorner<9, 9>() =
      Eigen::Matrix<T, 9, 9>::Identity() - kron(B.rotation(), A.rotation());
  s.C.template block<3, 9>(9, 0) = kron(B.translation().transpose(), Matrix3<T>::Identity());
  s.C.template block<3, 3>(9, 9) = Matrix3<T>::Identity() - A.rotation();
  s.d.setZero();
  s.d.template tail<3>() = A.translation();
  return s;
}

}  // namespace axxb::lie
