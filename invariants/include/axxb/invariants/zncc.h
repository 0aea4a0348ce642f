// axxb/invariants/zncc.h: zero-normalized cross-correlation (ZNCC), the similarity score of the
// time alignment (time_alignment.h; docs/math.md 12 (b)).
//
// Contract, shared by every ZNCC the library computes (per lag by direct sums, all lags by FFT,
// and over continuous offsets):
//  * over the n pairs (x_i, y_i) of an overlap,
//      r = sum (x_i - mx)(y_i - my) / sqrt(sum (x_i - mx)^2 sum (y_i - my)^2),
//    mx, my the means over the same n pairs (not over each whole signal), so r is invariant to
//    an offset and a positive scale of either signal, and r in [-1, 1] (clamped: rounding can
//    step past 1 by an ulp);
//  * undefined, returned as kZnccUndefined (-infinity, below every defined score, so a search
//    for the maximum never picks it): fewer than max(min_count, 1) pairs, or a flat side, i.e. a
//    centred sum of squares not above floor * n (floor 0 by default: exactly constant). A
//    constant signal has no shape to align, so it is refused rather than scored 0 or NaN.
#pragma once

#include <cstddef>
#include <limits>
#include <vector>

namespace axxb::invariants {

/// The score of an undefined ZNCC (too few pairs or a flat side): -infinity.
inline constexpr double kZnccUndefined = -std::numeric_limits<double>::infinity();

/// Raw sums over the n pairs of one overlap. Centred sums (sx = sy = 0 after subtracting the
/// overlap means) are the accurate form; uncentred ones are what an FFT delivers for all lags.
struct ZnccMoments {
  double count = 0;  ///< n, the number of pairs
  double sx = 0;     ///< sum x_i
  double sy = 0;     ///< sum y_i
  double sxx = 0;    ///< sum x_i^2
  double syy = 0;    ///< sum y_i^2
  double sxy = 0;    ///< sum x_i y_i
};

/// r = (sxy - sx sy / n) / sqrt(vx vy), vx = sxx - sx^2 / n, vy = syy - sy^2 / n, clamped to
/// [-1, 1]. kZnccUndefined when n < max(min_count, 1), !(vx > floor_x n) or !(vy > floor_y n).
/// floor_x, floor_y (variance per pair) let a caller whose sums carry rounding noise (the FFT's,
/// ~eps n max|x|^2) treat a nearly flat overlap as flat.
double zncc_from_moments(const ZnccMoments& m, std::size_t min_count, double floor_x = 0,
                         double floor_y = 0);

/// ZNCC of paired samples x[i], y[i], i < x.size(), by two passes (means first, then centred
/// sums). Throws InvalidArgument when the sizes differ.
double zncc(const std::vector<double>& x, const std::vector<double>& y, std::size_t min_count);

/// ZNCC of masked signals at an integer lag: the pairs (x[j + lag], y[j]) over every j with both
/// samples inside their signals and marked valid (nonzero), by two passes. *overlap (if given)
/// receives the number of such pairs. Throws InvalidArgument when a value and mask size differ.
double zncc_at_lag(const std::vector<double>& x, const std::vector<char>& x_valid,
                   const std::vector<double>& y, const std::vector<char>& y_valid, long lag,
                   std::size_t min_count, std::size_t* overlap = nullptr);

}  // namespace axxb::invariants
