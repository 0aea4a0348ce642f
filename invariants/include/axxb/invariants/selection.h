// axxb/invariants/selection.h: data selection for AX = XB (Ma and Chirikjian's review,
// Section 4.1): well-conditioned motions and motion pairs, and vector-quantization selection
// (Schmidt, Vogt and Niemann 2004; Schmidt and Niemann 2008, IJRR 27(9)).
//
// Why (Ma and Chirikjian's review, Section 4.1; Tsai and Lenz's error analysis): X is determined by
// two motions whose rotation axes are neither parallel nor anti-parallel and whose angles are
// neither 0 nor pi (Shiu and Ahmad). The rotation error of X grows like 1/sin(angle between the
// axes), and the axis of a motion with angle theta is known to about sigma / theta, so small angles
// and nearly parallel axes are to be avoided. At theta = pi the axis sign is lost (docs/math.md 7).
#pragma once

#include <cstddef>
#include <cstdint>
#include <utility>
#include <vector>

#include "axxb/lie/se3.h"

namespace axxb::invariants {

/// Thresholds (heuristic defaults; docs/numerics.md, "Pipeline thresholds"):
///  * min_angle = 0.2 rad (11.5 deg): at 1 mrad rotation noise the axis is then known to ~5 mrad;
///  * max_angle = pi - 0.2: keeps the axis sign (and d's sign) well away from the pi ambiguity;
///  * min_axis_angle = 0.35 rad (20 deg): 1/sin(20 deg) ~ 2.9, the rotation error amplification of
///    a pair; between lines, so n and -n are parallel.
struct SelectionOptions {
  double min_angle = 0.2;
  double max_angle = kPi - 0.2;
  double min_axis_angle = 0.35;
};

/// Angle (rad, in [0, pi/2]) between the rotation axes of two motions as lines (n ~ -n):
/// acos(|n1 . n2|), computed as atan2(|n1 x n2|, |n1 . n2|). Throws InvalidArgument when either
/// motion has no rotation (angle 0: no axis).
double axis_angle(const lie::Se3d& A1, const lie::Se3d& A2);

/// True when min_angle <= angle(A) <= max_angle.
bool well_conditioned(const lie::Se3d& A, const SelectionOptions& options = {});

/// Every pair (i, j), i < j, of well-conditioned motions whose axes are at least min_axis_angle
/// apart: the pairs that determine X (Shiu and Ahmad's condition, Ma and Chirikjian's review,
/// Section 4.1). Throws InvalidArgument on bad thresholds (min_angle <= 0, max_angle > pi,
/// min_angle > max_angle, min_axis_angle outside (0, pi/2]). Returns kDegenerateMotion when no pair
/// qualifies (the message has the number of well-conditioned motions and the largest axis angle
/// among them).
[[nodiscard]] Result<std::vector<std::pair<std::size_t, std::size_t>>> well_conditioned_pairs(
    const std::vector<lie::Se3d>& A, const SelectionOptions& options = {});

/// The indices (increasing) of the well-conditioned motions that belong to at least one pair of
/// well_conditioned_pairs: motions with a usable angle whose axis is not parallel to all others.
/// Same errors as well_conditioned_pairs.
[[nodiscard]] Result<std::vector<std::size_t>> select_well_conditioned(
    const std::vector<lie::Se3d>& A, const SelectionOptions& options = {});

struct VectorQuantizationOptions {
  /// Number of clusters k of the rotation axes (the number of motions selected, at most).
  std::size_t clusters = 12;
  /// Seed of the k-means++ initialization (std::mt19937_64, portable integer draws).
  std::uint64_t seed = 1;
  int max_iterations = 100;
  /// Angle bounds and the final non-parallelism check.
  SelectionOptions bounds;
};

/// Vector-quantization selection (Schmidt et al.): among the well-conditioned motions, the rotation
/// axes are clustered on the sphere modulo sign (axial k-means: distance 1 - (n . c)^2, centre of
/// a cluster = principal eigenvector of sum n n^T, k-means++ seeding with a fixed seed), and one
/// representative per cluster is kept: the member with the largest rotation angle, whose axis is
/// the least noisy (axis error ~ sigma / theta). Distinct clusters have spread-out axes, which is
/// the non-parallelism criterion; a globally consistent subset replaces temporally ordered,
/// nearly parallel consecutive motions. Returns indices into A, increasing.
/// Throws InvalidArgument: clusters < 2, max_iterations < 1, bad bounds.
/// Returns kDegenerateMotion when fewer than 2 motions are well-conditioned or the selected axes
/// are all within bounds.min_axis_angle of each other (numbers in the message).
[[nodiscard]] Result<std::vector<std::size_t>> select_vector_quantization(
    const std::vector<lie::Se3d>& A, const VectorQuantizationOptions& options = {});

}  // namespace axxb::invariants
