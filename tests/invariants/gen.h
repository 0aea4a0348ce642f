// tests/invariants/gen.h: the few RapidCheck generators the invariants tests need (uniform
// doubles from uniform integers, as STYLE.md recommends; log-uniform angles that reach 0 and pi).
#pragma once

#include <rapidcheck.h>

#include <Eigen/Core>
#include <cmath>

#include "axxb/lie/se3.h"

namespace axxb::invtest {

/// Uniform on [lo, hi] (2^30 + 1 equally spaced values).
inline rc::Gen<double> uniform(double lo, double hi) {
  constexpr int kSteps = 1 << 30;
  return rc::gen::map(rc::gen::resize(100, rc::gen::inRange(0, kSteps + 1)), [lo, hi](int k) {
    return lo + (hi - lo) * (k / static_cast<double>(kSteps));
  });
}

/// Log-uniform on [lo, hi], 0 < lo < hi.
inline rc::Gen<double> log_uniform(double lo, double hi) {
  const double a = std::log(lo), b = std::log(hi);
  return rc::gen::map(uniform(0.0, 1.0), [a, b](double u) { return std::exp(a + (b - a) * u); });
}

/// Angles in (0, pi): log-uniform in [1e-9, pi - 1e-9] half the time, pi - delta with delta
/// log-uniform in [1e-8, 1] otherwise.
inline rc::Gen<double> angle() {
  return rc::gen::weightedOneOf<double>(
      {{1, log_uniform(1e-9, kPi - 1e-9)},
       {1, rc::gen::map(log_uniform(1e-8, 1.0), [](double d) { return kPi - d; })}});
}

/// Uniform unit vectors.
inline rc::Gen<Eigen::Vector3d> unit_vector() {
  return rc::gen::apply(
      [](double z, double phi) {
        const double r = std::sqrt(std::max(0.0, 1 - z * z));
        return Eigen::Vector3d(r * std::cos(phi), r * std::sin(phi), z);
      },
      uniform(-1.0, 1.0), uniform(0.0, 2 * kPi));
}

inline rc::Gen<Eigen::Vector3d> vector3(double scale) {
  return rc::gen::apply([](double x, double y, double z) { return Eigen::Vector3d(x, y, z); },
                        uniform(-scale, scale), uniform(-scale, scale), uniform(-scale, scale));
}

/// A pose with rotation angle from `angle_gen` and translation components in [-scale, scale].
inline rc::Gen<lie::Se3d> pose(rc::Gen<double> angle_gen, double scale) {
  return rc::gen::apply(
      [](double th, const Eigen::Vector3d& n, const Eigen::Vector3d& t) {
        return lie::Se3d(lie::So3d::exp(th * n), t);
      },
      angle_gen, unit_vector(), vector3(scale));
}

}  // namespace axxb::invtest
