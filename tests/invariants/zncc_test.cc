// Tests of the zero-normalized cross-correlation (axxb/invariants/zncc.h; docs/math.md 12 (b)).
#include "axxb/invariants/zncc.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <vector>

#include "axxb/lie/core.h"

namespace axxb::invariants {
namespace {

// A correlation of a signal with an exact affine copy of itself is 1 up to the rounding of the
// centred sums (a few ulps).
constexpr double kRounding = 1e-14;

std::vector<double> noise_signal(std::size_t n, unsigned seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> g(0, 1);
  std::vector<double> v(n);
  for (double& x : v) x = g(rng);
  return v;
}

TEST(Zncc, AffineCopyGivesOneAndNegatedCopyMinusOne) {
  const std::vector<double> x = noise_signal(50, 1);
  std::vector<double> up(x.size()), down(x.size());
  for (std::size_t i = 0; i < x.size(); ++i) {
    up[i] = 3 * x[i] + 7;
    down[i] = -0.5 * x[i] + 1;
  }
  EXPECT_NEAR(zncc(x, up, 2), 1.0, kRounding);
  EXPECT_NEAR(zncc(x, down, 2), -1.0, kRounding);
  EXPECT_LE(zncc(x, up, 2), 1.0);  // clamped
  EXPECT_GE(zncc(x, down, 2), -1.0);
}

TEST(Zncc, ExactSmallCase) {
  // x = (1, 2, 3), y = (1, 3, 2): centred (-1, 0, 1) and (-1, 1, 0): r = 1 / sqrt(2 * 2) = 1/2.
  EXPECT_DOUBLE_EQ(zncc({1, 2, 3}, {1, 3, 2}, 1), 0.5);
}

TEST(Zncc, ShiftedCopyPeaksAtTheShift) {
  // y[j] = x[j + 7]: the pairs (x[j + L], y[j]) coincide at L = 7.
  const std::vector<double> x = noise_signal(200, 2);
  constexpr long kShift = 7;
  std::vector<double> y(x.begin() + kShift, x.begin() + kShift + 150);
  const std::vector<char> vx(x.size(), 1), vy(y.size(), 1);
  std::size_t overlap = 0;
  EXPECT_NEAR(zncc_at_lag(x, vx, y, vy, kShift, 10, &overlap), 1.0, kRounding);
  EXPECT_EQ(overlap, y.size());
  for (long L = -20; L <= 40; ++L) {
    if (L != kShift) {
      EXPECT_LT(zncc_at_lag(x, vx, y, vy, L, 10), 0.5) << L;
    }
  }
  // Negated copy: -1 at the shift.
  for (double& v : y) v = -v;
  EXPECT_NEAR(zncc_at_lag(x, vx, y, vy, kShift, 10), -1.0, kRounding);
}

TEST(Zncc, MaskedSamplesAreLeftOutOfTheOverlap) {
  const std::vector<double> x = noise_signal(100, 3);
  std::vector<double> y = x;
  std::vector<char> vx(x.size(), 1), vy(y.size(), 1);
  // Corrupt samples that the mask hides: the score stays exactly that of the clean pairs.
  for (std::size_t j = 10; j < 20; ++j) {
    y[j] = 1e6;
    vy[j] = 0;
  }
  std::size_t overlap = 0;
  EXPECT_NEAR(zncc_at_lag(x, vx, y, vy, 0, 10, &overlap), 1.0, kRounding);
  EXPECT_EQ(overlap, 90u);
  // Lag 5: j in [0, 95), minus the 10 masked eye samples.
  zncc_at_lag(x, vx, y, vy, 5, 10, &overlap);
  EXPECT_EQ(overlap, 85u);
}

TEST(Zncc, ConstantSignalIsRefused) {
  const std::vector<double> x = noise_signal(30, 4), flat(30, 2.5);
  EXPECT_EQ(zncc(x, flat, 2), kZnccUndefined);
  EXPECT_EQ(zncc(flat, x, 2), kZnccUndefined);
  const std::vector<char> v(30, 1);
  EXPECT_EQ(zncc_at_lag(x, v, flat, v, 0, 2), kZnccUndefined);
  EXPECT_TRUE(std::isinf(kZnccUndefined) && kZnccUndefined < 0);
}

TEST(Zncc, TooFewPairsAreRefused) {
  const std::vector<double> x = noise_signal(30, 5), y = noise_signal(30, 6);
  EXPECT_EQ(zncc(x, y, 31), kZnccUndefined);
  EXPECT_TRUE(std::isfinite(zncc(x, y, 30)));
  EXPECT_EQ(zncc({}, {}, 0), kZnccUndefined);  // min_count 0 still needs one pair
  const std::vector<char> v(30, 1);
  std::size_t overlap = 99;
  // Lag 25 leaves 5 pairs; lag 30 none.
  EXPECT_EQ(zncc_at_lag(x, v, y, v, 25, 6, &overlap), kZnccUndefined);
  EXPECT_EQ(overlap, 5u);
  EXPECT_EQ(zncc_at_lag(x, v, y, v, 30, 0, &overlap), kZnccUndefined);
  EXPECT_EQ(overlap, 0u);
}

TEST(Zncc, MomentsFormAgreesWithTwoPassAndHonoursTheFloor) {
  const std::vector<double> x = noise_signal(64, 7), y = noise_signal(64, 8);
  ZnccMoments m;
  m.count = 64;
  for (std::size_t i = 0; i < x.size(); ++i) {
    m.sx += x[i];
    m.sy += y[i];
    m.sxx += x[i] * x[i];
    m.syy += y[i] * y[i];
    m.sxy += x[i] * y[i];
  }
  // Uncentred sums of unit-variance data lose only a few ulps here.
  EXPECT_NEAR(zncc_from_moments(m, 1), zncc(x, y, 1), 1e-13);
  // A variance floor above the data's per-pair variance (~1) makes the pair flat.
  EXPECT_EQ(zncc_from_moments(m, 1, 100.0, 0.0), kZnccUndefined);
  EXPECT_EQ(zncc_from_moments(m, 65), kZnccUndefined);
}

TEST(Zncc, SizeMismatchThrows) {
  EXPECT_THROW(zncc({1, 2}, {1, 2, 3}, 1), InvalidArgument);
  const std::vector<double> x(3, 0.0);
  EXPECT_THROW(zncc_at_lag(x, std::vector<char>(2, 1), x, std::vector<char>(3, 1), 0, 1),
               InvalidArgument);
}

}  // namespace
}  // namespace axxb::invariants
