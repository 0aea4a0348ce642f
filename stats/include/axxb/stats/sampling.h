// axxb/stats/sampling.h: portable, seeded random draws on R^n and SO(3).
//
// Every function takes the caller's uniform random bit generator (URBG), e.g. std::mt19937_64,
// so a fixed seed reproduces the draws. The distributions of <random> (std::normal_distribution,
// std::uniform_real_distribution) are implementation-defined, so the same seed gives different
// numbers under libstdc++ and libc++. The draws here are built from raw generator output by fixed
// formulas instead, so a seed gives the same numbers on every standard library (up to the last
// bits of std::log/std::sin/std::cos, which libm does not pin down).
//
// Header-only and free of RapidCheck: user code and property tests can both use it.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <random>
#include <type_traits>

#include "axxb/lie/so3.h"

namespace axxb::stats {

namespace detail {
/// 64 uniform random bits from a URBG whose range is [0, 2^32 - 1] or [0, 2^64 - 1] (the
/// Mersenne twisters, std::random_device on common platforms, most PCG/xoshiro engines). Other
/// ranges fall back to std::generate_canonical, which is correct but not portable bit for bit.
template <typename URBG>
std::uint64_t random_bits64(URBG& rng) {
  using R = typename URBG::result_type;
  static_assert(std::is_unsigned_v<R>, "URBG must produce unsigned integers");
  if constexpr (URBG::min() == 0 && URBG::max() == std::numeric_limits<std::uint64_t>::max()) {
    return static_cast<std::uint64_t>(rng());
  } else if constexpr (URBG::min() == 0 &&
                       URBG::max() == std::numeric_limits<std::uint32_t>::max()) {
    const std::uint64_t hi = static_cast<std::uint64_t>(rng());
    const std::uint64_t lo = static_cast<std::uint64_t>(rng());
    return (hi << 32) | lo;
  } else {
    // Some implementations of generate_canonical can return exactly 1 (LWG 2524): clamp.
    const double u = std::min(std::generate_canonical<double, 64>(rng), 0x1.fffffffffffffp-1);
    return static_cast<std::uint64_t>(u * 0x1.0p64);
  }
}
}  // namespace detail

/// Uniform on the open interval (0, 1): (k + 1/2) 2^-53 with k the top 53 random bits. Never
/// returns 0 or 1, so log(u) and 1/u are always finite.
template <typename URBG>
double uniform01(URBG& rng) {
  const std::uint64_t k = detail::random_bits64(rng) >> 11;
  return (static_cast<double>(k) + 0.5) * 0x1.0p-53;
}

/// Uniform on [lo, hi): lo + (hi - lo) u. Throws InvalidArgument unless lo <= hi, both finite.
template <typename URBG>
double uniform(URBG& rng, double lo, double hi) {
  if (!(lo <= hi) || !std::isfinite(lo) || !std::isfinite(hi)) {
    throw InvalidArgument("uniform: need finite lo <= hi");
  }
  return lo + (hi - lo) * uniform01(rng);
}

/// A standard normal N(0, 1) draw by the Box-Muller transform sqrt(-2 ln u1) cos(2 pi u2)
/// (one draw per two uniforms; the sine half is discarded so the function keeps no state).
template <typename URBG>
double standard_normal(URBG& rng) {
  const double u1 = uniform01(rng);
  const double u2 = uniform01(rng);
  return std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * kPi * u2);
}

/// A vector of N independent N(0, 1) draws.
template <int N, typename URBG>
Eigen::Matrix<double, N, 1> standard_normal_vector(URBG& rng) {
  Eigen::Matrix<double, N, 1> z;
  for (int i = 0; i < N; ++i) z(i) = standard_normal(rng);
  return z;
}

/// A unit vector uniform on the sphere S^2 (normalized 3D Gaussian; redrawn in the
/// probability-zero case |g| < 1e-150).
template <typename URBG>
Eigen::Vector3d random_unit_vector(URBG& rng) {
  for (;;) {
    const Eigen::Vector3d g = standard_normal_vector<3>(rng);
    const double n = g.norm();
    if (n > 1e-150) return g / n;
  }
}

/// A unit quaternion uniform on S^3, i.e. a rotation uniform on SO(3) under the Haar measure
/// (Shoemake 1992, "Uniform random rotations", Graphics Gems III):
///   q = (sqrt(1-u1) sin(2 pi u2), sqrt(1-u1) cos(2 pi u2), sqrt(u1) sin(2 pi u3),
///        sqrt(u1) cos(2 pi u3))   as (x, y, z, w),
/// with u1, u2, u3 uniform on (0, 1). Sign chosen so that w >= 0 (q and -q are the same rotation).
template <typename URBG>
Eigen::Quaterniond uniform_quaternion(URBG& rng) {
  const double u1 = uniform01(rng), u2 = uniform01(rng), u3 = uniform01(rng);
  const double a = std::sqrt(1.0 - u1), b = std::sqrt(u1);
  Eigen::Quaterniond q(b * std::cos(2.0 * kPi * u3), a * std::sin(2.0 * kPi * u2),
                       a * std::cos(2.0 * kPi * u2), b * std::sin(2.0 * kPi * u3));
  q.normalize();
  if (q.w() < 0) q.coeffs() = -q.coeffs();
  return q;
}

/// A rotation uniform on SO(3) (Haar measure), by Shoemake's method (uniform_quaternion). Its
/// angle has density (1 - cos theta)/pi on [0, pi] and its axis is uniform on the sphere.
template <typename URBG>
lie::So3d uniform_rotation(URBG& rng) {
  return lie::So3d::unchecked(uniform_quaternion(rng).toRotationMatrix());
}

}  // namespace axxb::stats
