// Portable random transforms for the simulator (internal header).
//
// std::uniform_real_distribution and std::normal_distribution are implementation-defined, so
// the same seed would give different logs with another standard library. mt19937_64 and
// seed_seq are fully specified by the standard, and these transforms are written out here.
#pragma once

#include <cmath>
#include <cstdint>
#include <random>

#include "axxb/lie/so3.h"

namespace axxb::sim::detail {

/// Uniform in [0, 1) from the top 53 bits of one draw.
inline double uniform01(std::mt19937_64& rng) {
  return static_cast<double>(rng() >> 11) * 0x1.0p-53;
}

inline double uniform(std::mt19937_64& rng, double lo, double hi) {
  return lo + (hi - lo) * uniform01(rng);
}

/// Standard normal by Box-Muller (one of the pair; the other is discarded to keep the stream
/// of draws simple to reason about).
inline double normal(std::mt19937_64& rng) {
  const double u1 = 1.0 - uniform01(rng);  // (0, 1]: log is finite
  const double u2 = uniform01(rng);
  return std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * kPi * u2);
}

/// Uniform (Haar) rotation: a normalized 4-vector of standard normals is uniform on S^3.
inline lie::So3d uniform_rotation(std::mt19937_64& rng) {
  Eigen::Vector4d q;
  do {
    for (int i = 0; i < 4; ++i) q(i) = normal(rng);
  } while (q.norm() < 1e-6);
  q.normalize();
  return lie::So3d::from_quaternion(Eigen::Quaterniond(q(3), q(0), q(1), q(2)));
}

/// Uniform direction on S^2 times a length.
inline Eigen::Vector3d random_vector(std::mt19937_64& rng, double length) {
  Eigen::Vector3d v;
  do {
    for (int i = 0; i < 3; ++i) v(i) = normal(rng);
  } while (v.norm() < 1e-6);
  return length * v.normalized();
}

/// A std::mt19937_64 for one purpose, seeded by seed_seq{low, high, purpose} of the user seed,
/// so that e.g. changing the eye noise does not change the trajectory.
inline std::mt19937_64 engine(std::uint64_t seed, std::uint32_t purpose) {
  std::seed_seq seq{static_cast<std::uint32_t>(seed & 0xffffffffu),
                    static_cast<std::uint32_t>(seed >> 32), purpose};
  return std::mt19937_64(seq);
}

}  // namespace axxb::sim::detail
