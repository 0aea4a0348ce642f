// Accuracy sweeps of the lie/ formulas against long-double references (support/reference.h):
// log-spaced angles from 1e-12 to pi and pi - delta for delta from 1e-12 to 1, over fixed axes.
// Each test prints its worst errors (the figures in docs/numerics.md) and asserts a bound a few
// times above them, so a regression in a branch or threshold fails here first.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <vector>

#include "axxb/lie/se3.h"
#include "support/reference.h"

namespace {

using axxb::kPi;
using axxb::Matrix6d;
using axxb::Vector6d;
using axxb::lie::Se3d;
using axxb::lie::So3d;
using axxb::testing::MatrixL;
using Eigen::Matrix3d;
using Eigen::Vector3d;

// The axes: coordinate axes (exact zeros in Shepperd's pivots), diagonals, a generic one.
std::vector<Vector3d> axes() {
  return {Vector3d::UnitX(),
          Vector3d::UnitY(),
          -Vector3d::UnitZ(),
          Vector3d(1, 1, 0).normalized(),
          Vector3d(1, -1, 1).normalized(),
          Vector3d(0.2672612419124244, -0.5345224838248488, 0.8017837257372732)};
}

// theta = 10^e for e in [-12, log10(pi)] with the given step, plus exactly pi.
std::vector<double> small_to_pi_angles(double step = 0.01) {
  std::vector<double> out;
  for (double e = -12; e <= std::log10(kPi); e += step) out.push_back(std::pow(10.0, e));
  out.push_back(kPi);
  return out;
}
// theta = pi - 10^e for e in [-12, 0].
std::vector<double> near_pi_angles() {
  std::vector<double> out;
  for (double e = -12; e <= 0; e += 0.01) out.push_back(kPi - std::pow(10.0, e));
  return out;
}

struct Worst {
  double value = 0, at = 0;
  void update(double v, double theta) {
    if (v > value) value = v, at = theta;
  }
};

void report(const char* what, const Worst& w) {
  std::printf("  %-52s %.2e  (at theta = %.6g)\n", what, w.value, w.at);
}

TEST(LieSweep, So3ExpLogAndAngle) {
  Worst exp_err, log_exp_abs, log_exp_rel, exp_log, angle_err;
  std::vector<double> thetas = small_to_pi_angles();
  const std::vector<double> near = near_pi_angles();
  thetas.insert(thetas.end(), near.begin(), near.end());
  for (const Vector3d& n : axes()) {
    for (double theta : thetas) {
      const Vector3d w = theta * n;
      const So3d R = So3d::exp(w);
      const MatrixL<3> ref =
          axxb::testing::expm_reference<3>(axxb::lie::hat<double>(w).cast<long double>().eval());
      exp_err.update((R.matrix() - ref.cast<double>()).norm(), theta);
      const Vector3d back = R.log();
      exp_log.update((So3d::exp(back).matrix() - R.matrix()).norm(), theta);
      angle_err.update(std::abs(R.angle() - theta), theta);
      if (theta < kPi) {  // at exactly pi, -w is an equally valid log
        log_exp_abs.update((back - w).norm(), theta);
        log_exp_rel.update((back - w).norm() / theta, theta);
      }
    }
  }
  std::printf("SO(3) exp/log sweep, theta in [1e-12, pi] and pi - [1e-12, 1]:\n");
  report("|exp(w) - expm_ld(hat w)|_F", exp_err);
  report("|log(exp(w)) - w| (theta < pi)", log_exp_abs);
  report("|log(exp(w)) - w| / theta (theta < pi)", log_exp_rel);
  report("|exp(log R) - R|_F", exp_log);
  report("|angle(exp w) - theta|", angle_err);
  EXPECT_LE(exp_err.value, 2e-15);
  EXPECT_LE(log_exp_abs.value, 2e-15);
  EXPECT_LE(log_exp_rel.value, 1e-15);
  EXPECT_LE(exp_log.value, 2e-15);
  EXPECT_LE(angle_err.value, 2e-15);
}

TEST(LieSweep, So3JacobianCoefficients) {
  // b, c of J_l = I + b W + c W^2 and d of J_l^-1 = I - W/2 + d W^2, relative to long double.
  Worst b_err, c_err, d_err, c_series, c_closed, d_series, d_closed;
  const double s2 = axxb::lie::detail::kSeriesThetaSq;
  for (double theta : small_to_pi_angles()) {
    const axxb::lie::detail::Rodrigues<double> k = axxb::lie::detail::rodrigues(theta * theta);
    const long double t = theta;
    const double eb = std::abs(k.b - axxb::testing::coefficient_b_reference(t)) /
                      static_cast<double>(axxb::testing::coefficient_b_reference(t));
    const double ec = std::abs(k.c - axxb::testing::coefficient_c_reference(t)) /
                      static_cast<double>(axxb::testing::coefficient_c_reference(t));
    const double d = axxb::lie::detail::jacobian_inverse_coefficient(theta * theta);
    const double ed = std::abs(d - axxb::testing::coefficient_d_reference(t)) /
                      static_cast<double>(axxb::testing::coefficient_d_reference(t));
    b_err.update(eb, theta);
    c_err.update(ec, theta);
    d_err.update(ed, theta);
    (theta * theta < s2 ? c_series : c_closed).update(ec, theta);
    (theta * theta < s2 ? d_series : d_closed).update(ed, theta);
  }
  std::printf("SO(3) Jacobian coefficients, relative error, theta in [1e-12, pi]:\n");
  report("b = 2 sin^2(theta/2)/theta^2", b_err);
  report("c = (theta - sin theta)/theta^3 (all)", c_err);
  report("c, series branch (theta^2 < 2e-2)", c_series);
  report("c, closed form (theta^2 >= 2e-2)", c_closed);
  report("d = (1 - (theta/2)cot(theta/2))/theta^2 (all)", d_err);
  report("d, series branch", d_series);
  report("d, closed form", d_closed);
  EXPECT_LE(b_err.value, 1e-15);
  EXPECT_LE(c_err.value, 2e-13);
  EXPECT_LE(d_err.value, 2e-13);
}

TEST(LieSweep, So3Jacobians) {
  Worst jl, jli, inv_id;
  for (const Vector3d& n : axes()) {
    for (double theta : small_to_pi_angles(0.02)) {
      const Vector3d w = theta * n;
      const MatrixL<3> ref =
          axxb::testing::phi1_reference<3>(axxb::lie::hat<double>(w).cast<long double>().eval());
      const MatrixL<3> ref_inv = ref.inverse();
      jl.update((axxb::lie::left_jacobian(w) - ref.cast<double>()).norm(), theta);
      jli.update((axxb::lie::left_jacobian_inverse(w) - ref_inv.cast<double>()).norm(), theta);
      inv_id.update(
          (axxb::lie::left_jacobian_inverse(w) * axxb::lie::left_jacobian(w) - Matrix3d::Identity())
              .norm(),
          theta);
    }
  }
  std::printf("SO(3) Jacobians vs long-double phi1(hat w), theta in [1e-12, pi]:\n");
  report("|J_l(w) - phi1_ld(hat w)|_F", jl);
  report("|J_l^-1(w) - phi1_ld(hat w)^-1|_F", jli);
  report("|J_l^-1 J_l - I|_F", inv_id);
  EXPECT_LE(jl.value, 2e-15);
  EXPECT_LE(jli.value, 4e-15);
  EXPECT_LE(inv_id.value, 4e-15);
}

TEST(LieSweep, Se3ExpLogAndJacobians) {
  // |v| = 1 along a fixed direction not aligned with the axes (Q scales linearly with |v|).
  const Vector3d v = Vector3d(0.48, 0.6, -0.64);
  Worst exp_err, log_exp, jl, jli, jl_series, jl_closed, inv_id;
  const double s2 = axxb::lie::detail::kSeriesThetaSq;
  // Every third axis and step 0.04 (each reference is a 12x12 long-double expm); the fine
  // band around the series switch is covered by SeriesSwitchBand.
  const std::vector<Vector3d> all = axes();
  for (const Vector3d& n : {all[0], all[3], all[5]}) {
    for (double theta : small_to_pi_angles(0.04)) {
      Vector6d xi;
      xi << theta * n, v;
      const Se3d H = Se3d::exp(xi);
      const MatrixL<4> ref_exp =
          axxb::testing::expm_reference<4>(axxb::lie::hat6<double>(xi).cast<long double>().eval());
      exp_err.update((H.matrix() - ref_exp.cast<double>()).norm(), theta);
      if (theta < kPi) log_exp.update((H.log() - xi).norm(), theta);
      const MatrixL<6> ref =
          axxb::testing::phi1_reference<6>(axxb::lie::ad<double>(xi).cast<long double>().eval());
      const MatrixL<6> ref_inv = ref.inverse();
      const double e = (axxb::lie::se3_left_jacobian(xi) - ref.cast<double>()).norm();
      jl.update(e, theta);
      (theta * theta < s2 ? jl_series : jl_closed).update(e, theta);
      jli.update((axxb::lie::se3_left_jacobian_inverse(xi) - ref_inv.cast<double>()).norm(), theta);
      inv_id.update((axxb::lie::se3_left_jacobian_inverse(xi) * axxb::lie::se3_left_jacobian(xi) -
                     Matrix6d::Identity())
                        .norm(),
                    theta);
    }
  }
  std::printf("SE(3) sweep, |v| = 1, theta in [1e-12, pi]:\n");
  report("|exp(xi) - expm_ld(hat6 xi)|_F", exp_err);
  report("|log(exp(xi)) - xi| (theta < pi)", log_exp);
  report("|J_l(xi) - phi1_ld(ad xi)|_F (all)", jl);
  report("  series branch (theta^2 < 2e-2)", jl_series);
  report("  closed form (theta^2 >= 2e-2)", jl_closed);
  report("|J_l^-1(xi) - phi1_ld(ad xi)^-1|_F", jli);
  report("|J_l^-1 J_l - I|_F", inv_id);
  EXPECT_LE(exp_err.value, 4e-15);
  EXPECT_LE(log_exp.value, 4e-15);
  EXPECT_LE(jl.value, 1e-13);
  EXPECT_LE(jli.value, 1e-13);
  EXPECT_LE(inv_id.value, 1e-13);
}

TEST(LieSweep, SeriesSwitchBand) {
  // theta^2 within a factor 4 of the switch on both sides, finely spaced: the worst case of each
  // branch sits at the switch (series truncation grows above, cancellation grows below).
  const double s = std::sqrt(axxb::lie::detail::kSeriesThetaSq);
  const Vector3d n = Vector3d(0.2672612419124244, -0.5345224838248488, 0.8017837257372732);
  const Vector3d v = Vector3d(0.48, 0.6, -0.64);
  Worst so3_below, so3_above, se3_below, se3_above;
  for (int i = -100; i <= 100; ++i) {
    const double theta = s * std::pow(2.0, i / 100.0);
    Vector6d xi;
    xi << theta * n, v;
    const MatrixL<3> r3 = axxb::testing::phi1_reference<3>(
        axxb::lie::hat<double>(Vector3d(theta * n)).cast<long double>().eval());
    const MatrixL<6> r6 =
        axxb::testing::phi1_reference<6>(axxb::lie::ad<double>(xi).cast<long double>().eval());
    const double e3 = (axxb::lie::left_jacobian(Vector3d(theta * n)) - r3.cast<double>()).norm();
    const double e6 = (axxb::lie::se3_left_jacobian(xi) - r6.cast<double>()).norm();
    (theta < s ? so3_below : so3_above).update(e3, theta);
    (theta < s ? se3_below : se3_above).update(e6, theta);
  }
  std::printf("Series switch band, theta in [s/2, 2s], s = sqrt(2e-2) = %.6f:\n", s);
  report("SO(3) J_l, series side", so3_below);
  report("SO(3) J_l, closed-form side", so3_above);
  report("SE(3) J_l (|v| = 1), series side", se3_below);
  report("SE(3) J_l (|v| = 1), closed-form side", se3_above);
  EXPECT_LE(std::max(so3_below.value, so3_above.value), 2e-15);
  EXPECT_LE(std::max(se3_below.value, se3_above.value), 1e-13);
}

}  // namespace
