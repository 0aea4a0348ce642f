// Hungarian assignment and invariant matching (matching.h, docs/math.md 7 (i)).
#include "axxb/invariants/matching.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>

#include "axxb/invariants/screw_invariants.h"
#include "axxb/stats/robust.h"

namespace axxb::invariants {
namespace {

// Shortest-augmenting-path Hungarian algorithm for n <= m (rows <= columns), 1-based internally
// with a virtual column 0. Each of the n phases adds one row and grows a Dijkstra-like tree over
// columns with reduced costs c(i, j) - u_i - v_j >= 0; O(n^2 m) in total.
std::vector<long> hungarian_rows_le_cols(const Eigen::MatrixXd& c) {
  const long n = c.rows(), m = c.cols();
  constexpr double kInf = std::numeric_limits<double>::infinity();
  std::vector<double> u(n + 1, 0.0), v(m + 1, 0.0), minv(m + 1);
  std::vector<long> p(m + 1, 0), way(m + 1, 0);  // p[j]: row matched to column j (0 = none)
  std::vector<char> used(m + 1);
  for (long i = 1; i <= n; ++i) {
    p[0] = i;
    long j0 = 0;
    std::fill(minv.begin(), minv.end(), kInf);
    std::fill(used.begin(), used.end(), 0);
    do {
      used[j0] = 1;
      const long i0 = p[j0];
      double delta = kInf;
      long j1 = 0;
      for (long j = 1; j <= m; ++j) {
        if (used[j]) continue;
        const double cur = c(i0 - 1, j - 1) - u[i0] - v[j];
        if (cur < minv[j]) {
          minv[j] = cur;
          way[j] = j0;
        }
        if (minv[j] < delta) {
          delta = minv[j];
          j1 = j;
        }
      }
      for (long j = 0; j <= m; ++j) {
        if (used[j]) {
          u[p[j]] += delta;
          v[j] -= delta;
        } else {
          minv[j] -= delta;
        }
      }
      j0 = j1;
    } while (p[j0] != 0);
    // Augment along the alternating path back to the virtual column.
    do {
      const long j1 = way[j0];
      p[j0] = p[j1];
      j0 = j1;
    } while (j0 != 0);
  }
  std::vector<long> row_to_col(n, -1);
  for (long j = 1; j <= m; ++j) {
    if (p[j] != 0) row_to_col[p[j] - 1] = j - 1;
  }
  return row_to_col;
}

double spread(const std::vector<double>& x) {
  double m = 0;
  for (double v : x) m += v;
  m /= static_cast<double>(x.size());
  double ss = 0;
  for (double v : x) ss += (v - m) * (v - m);
  return std::sqrt(ss / static_cast<double>(x.size()));
}

double rms(const std::vector<double>& x) {
  double ss = 0;
  for (double v : x) ss += v * v;
  return std::sqrt(ss / static_cast<double>(x.size()));
}

}  // namespace

Assignment solve_assignment(const Eigen::MatrixXd& cost) {
  if (!cost.allFinite()) throw InvalidArgument("solve_assignment: cost matrix has a NaN or inf");
  Assignment out;
  if (cost.rows() == 0 || cost.cols() == 0) {
    out.row_to_col.assign(static_cast<std::size_t>(cost.rows()), -1);
    return out;
  }
  if (cost.rows() <= cost.cols()) {
    out.row_to_col = hungarian_rows_le_cols(cost);
  } else {
    const std::vector<long> col_to_row = hungarian_rows_le_cols(cost.transpose());
    out.row_to_col.assign(static_cast<std::size_t>(cost.rows()), -1);
    for (std::size_t j = 0; j < col_to_row.size(); ++j) {
      out.row_to_col[static_cast<std::size_t>(col_to_row[j])] = static_cast<long>(j);
    }
  }
  for (std::size_t i = 0; i < out.row_to_col.size(); ++i) {
    if (out.row_to_col[i] >= 0) out.total_cost += cost(static_cast<long>(i), out.row_to_col[i]);
  }
  return out;
}

Result<Match> match_by_invariants(const std::vector<lie::Se3d>& A, const std::vector<lie::Se3d>& B,
                                  const MatchOptions& o) {
  if (A.empty() || B.empty()) throw InvalidArgument("match_by_invariants: empty motion set");
  if (!(o.gate_chi2 > 0)) throw InvalidArgument("match_by_invariants: gate_chi2 must be > 0");
  if (!(o.relative_sigma_floor > 0)) {
    throw InvalidArgument("match_by_invariants: relative_sigma_floor must be > 0");
  }
  if (!(o.near_pi >= 0)) throw InvalidArgument("match_by_invariants: near_pi must be >= 0");
  if (std::isnan(o.sigma_theta) || std::isnan(o.sigma_slide)) {
    throw InvalidArgument("match_by_invariants: sigma is NaN");
  }
  const auto invariants = [](const std::vector<lie::Se3d>& H, std::vector<double>* th,
                             std::vector<double>* d) {
    for (const lie::Se3d& h : H) {
      const ScrewInvariants s = screw_invariants(h);
      th->push_back(s.theta);
      d->push_back(s.slide);
    }
  };
  std::vector<double> tha, da, thb, db;
  invariants(A, &tha, &da);
  invariants(B, &thb, &db);

  Match out;
  out.scale_theta = spread(tha);
  out.scale_slide = spread(da);
  // A coordinate without spread carries no information; its weight goes to 0.
  const bool use_theta = out.scale_theta > 1e-12 * std::max(rms(tha), 1e-300);
  const bool use_slide = out.scale_slide > 1e-12 * std::max(rms(da), 1e-300);
  if (!use_theta && !use_slide) {
    std::ostringstream msg;
    msg << "all " << A.size() << " motions of A have the same invariants (spread theta "
        << out.scale_theta << " rad, slide " << out.scale_slide << " m): any assignment fits";
    return Error{ErrorCode::kAmbiguous, msg.str()};
  }
  const double wt = use_theta ? 1.0 / out.scale_theta : 0.0;
  const double wd = use_slide ? 1.0 / out.scale_slide : 0.0;
  const auto slide_diff = [&](std::size_t i, std::size_t j) {
    const bool near_pi = kPi - tha[i] <= o.near_pi || kPi - thb[j] <= o.near_pi;
    return near_pi ? std::abs(da[i]) - std::abs(db[j]) : da[i] - db[j];
  };
  Eigen::MatrixXd C(static_cast<long>(A.size()), static_cast<long>(B.size()));
  for (std::size_t i = 0; i < A.size(); ++i) {
    for (std::size_t j = 0; j < B.size(); ++j) {
      const double et = (tha[i] - thb[j]) * wt, ed = slide_diff(i, j) * wd;
      C(static_cast<long>(i), static_cast<long>(j)) = et * et + ed * ed;
    }
  }
  const Assignment asg = solve_assignment(C);

  std::vector<double> rt, rd;
  for (std::size_t i = 0; i < A.size(); ++i) {
    const long j = asg.row_to_col[i];
    if (j < 0) continue;
    rt.push_back(tha[i] - thb[static_cast<std::size_t>(j)]);
    rd.push_back(slide_diff(i, static_cast<std::size_t>(j)));
  }
  // Noise per motion: given, or the MAD sigma of the assigned differences (about zero: a
  // correct pair's difference has mean 0) / sqrt(2), a difference holding two motions' noise.
  const auto sigma = [&](double given, const std::vector<double>& r, double scale) {
    const double est = given > 0 ? given : stats::mad_sigma_about_zero(r) / std::sqrt(2.0);
    return std::max(est, o.relative_sigma_floor * std::max(scale, 1e-300));
  };
  out.sigma_theta = sigma(o.sigma_theta, rt, out.scale_theta);
  out.sigma_slide = sigma(o.sigma_slide, rd, out.scale_slide);
  const double gt = use_theta ? 1.0 / (std::sqrt(2.0) * out.sigma_theta) : 0.0;
  const double gd = use_slide ? 1.0 / (std::sqrt(2.0) * out.sigma_slide) : 0.0;
  // Second pass: the assignment again, in chi-square units, with one "no partner" column per row
  // at cost gate_chi2. A pair costlier than the gate is never chosen, and a motion without a
  // partner can no longer displace correct pairs along a chain of near ties (which the complete
  // assignment of the first pass does when some motions have no partner).
  const long na = static_cast<long>(A.size()), nb = static_cast<long>(B.size());
  Eigen::MatrixXd G(na, nb + na);
  G.rightCols(na).setConstant(o.gate_chi2);
  for (long i = 0; i < na; ++i) {
    for (long j = 0; j < nb; ++j) {
      const double et = (tha[static_cast<std::size_t>(i)] - thb[static_cast<std::size_t>(j)]) * gt;
      const double ed = slide_diff(static_cast<std::size_t>(i), static_cast<std::size_t>(j)) * gd;
      G(i, j) = et * et + ed * ed;
    }
  }
  const Assignment gated = solve_assignment(G);
  for (std::size_t i = 0; i < A.size(); ++i) {
    const long j = gated.row_to_col[i];
    if (j >= 0 && j < nb && G(static_cast<long>(i), j) <= o.gate_chi2) {
      out.pairs.emplace_back(i, static_cast<std::size_t>(j));
      out.chi2.push_back(G(static_cast<long>(i), j));
    }
  }
  out.rejected = std::min(A.size(), B.size()) - out.pairs.size();
  out.fraction_matched =
      static_cast<double>(out.pairs.size()) / static_cast<double>(std::min(A.size(), B.size()));
  return out;
}

}  // namespace axxb::invariants
