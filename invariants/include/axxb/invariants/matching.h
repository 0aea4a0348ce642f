// axxb/invariants/matching.h: correspondence recovery for unordered motion sets by matching
// their screw invariants (docs/math.md 7 (i); Ackerman et al.), with a clean O(n^3) Hungarian
// solver.
#pragma once

#include <Eigen/Core>
#include <cstddef>
#include <utility>
#include <vector>

#include "axxb/lie/se3.h"

namespace axxb::invariants {

/// A minimum-cost assignment of rows to columns.
struct Assignment {
  /// row_to_col[i] = the column assigned to row i, or -1 when rows > columns and row i is left
  /// out. Every column is used at most once.
  std::vector<long> row_to_col;
  double total_cost = 0;  ///< sum of cost(i, row_to_col[i]) over assigned rows
};

/// Minimum-cost linear assignment on an n x m cost matrix (Hungarian algorithm / Kuhn-Munkres
/// with row potentials u and column potentials v, shortest augmenting paths; O(min^2 max)).
/// Assigns min(n, m) pairs: every row when n <= m, every column otherwise. Costs may be any
/// finite reals (negative too). An empty matrix gives an empty assignment.
/// Throws InvalidArgument on a NaN or infinite cost.
Assignment solve_assignment(const Eigen::MatrixXd& cost);

struct MatchOptions {
  /// Standard deviation of the invariants' noise in one motion (theta in rad, slide in m). The gate
  /// uses sqrt(2) times it (a difference of two noisy motions). <= 0 (default): estimated from the
  /// assigned pairs' residuals as stats::mad_sigma_about_zero / sqrt(2), i.e. 1.4826 times the
  /// median |residual| (robust while under half are wrong; docs/math.md 11 (a)), floored at
  /// relative_sigma_floor times the spread.
  double sigma_theta = 0;
  double sigma_slide = 0;
  double relative_sigma_floor = 1e-6;
  /// A pair is kept when (dtheta / (sqrt 2 sigma_theta))^2 + (dslide / (sqrt 2 sigma_slide))^2
  /// <= gate_chi2. Default: the 0.999 quantile of chi-square with 2 degrees of freedom.
  double gate_chi2 = 13.8155;
  /// When either motion's angle is within near_pi of pi, the slides are compared as |d| (the
  /// sign of d flips with n -> -n at pi, docs/math.md 7). With noise the axis sign is unreliable
  /// already at some distance from pi; 0.05 rad covers noise up to ~0.01 rad.
  double near_pi = 0.05;
};

/// The recovered correspondence.
struct Match {
  std::vector<std::pair<std::size_t, std::size_t>> pairs;  ///< (index in A, index in B), kept
  std::vector<double> chi2;                                ///< gate statistic of each kept pair
  double fraction_matched = 0;                             ///< pairs.size() / min(|A|, |B|)
  std::size_t rejected = 0;  ///< min(|A|, |B|) - pairs.size(): left without a partner
  double scale_theta = 0, scale_slide = 0;  ///< spreads over A used to scale the cost
  double sigma_theta = 0, sigma_slide = 0;  ///< noise levels used by the gate
};

/// Matches motions A_i to B_j with A_i X = X B_j (B_j = X^-1 A_i X) without knowing X:
///  1. (theta, d) of each motion (screw_invariants; |t| for pure translations);
///  2. scale each coordinate by its standard deviation over A (s_theta, s_d);
///  3. C_ij = ((theta_i - theta_j) / s_theta)^2 + ((d_i - d_j) / s_d)^2, |d| where either angle is
///     near pi (docs/math.md 7 (i));
///  4. Hungarian assignment on C; its residuals give the noise estimate (when not given);
///  5. gated assignment: Hungarian again on the chi-square costs of the gate, augmented with one
///     "no partner" column per motion of A at cost gate_chi2, so no kept pair exceeds the gate and
///     motions without a partner do not displace correct pairs. Pairs are listed by A index.
/// A coordinate whose spread over A is below 1e-12 (relative to its RMS, or absolute when 0) is
/// left out of the cost (it carries no information).
/// Throws InvalidArgument: empty A or B, non-positive gate_chi2 or relative_sigma_floor, negative
/// near_pi, NaN sigma.
/// Returns Error kAmbiguous when both coordinates have no spread over A (every motion has the same
/// invariants, so any assignment fits).
[[nodiscard]] Result<Match> match_by_invariants(const std::vector<lie::Se3d>& A,
                                                const std::vector<lie::Se3d>& B,
                                                const MatchOptions& options = {});

}  // namespace axxb::invariants
