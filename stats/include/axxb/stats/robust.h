// axxb/stats/robust.h: the robust-statistics primitives every module shares: the median, the
// median absolute deviation (MAD) as a normal-consistent sigma, and the one MAD-to-sigma constant.
//
// Why one definition: the modules used to carry private copies, some returning the "upper
// element" v[n/2] after nth_element and some the mean of the two middle values. For an even n
// the two differ by half the gap between the middle order statistics, so two modules could
// disagree on the same data. The formulas are stated in docs/math.md 11 (a).
#pragma once

#include <vector>

namespace axxb::stats {

/// 1 / Phi^-1(3/4), Phi the standard normal CDF: for a normal distribution with standard
/// deviation sigma the MAD is sigma Phi^-1(3/4) = 0.6745 sigma, so sigma = kMadToSigma * MAD.
/// The value is the double closest to 1 / 0.674489750196081743...
inline constexpr double kMadToSigma = 1.482602218505602;

/// The median of values: for an odd count n the middle order statistic x_(n/2); for an even
/// count the mean of the two middle ones, (x_(n/2-1) + x_(n/2)) / 2 (0-based order statistics).
/// The "upper element" x_(n/2) that earlier copies returned is larger by half the gap
/// (x_(n/2) - x_(n/2-1)) / 2 for even n and equal for odd n.
/// Returns NaN for an empty set or when any value is NaN (no ordering exists). O(n): the copy
/// is partially ordered by nth_element.
double median(std::vector<double> values);

/// kMadToSigma * median(|x_i - median(x)|): a standard deviation estimate that ignores up to
/// half of the values being wild (breakdown point 1/2), consistent for normal data.
/// NaN for an empty set or any NaN value.
double mad_sigma(std::vector<double> values);

/// kMadToSigma * median(|x_i|): the MAD taken about zero instead of the median, for residuals
/// whose centre is zero by construction (differences of matched invariants, whitened residuals).
/// Taking it about the data's own median would absorb a real bias into the centre and report
/// a smaller sigma. NaN for an empty set or any NaN value.
double mad_sigma_about_zero(std::vector<double> values);

}  // namespace axxb::stats
