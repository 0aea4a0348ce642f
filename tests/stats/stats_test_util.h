// tests/stats/stats_test_util.h: small helpers shared by the stats tests.
//
// Property tests draw a 64-bit seed and a few parameters from RapidCheck and build their data
// with axxb/stats/random.h from std::mt19937_64(seed): RapidCheck controls the case (and
// reproduces it from RC_PARAMS), the library's own seeded generators build the sets.
#pragma once

#include <rapidcheck.h>

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <random>
#include <vector>

#include "axxb/lie/se3.h"

namespace axxb::stats::testing {

/// Uniform integer in [lo, hi) independent of RapidCheck's size parameter (STYLE.md: inRange
/// scales with size unless resized).
inline rc::Gen<std::int64_t> gen_int(std::int64_t lo, std::int64_t hi) {
  return rc::gen::resize(100, rc::gen::inRange<std::int64_t>(lo, hi));
}

/// A seed for std::mt19937_64.
inline rc::Gen<std::uint64_t> gen_seed() {
  return rc::gen::map(gen_int(0, std::int64_t(1) << 62),
                      [](std::int64_t k) { return static_cast<std::uint64_t>(k); });
}

/// Uniform on [lo, hi].
inline rc::Gen<double> gen_real(double lo, double hi) {
  constexpr std::int64_t kSteps = std::int64_t(1) << 40;
  return rc::gen::map(gen_int(0, kSteps + 1), [lo, hi](std::int64_t k) {
    return lo + (hi - lo) * (static_cast<double>(k) / static_cast<double>(kSteps));
  });
}

/// Log-uniform on [lo, hi], 0 < lo < hi.
inline rc::Gen<double> gen_log_real(double lo, double hi) {
  return rc::gen::map(gen_real(std::log(lo), std::log(hi)),
                      [lo, hi](double a) { return std::min(hi, std::max(lo, std::exp(a))); });
}

/// |log^v(A^-1 B)|: the distance between two poses in exponential coordinates.
inline double pose_distance(const lie::Se3d& A, const lie::Se3d& B) {
  return (A.inverse() * B).log().norm();
}

/// Relative Frobenius distance |A - B| / max(|B|, 1e-12). The floor is far below every
/// covariance the tests build (variances >= 1e-4), and far above the rounding-level covariance
/// (~1e-31) of a set that holds one distinct pose, which has no meaningful relative error.
template <typename DA, typename DB>
double relative_error(const Eigen::MatrixBase<DA>& A, const Eigen::MatrixBase<DB>& B) {
  return (A - B).norm() / std::max(B.norm(), 1e-12);
}

/// A copy of v in a seeded random order.
template <typename T>
std::vector<T> shuffled(std::vector<T> v, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  // Fisher-Yates with the library's portable uniform integer draw would be overkill here: the
  // order only has to differ from the input, not be reproducible across standard libraries.
  std::shuffle(v.begin(), v.end(), rng);
  return v;
}

}  // namespace axxb::stats::testing
