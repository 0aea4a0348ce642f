// Data selection (selection.h, Ma and Chirikjian's review, Section 4.1).
#include "axxb/invariants/selection.h"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <random>
#include <sstream>

namespace axxb::invariants {
namespace {

void validate(const SelectionOptions& o) {
  if (!(o.min_angle > 0) || !(o.max_angle <= kPi) || !(o.min_angle <= o.max_angle)) {
    std::ostringstream msg;
    msg << "selection: need 0 < min_angle <= max_angle <= pi, got " << o.min_angle << ", "
        << o.max_angle;
    throw InvalidArgument(msg.str());
  }
  if (!(o.min_axis_angle > 0) || !(o.min_axis_angle <= 0.5 * kPi)) {
    throw InvalidArgument("selection: min_axis_angle must be in (0, pi/2]");
  }
}

Eigen::Vector3d axis_of(const lie::Se3d& A) {
  const Eigen::Vector3d w = A.so3().log();
  const double n = w.norm();
  if (!(n > 0)) throw InvalidArgument("selection: a motion without rotation has no axis");
  return w / n;
}

double line_angle(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  return std::atan2(a.cross(b).norm(), std::abs(a.dot(b)));
}

// Uniform double in [0, 1) from 53 bits of the generator: the same on every standard library,
// unlike std::uniform_real_distribution.
double uniform01(std::mt19937_64& rng) { return static_cast<double>(rng() >> 11) * 0x1.0p-53; }

}  // namespace

double axis_angle(const lie::Se3d& A1, const lie::Se3d& A2) {
  return line_angle(axis_of(A1), axis_of(A2));
}

bool well_conditioned(const lie::Se3d& A, const SelectionOptions& o) {
  validate(o);
  const double th = A.so3().angle();
  return th >= o.min_angle && th <= o.max_angle;
}

Result<std::vector<std::pair<std::size_t, std::size_t>>> well_conditioned_pairs(
    const std::vector<lie::Se3d>& A, const SelectionOptions& o) {
  validate(o);
  std::vector<std::size_t> good;
  std::vector<Eigen::Vector3d> axes;
  for (std::size_t i = 0; i < A.size(); ++i) {
    const double th = A[i].so3().angle();
    if (th >= o.min_angle && th <= o.max_angle) {
      good.push_back(i);
      axes.push_back(axis_of(A[i]));
    }
  }
  std::vector<std::pair<std::size_t, std::size_t>> pairs;
  double best = 0;
  for (std::size_t a = 0; a < good.size(); ++a) {
    for (std::size_t b = a + 1; b < good.size(); ++b) {
      const double ang = line_angle(axes[a], axes[b]);
      best = std::max(best, ang);
      if (ang >= o.min_axis_angle) pairs.emplace_back(good[a], good[b]);
    }
  }
  if (pairs.empty()) {
    std::ostringstream msg;
    msg << good.size() << " of " << A.size() << " motions have angles in [" << o.min_angle << ", "
        << o.max_angle << "] rad, and the largest angle between their axes is " << best << " rad < "
        << o.min_axis_angle << ": no well-conditioned pair";
    return Error{ErrorCode::kDegenerateMotion, msg.str()};
  }
  return pairs;
}

Result<std::vector<std::size_t>> select_well_conditioned(const std::vector<lie::Se3d>& A,
                                                         const SelectionOptions& o) {
  auto pairs = well_conditioned_pairs(A, o);
  if (!pairs.ok()) return pairs.error();
  std::vector<char> used(A.size(), 0);
  for (const auto& p : *pairs) used[p.first] = used[p.second] = 1;
  std::vector<std::size_t> out;
  for (std::size_t i = 0; i < A.size(); ++i) {
    if (used[i]) out.push_back(i);
  }
  return out;
}

Result<std::vector<std::size_t>> select_vector_quantization(const std::vector<lie::Se3d>& A,
                                                            const VectorQuantizationOptions& o) {
  validate(o.bounds);
  if (o.clusters < 2) throw InvalidArgument("vector quantization: clusters must be >= 2");
  if (o.max_iterations < 1)
    throw InvalidArgument("vector quantization: max_iterations must be >= 1");
  std::vector<std::size_t> idx;
  std::vector<Eigen::Vector3d> n;
  std::vector<double> theta;
  for (std::size_t i = 0; i < A.size(); ++i) {
    const double th = A[i].so3().angle();
    if (th >= o.bounds.min_angle && th <= o.bounds.max_angle) {
      idx.push_back(i);
      n.push_back(axis_of(A[i]));
      theta.push_back(th);
    }
  }
  if (idx.size() < 2) {
    std::ostringstream msg;
    msg << "vector quantization: " << idx.size() << " of " << A.size()
        << " motions have angles in [" << o.bounds.min_angle << ", " << o.bounds.max_angle
        << "] rad; need 2";
    return Error{ErrorCode::kDegenerateMotion, msg.str()};
  }
  const std::size_t m = idx.size(), k = std::min(o.clusters, m);
  // Axial distance: 1 - (n . c)^2 = sin^2 of the line angle (n and -n are the same axis).
  const auto dist = [](const Eigen::Vector3d& a, const Eigen::Vector3d& c) {
    const double d = a.dot(c);
    return std::max(0.0, 1.0 - d * d);
  };
  // k-means++ seeding: the next centre is drawn with probability proportional to the distance to
  // the nearest chosen centre.
  std::mt19937_64 rng(o.seed);
  std::vector<Eigen::Vector3d> centres;
  centres.push_back(n[static_cast<std::size_t>(uniform01(rng) * m) % m]);
  std::vector<double> dmin(m);
  while (centres.size() < k) {
    double total = 0;
    for (std::size_t i = 0; i < m; ++i) {
      dmin[i] = dist(n[i], centres[0]);
      for (const Eigen::Vector3d& c : centres) dmin[i] = std::min(dmin[i], dist(n[i], c));
      total += dmin[i];
    }
    if (!(total > 0)) break;  // every axis coincides with a centre: fewer distinct axes than k
    double r = uniform01(rng) * total;
    std::size_t pick = m - 1;
    for (std::size_t i = 0; i < m; ++i) {
      r -= dmin[i];
      if (r < 0) {
        pick = i;
        break;
      }
    }
    centres.push_back(n[pick]);
  }
  // Lloyd iterations with the axial centre (principal eigenvector of the scatter matrix).
  std::vector<std::size_t> label(m, 0);
  for (int it = 0; it < o.max_iterations; ++it) {
    bool changed = it == 0;
    for (std::size_t i = 0; i < m; ++i) {
      std::size_t best = 0;
      for (std::size_t c = 1; c < centres.size(); ++c) {
        if (dist(n[i], centres[c]) < dist(n[i], centres[best])) best = c;
      }
      if (best != label[i]) changed = true;
      label[i] = best;
    }
    if (!changed) break;
    for (std::size_t c = 0; c < centres.size(); ++c) {
      Eigen::Matrix3d S = Eigen::Matrix3d::Zero();
      std::size_t cnt = 0;
      for (std::size_t i = 0; i < m; ++i) {
        if (label[i] == c) {
          S += n[i] * n[i].transpose();
          ++cnt;
        }
      }
      if (cnt == 0) continue;  // an empty cluster keeps its centre
      Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(S);
      centres[c] = es.eigenvectors().col(2);
    }
  }
  // One representative per non-empty cluster: the largest rotation angle.
  std::vector<std::size_t> out;
  for (std::size_t c = 0; c < centres.size(); ++c) {
    std::size_t best = m;
    for (std::size_t i = 0; i < m; ++i) {
      if (label[i] == c && (best == m || theta[i] > theta[best])) best = i;
    }
    if (best != m) out.push_back(best);
  }
  double widest = 0;
  for (std::size_t a = 0; a < out.size(); ++a) {
    for (std::size_t b = a + 1; b < out.size(); ++b) {
      widest = std::max(widest, line_angle(n[out[a]], n[out[b]]));
    }
  }
  if (out.size() < 2 || widest < o.bounds.min_axis_angle) {
    std::ostringstream msg;
    msg << "vector quantization: " << out.size() << " representatives, largest angle between "
        << "their axes " << widest << " rad < " << o.bounds.min_axis_angle
        << ": the axes are nearly parallel";
    return Error{ErrorCode::kDegenerateMotion, msg.str()};
  }
  for (std::size_t& i : out) i = idx[i];
  std::sort(out.begin(), out.end());
  return out;
}

}  // namespace axxb::invariants
