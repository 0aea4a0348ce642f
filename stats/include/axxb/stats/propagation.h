// axxb/stats/propagation.h: mean and covariance of a convolution of two concentrated
// distributions on SE(3) (Ma and Chirikjian's review, Eq. 52; docs/math.md section 5).
//
// The convolution (f1 * f2)(H) = int f1(K) f2(K^-1 H) dK (docs/math.md 5; Ma and Chirikjian's
// review, Eq. 76) is the law of the product H = K1 K2 of independent K1 ~ f1, K2 ~ f2. Write K_j =
// M_j exp(x_j) with x_j of mean 0 and covariance Sigma_j (right perturbations, (omega, v) order, as
// in mean.h and gaussian.h). Then
//     H = M1 M2 exp(a) exp(b),   a = Ad(M2^-1) x1,   b = x2,
// and z = log^v(exp(a) exp(b)) is given by the Baker-Campbell-Hausdorff series
//     z = a + b + ad_a b / 2 + (ad_a^2 b + ad_b^2 a) / 12 + ...
//
// First order (docs/math.md 5; Ma and Chirikjian's review, Eq. 52): M = M1 M2, Sigma = A + B with A
// = Ad(M2^-1) Sigma_1 Ad(M2^-1)^T and B = Sigma_2. docs/math.md 5 confirms this ordering for the
// right-perturbation convention of Eq. 50 (Ad(M2) in place of Ad(M2^-1) is off by 0.89, the
// left-convention formula by 0.85).
//
// Second order (docs/math.md 5; derived by keeping every term of E[z z^T] that is bilinear in (A,
// B): the odd moments of the independent, symmetric a and b vanish, so only E[(ad_a b)(ad_a b)^T]/4
// and the cross terms of a + b with the 1/12 terms survive):
//     Sigma = A + B + 1/4 sum_ij A_ij ad(E_i) B ad(E_j)^T
//                   + 1/12 (A'' B + B A''^T + B'' A + A B''^T),
//     A'' = sum_ij A_ij ad(E_i) ad(E_j) = E[ad_a^2],  B'' likewise,
// with E_1..E_6 the standard basis of se(3) in the (omega, v) order. docs/math.md believes this is
// the F(A, B) of Wang and Chirikjian 2008 (not compared notation by notation). The mean also moves
// at higher order (M = M1 M2 exp(mu)); both functions here return M = M1 M2.
//
// Accuracy (docs/math.md 5 Monte Carlo, relative Frobenius error against the group covariance of
// samples): first order about 0.23 s^2, second order about 0.06 s^4, where s scales both
// covariances as Sigma_k = s^2 D C_k D; tests/stats/propagation_test.cc re-measures both rates.
#pragma once

#include "axxb/lie/se3.h"
#include "axxb/stats/gaussian.h"

namespace axxb::stats {

/// Mean and covariance of a composed pose, (omega, v) order, right perturbations.
struct PoseDistribution {
  lie::Se3d mean;
  Matrix6d covariance;
};

enum class PropagationOrder { kFirst, kSecond };

/// Ma and Chirikjian's review, Eq. 52 (first order): M = M1 M2 and
/// Sigma = Ad(M2^-1) Sigma1 Ad(M2^-1)^T + Sigma2.
/// Sigma1, Sigma2: symmetric positive semidefinite (a zero covariance is a Dirac delta, as for
/// delta_X in Ma and Chirikjian's review, Eqs. 49-55). Throws InvalidArgument on NaN, asymmetry or
/// a negative eigenvalue below -1e-12 |Sigma|_max.
[[nodiscard]] PoseDistribution convolve_first_order(const lie::Se3d& M1, const Matrix6d& Sigma1,
                                                    const lie::Se3d& M2, const Matrix6d& Sigma2);

/// docs/math.md 5 (second order): M = M1 M2 and Sigma = A + B + second_order_correction(A, B) with
/// A = Ad(M2^-1) Sigma1 Ad(M2^-1)^T, B = Sigma2. Same preconditions as convolve_first_order.
[[nodiscard]] PoseDistribution convolve_second_order(const lie::Se3d& M1, const Matrix6d& Sigma1,
                                                     const lie::Se3d& M2, const Matrix6d& Sigma2);

/// The bilinear BCH correction of docs/math.md 5 for z = log^v(exp(a) exp(b)), Cov a = A, Cov b =
/// B:
///   1/4 sum_ij A_ij ad(E_i) B ad(E_j)^T + 1/12 (A'' B + B A''^T + B'' A + A B''^T),
///   A'' = sum_ij A_ij ad(E_i) ad(E_j).
/// Symmetric in the sense that the result is a symmetric matrix (symmetrized against rounding).
/// No checks: A and B are used as given.
[[nodiscard]] Matrix6d second_order_correction(const Matrix6d& A, const Matrix6d& B);

/// E[ad_a^2] = sum_ij A_ij ad(E_i) ad(E_j) for Cov a = A (docs/math.md 5's A'').
[[nodiscard]] Matrix6d expected_ad_squared(const Matrix6d& A);

/// Convolution of two Gaussians (K1 ~ g1, K2 ~ g2, H = K1 K2) at the chosen order, returned as a
/// Gaussian with that mean and covariance (the convolution of Gaussians on SE(3) is only
/// approximately Gaussian). Never throws for valid Gaussians: their covariances are SPD, and so
/// is the first-order sum; the second-order correction is of order |Sigma|^2 and is validated
/// again (InvalidArgument in the pathological case that it destroys positive definiteness).
[[nodiscard]] Se3Gaussian convolve(const Se3Gaussian& g1, const Se3Gaussian& g2,
                                   PropagationOrder order = PropagationOrder::kSecond);

}  // namespace axxb::stats
