// tests/support/generators.h: RapidCheck generators for angles, axes, rotations, poses and
// tangent vectors, shared by every module's property tests.
//
// Why not rc::gen::arbitrary<double>: it draws huge and denormal values and scales with the size
// parameter. All generators here map a uniform integer (gen::inRange under gen::resize(100, ..),
// which makes the draw uniform, STYLE.md) to the wanted double distribution. Angles are drawn
// log-uniformly so that tiny angles and angles within 1e-12 of pi come up as often as ordinary
// ones: that is where exp/log lose accuracy.
#pragma once

#include <rapidcheck.h>

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <ostream>

#include "axxb/lie/se3.h"

// RapidCheck prints counterexamples through showValue, found by ADL.
namespace axxb::lie {
inline void showValue(const So3d& R, std::ostream& os) {
  os << "So3 log = (" << R.log().transpose() << "), angle " << R.angle();
}
inline void showValue(const Se3d& H, std::ostream& os) {
  os << "Se3 log = (" << H.log().transpose() << "), t = (" << H.translation().transpose() << ")";
}
}  // namespace axxb::lie

namespace axxb::testing {

inline constexpr double kTestPi = axxb::kPi;

/// Uniform on [lo, hi] (2^30 + 1 equally spaced values).
inline rc::Gen<double> gen_uniform(double lo, double hi) {
  constexpr int kSteps = 1 << 30;
  return rc::gen::map(rc::gen::resize(100, rc::gen::inRange(0, kSteps + 1)), [lo, hi](int k) {
    return lo + (hi - lo) * (k / static_cast<double>(kSteps));
  });
}

/// Log-uniform on [lo, hi], 0 < lo < hi.
inline rc::Gen<double> gen_log_uniform(double lo, double hi) {
  const double a = std::log(lo), b = std::log(hi);
  return rc::gen::map(gen_uniform(0.0, 1.0), [a, b, lo, hi](double u) {
    const double x = std::exp(a + (b - a) * u);
    return x < lo ? lo : (x > hi ? hi : x);
  });
}

/// Rotation angles strictly inside (0, pi): log-uniform on [1e-12, pi - 1e-12] (small angles),
/// and pi - delta with delta log-uniform on [1e-12, 1] (angles near pi), half each.
inline rc::Gen<double> gen_angle_below_pi() {
  return rc::gen::weightedOneOf<double>(
      {{1, gen_log_uniform(1e-12, kTestPi - 1e-12)},
       {1, rc::gen::map(gen_log_uniform(1e-12, 1.0), [](double d) { return kTestPi - d; })}});
}

/// Rotation angles in [1e-12, pi]: gen_angle_below_pi, plus exactly pi one time in ten.
inline rc::Gen<double> gen_angle() {
  return rc::gen::weightedOneOf<double>({{9, gen_angle_below_pi()}, {1, rc::gen::just(kTestPi)}});
}

/// Small angles for the series branches: log-uniform on [1e-9, 0.2], and one draw in three
/// within 1e-3 of the switch theta^2 = kSeriesThetaSq = 2e-2 (theta = 0.1414).
inline rc::Gen<double> gen_small_angle() {
  const double s = std::sqrt(axxb::lie::detail::kSeriesThetaSq);
  return rc::gen::weightedOneOf<double>(
      {{2, gen_log_uniform(1e-9, 0.2)}, {1, gen_uniform(s - 1e-3, s + 1e-3)}});
}

/// Uniform unit vectors on the sphere, plus one of the six signed coordinate axes one time in
/// eight (axis-aligned rotations hit the exact-zero branches of Shepperd's method).
inline rc::Gen<Eigen::Vector3d> gen_unit_vector() {
  const rc::Gen<Eigen::Vector3d> sphere = rc::gen::apply(
      [](double z, double phi) {
        const double r = std::sqrt(std::max(0.0, 1 - z * z));
        return Eigen::Vector3d(r * std::cos(phi), r * std::sin(phi), z);
      },
      gen_uniform(-1.0, 1.0), gen_uniform(0.0, 2 * kTestPi));
  const rc::Gen<Eigen::Vector3d> axis = rc::gen::apply(
      [](int i, bool negative) {
        Eigen::Vector3d e = Eigen::Vector3d::Unit(i);
        return negative ? Eigen::Vector3d(-e) : e;
      },
      rc::gen::inRange(0, 3), rc::gen::arbitrary<bool>());
  return rc::gen::weightedOneOf<Eigen::Vector3d>({{7, sphere}, {1, axis}});
}

/// A rotation vector theta n with theta from the given angle generator.
inline rc::Gen<Eigen::Vector3d> gen_rotation_vector(rc::Gen<double> angle = gen_angle()) {
  return rc::gen::apply([](const Eigen::Vector3d& n, double t) { return Eigen::Vector3d(t * n); },
                        gen_unit_vector(), angle);
}

/// A rotation exp(theta n), theta from the given generator (default: [1e-12, pi] and pi).
inline rc::Gen<axxb::lie::So3d> gen_rotation(rc::Gen<double> angle = gen_angle()) {
  return rc::gen::map(gen_rotation_vector(angle),
                      [](const Eigen::Vector3d& w) { return axxb::lie::So3d::exp(w); });
}

/// A translation with components uniform on [-scale, scale], and the zero vector one time in 20.
inline rc::Gen<Eigen::Vector3d> gen_translation(double scale = 2.0) {
  const rc::Gen<Eigen::Vector3d> box = rc::gen::apply(
      [](double x, double y, double z) { return Eigen::Vector3d(x, y, z); },
      gen_uniform(-scale, scale), gen_uniform(-scale, scale), gen_uniform(-scale, scale));
  return rc::gen::weightedOneOf<Eigen::Vector3d>(
      {{19, box}, {1, rc::gen::just(Eigen::Vector3d(Eigen::Vector3d::Zero()))}});
}

/// A rigid motion with rotation from gen_rotation(angle) and translation from gen_translation.
inline rc::Gen<axxb::lie::Se3d> gen_pose(rc::Gen<double> angle = gen_angle(), double scale = 2.0) {
  return rc::gen::apply(
      [](const axxb::lie::So3d& R, const Eigen::Vector3d& t) { return axxb::lie::Se3d(R, t); },
      gen_rotation(angle), gen_translation(scale));
}

/// A tangent vector xi = (omega, v): omega = theta n with theta from the given generator
/// (default strictly below pi, so that log(exp(xi)) = xi), v from gen_translation(scale).
inline rc::Gen<axxb::Vector6d> gen_tangent(rc::Gen<double> angle = gen_angle_below_pi(),
                                           double scale = 2.0) {
  return rc::gen::apply(
      [](const Eigen::Vector3d& w, const Eigen::Vector3d& v) {
        axxb::Vector6d xi;
        xi << w, v;
        return xi;
      },
      gen_rotation_vector(angle), gen_translation(scale));
}

/// A 3-vector with components uniform on [-scale, scale] (no zero special case).
inline rc::Gen<Eigen::Vector3d> gen_vector3(double scale = 1.0) {
  return rc::gen::apply([](double x, double y, double z) { return Eigen::Vector3d(x, y, z); },
                        gen_uniform(-scale, scale), gen_uniform(-scale, scale),
                        gen_uniform(-scale, scale));
}

/// A 6-vector with components uniform on [-scale, scale].
inline rc::Gen<axxb::Vector6d> gen_vector6(double scale = 1.0) {
  return rc::gen::apply(
      [](const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
        axxb::Vector6d x;
        x << a, b;
        return x;
      },
      gen_vector3(scale), gen_vector3(scale));
}

}  // namespace axxb::testing
