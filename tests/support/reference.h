// tests/support/reference.h: independent long-double references for the lie/ formulas.
//
// None of these use the closed forms of lie/: the matrix exponential is a Taylor series with
// scaling and squaring, and phi1(M) = sum_k M^k / (k+1)! (the left Jacobian, of hat(w) on SO(3)
// and of ad(xi) on SE(3)) is read off the exponential of the block matrix [M I; 0 0], whose
// top-right block is phi1(M). In long double (64-bit mantissa, eps = 1.1e-19) these are three
// orders of magnitude more accurate than the double results they check.
#pragma once

#include <Eigen/Core>
#include <Eigen/LU>
#include <cmath>

namespace axxb::testing {

using long_double = long double;
template <int N>
using MatrixL = Eigen::Matrix<long double, N, N>;

/// exp(M) by scaling and squaring: M / 2^s with |M / 2^s|_1 <= 1/8, a 30-term Taylor series,
/// then s squarings.
template <int N>
MatrixL<N> expm_reference(const MatrixL<N>& M) {
  const long double norm = M.cwiseAbs().colwise().sum().maxCoeff();
  int s = 0;
  while (std::ldexp(norm, -s) > 0.125L) ++s;
  const MatrixL<N> A = M * std::ldexp(1.0L, -s);
  MatrixL<N> term = MatrixL<N>::Identity(), sum = MatrixL<N>::Identity();
  for (int k = 1; k <= 30; ++k) {
    term = (term * A / static_cast<long double>(k)).eval();
    sum += term;
  }
  for (int i = 0; i < s; ++i) sum = (sum * sum).eval();
  return sum;
}

/// phi1(M) = sum_k M^k / (k+1)!, the top-right block of exp([M I; 0 0]).
template <int N>
MatrixL<N> phi1_reference(const MatrixL<N>& M) {
  MatrixL<2 * N> B = MatrixL<2 * N>::Zero();
  B.template topLeftCorner<N, N>() = M;
  B.template topRightCorner<N, N>() = MatrixL<N>::Identity();
  return expm_reference<2 * N>(B).template topRightCorner<N, N>();
}

/// (t - sin t) / t^3 in long double: a 12-term series for t < 1, the closed form above.
inline long double coefficient_c_reference(long double t) {
  if (t < 1) {
    long double term = 1.0L / 6, sum = 0, t2 = t * t;
    for (int k = 1; k <= 12; ++k) {
      sum += term;
      term *= -t2 / ((2 * k + 2) * (2 * k + 3));
    }
    return sum;
  }
  return (t - std::sin(t)) / (t * t * t);
}

/// (1 - cos t) / t^2 = 2 sin^2(t/2) / t^2 in long double (no cancellation in this form).
inline long double coefficient_b_reference(long double t) {
  if (t == 0) return 0.5L;
  const long double h = std::sin(t / 2);
  return 2 * h * h / (t * t);
}

/// (1 - (t/2) cot(t/2)) / t^2 in long double: Bernoulli series for t < 0.5 (truncation below
/// 1e-22 relative), the closed form above (cancellation costs at most 2 of 19 digits there).
inline long double coefficient_d_reference(long double t) {
  if (t < 0.5L) {
    // (x/2) cot(x/2) = 1 - sum_{k>=1} |B_2k| x^2k / (2k)!, so d = sum_k |B_2k| x^(2k-2) / (2k)!.
    static const long double kB[] = {1.0L / 6,       1.0L / 30,      1.0L / 42, 1.0L / 30,
                                     5.0L / 66,      691.0L / 2730,  7.0L / 6,  3617.0L / 510,
                                     43867.0L / 798, 174611.0L / 330};
    long double sum = 0, power = 1, fact = 1;
    const long double t2 = t * t;
    for (int k = 1; k <= 10; ++k) {
      fact *= (2 * k - 1) * (2 * k);
      sum += kB[k - 1] * power / fact;
      power *= t2;
    }
    return sum;
  }
  const long double h = t / 2;
  return (1 - h * std::cos(h) / std::sin(h)) / (t * t);
}

}  // namespace axxb::testing
