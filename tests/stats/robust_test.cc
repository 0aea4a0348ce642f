// Tests of the robust-statistics primitives (axxb/stats/robust.h; docs/math.md 11 (a)).
#include "axxb/stats/robust.h"

#include <gtest/gtest.h>
#include <rapidcheck/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

#include "stats_test_util.h"

namespace axxb::stats {
namespace {

using testing::gen_int;
using testing::gen_real;
using testing::gen_seed;

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// n values drawn uniformly in [-scale, scale] from a seeded generator.
std::vector<double> uniform_values(std::uint64_t seed, std::size_t n, double scale) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(-scale, scale);
  std::vector<double> v(n);
  for (double& x : v) x = u(rng);
  return v;
}

TEST(Median, OddCountIsTheMiddleValue) {
  EXPECT_EQ(median({3.0}), 3.0);
  EXPECT_EQ(median({5.0, -1.0, 2.0}), 2.0);
  EXPECT_EQ(median({9.0, 1.0, 7.0, 3.0, 5.0}), 5.0);
}

TEST(Median, EvenCountIsTheMeanOfTheTwoMiddleValues) {
  EXPECT_EQ(median({1.0, 2.0}), 1.5);
  EXPECT_EQ(median({4.0, 1.0, 3.0, 2.0}), 2.5);
  // The former "upper element" v[n/2] after nth_element gave 3 here: half the gap (1) more.
  EXPECT_EQ(median({10.0, 1.0, 3.0, 0.0}), 2.0);
  EXPECT_EQ(median({-2.0, -2.0}), -2.0);
}

TEST(Median, EmptyOrNaNGivesNaN) {
  EXPECT_TRUE(std::isnan(median({})));
  EXPECT_TRUE(std::isnan(median({1.0, kNaN, 2.0})));
  EXPECT_TRUE(std::isnan(mad_sigma({})));
  EXPECT_TRUE(std::isnan(mad_sigma({kNaN})));
  EXPECT_TRUE(std::isnan(mad_sigma_about_zero({})));
  EXPECT_TRUE(std::isnan(mad_sigma_about_zero({0.0, kNaN})));
}

TEST(MadSigma, ExactSmallCases) {
  // {1, 2, 3, 4, 100}: median 3, deviations {2, 1, 0, 1, 97}, MAD 1.
  EXPECT_EQ(mad_sigma({1.0, 2.0, 3.0, 4.0, 100.0}), kMadToSigma);
  // About zero: |x| = {1, 2, 3, 4, 100}, median 3.
  EXPECT_EQ(mad_sigma_about_zero({1.0, -2.0, 3.0, -4.0, 100.0}), 3 * kMadToSigma);
  // Even count: deviations of {0, 1, 2, 3} about 1.5 are {1.5, 0.5, 0.5, 1.5}, MAD 1.
  EXPECT_EQ(mad_sigma({0.0, 1.0, 2.0, 3.0}), kMadToSigma);
  EXPECT_EQ(mad_sigma({7.0, 7.0, 7.0}), 0.0);
}

TEST(MadSigma, ConstantIsTheReciprocalOfTheNormalQuartile) {
  // Phi(0.6744897501960817) = 3/4: erfc(-z / sqrt 2) / 2 at z = 1 / kMadToSigma.
  const double z = 1.0 / kMadToSigma;
  EXPECT_NEAR(0.5 * std::erfc(-z / std::sqrt(2.0)), 0.75, 1e-15);
}

TEST(MadSigma, ConsistentForNormalData) {
  // 200001 N(0, 2^2) draws: the MAD sigma's relative standard error is about 1.17 / sqrt(n),
  // 0.26 %; 1.5 % is ~6 standard errors.
  std::mt19937_64 rng(3);
  std::normal_distribution<double> g(5.0, 2.0);
  std::vector<double> v(200001);
  for (double& x : v) x = g(rng);
  EXPECT_NEAR(mad_sigma(v), 2.0, 0.03);
}

// The median does not depend on the order of the values.
RC_GTEST_PROP(MedianProperty, OrderIndependent, ()) {
  const std::uint64_t seed = *gen_seed();
  const std::size_t n = static_cast<std::size_t>(*gen_int(1, 60));
  std::vector<double> v = uniform_values(seed, n, 10.0);
  const double m = median(v);
  std::mt19937_64 rng(seed + 1);
  std::shuffle(v.begin(), v.end(), rng);
  RC_ASSERT(median(v) == m);
}

// Against the definition on a fully sorted copy.
RC_GTEST_PROP(MedianProperty, MatchesSortedDefinition, ()) {
  const std::uint64_t seed = *gen_seed();
  const std::size_t n = static_cast<std::size_t>(*gen_int(1, 60));
  std::vector<double> v = uniform_values(seed, n, 10.0);
  // Duplicates half the time: ties must not move the result.
  if (seed % 2 == 0) {
    for (std::size_t i = 1; i < n; i += 3) v[i] = v[i - 1];
  }
  std::vector<double> s = v;
  std::sort(s.begin(), s.end());
  const double expected = n % 2 == 1 ? s[n / 2] : 0.5 * (s[n / 2 - 1] + s[n / 2]);
  RC_ASSERT(median(v) == expected);
}

// At least half of the values lie on each side of the median (its defining property).
RC_GTEST_PROP(MedianProperty, HalfOnEachSide, ()) {
  const std::uint64_t seed = *gen_seed();
  const std::size_t n = static_cast<std::size_t>(*gen_int(1, 60));
  const std::vector<double> v = uniform_values(seed, n, 10.0);
  const double m = median(v);
  const auto below = std::count_if(v.begin(), v.end(), [m](double x) { return x <= m; });
  const auto above = std::count_if(v.begin(), v.end(), [m](double x) { return x >= m; });
  RC_ASSERT(2 * static_cast<std::size_t>(below) >= n);
  RC_ASSERT(2 * static_cast<std::size_t>(above) >= n);
}

// median(a x + b) = a median(x) + b and mad_sigma(a x + b) = |a| mad_sigma(x), up to rounding
// of the affine map (a relative few ulps of the values' scale).
RC_GTEST_PROP(MadSigmaProperty, AffineEquivariant, ()) {
  const std::uint64_t seed = *gen_seed();
  const std::size_t n = static_cast<std::size_t>(*gen_int(1, 60));
  const double a = *gen_real(-5.0, 5.0), b = *gen_real(-100.0, 100.0);
  const std::vector<double> v = uniform_values(seed, n, 10.0);
  std::vector<double> w(n);
  for (std::size_t i = 0; i < n; ++i) w[i] = a * v[i] + b;
  const double tol = 1e-12 * (1 + std::abs(b) + 10 * std::abs(a));
  RC_ASSERT(std::abs(median(w) - (a * median(v) + b)) <= tol);
  RC_ASSERT(std::abs(mad_sigma(w) - std::abs(a) * mad_sigma(v)) <= 2 * kMadToSigma * tol);
}

// Fewer than half the values replaced by wild ones cannot push the median outside the range
// of the clean values (breakdown point 1/2), and the MAD sigma stays below the clean range.
RC_GTEST_PROP(MadSigmaProperty, MinorityOfOutliersIsBounded, ()) {
  const std::uint64_t seed = *gen_seed();
  const std::size_t n = static_cast<std::size_t>(*gen_int(3, 60));
  std::vector<double> v = uniform_values(seed, n, 1.0);
  const std::size_t wild = (n - 1) / 2;
  std::vector<double> clean(v.begin() + static_cast<std::ptrdiff_t>(wild), v.end());
  const auto [lo, hi] = std::minmax_element(clean.begin(), clean.end());
  for (std::size_t i = 0; i < wild; ++i) v[i] = (i % 2 == 0 ? 1e12 : -1e12) * (1.0 + i);
  const double m = median(v);
  RC_ASSERT(m >= *lo);
  RC_ASSERT(m <= *hi);
  RC_ASSERT(mad_sigma(v) <= kMadToSigma * 2 * (*hi - *lo) + 1e-300);
}

// About zero equals about the median when the median is 0: symmetric sets {x, -x}.
RC_GTEST_PROP(MadSigmaProperty, AboutZeroMatchesAboutMedianForSymmetricSets, ()) {
  const std::uint64_t seed = *gen_seed();
  const std::size_t n = static_cast<std::size_t>(*gen_int(1, 30));
  std::vector<double> v = uniform_values(seed, n, 10.0);
  for (std::size_t i = 0; i < n; ++i) v.push_back(-v[i]);
  RC_ASSERT(median(v) == 0.0);
  RC_ASSERT(mad_sigma(v) == mad_sigma_about_zero(v));
}

}  // namespace
}  // namespace axxb::stats
