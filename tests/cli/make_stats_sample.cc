// Generator of data/samples/stats_sample.tum, the pose set of the README's first Quick start
// command (`axxb stats data/samples/stats_sample.tum`). Usage: axxb_make_stats_sample OUT.tum
//
// 200 poses H_i = G exp(xi_i) around a fixed centre G = exp(0.4, -0.3, 1.1, 0.5, 1.2, 0.8),
// xi_i ~ N(0, diag(0.15^2 I3, 0.05^2 I3)) (rad, m), stamped i / 10 s (10 Hz). The normals come
// from std::mt19937_64 (fully specified by the C++ standard) through Box-Muller, so the numbers
// do not depend on the standard library's normal_distribution. The cli_sample_test re-runs this
// and checks the bundled file against it.
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <random>
#include <vector>

#include "axxb/io/pose_io.h"
#include "axxb/lie/se3.h"

namespace {

class Normal {
 public:
  explicit Normal(uint64_t seed) : rng_(seed) {}
  double operator()() {
    if (has_spare_) {
      has_spare_ = false;
      return spare_;
    }
    // u1 in (0, 1], u2 in [0, 1): 53-bit uniforms from the top bits of the 64-bit output.
    const double u1 = (static_cast<double>(rng_() >> 11) + 1.0) * 0x1.0p-53;
    const double u2 = static_cast<double>(rng_() >> 11) * 0x1.0p-53;
    const double r = std::sqrt(-2.0 * std::log(u1));
    spare_ = r * std::sin(2.0 * axxb::kPi * u2);
    has_spare_ = true;
    return r * std::cos(2.0 * axxb::kPi * u2);
  }

 private:
  std::mt19937_64 rng_;
  bool has_spare_ = false;
  double spare_ = 0;
};

}  // namespace

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: %s OUT.tum\n", argv[0]);
    return 2;
  }
  axxb::Vector6d c;
  c << 0.4, -0.3, 1.1, 0.5, 1.2, 0.8;
  const axxb::lie::Se3d G = axxb::lie::Se3d::exp(c);
  Normal normal(20261212);
  std::vector<axxb::lie::Se3d> poses;
  std::vector<double> stamps;
  for (int i = 0; i < 200; ++i) {
    axxb::Vector6d xi;
    for (int k = 0; k < 3; ++k) xi(k) = 0.15 * normal();
    for (int k = 3; k < 6; ++k) xi(k) = 0.05 * normal();
    poses.push_back(G * axxb::lie::Se3d::exp(xi));
    stamps.push_back(i / 10.0);
  }
  try {
    axxb::io::write_tum_file(
        argv[1], stamps, poses,
        {"axxb sample pose set for `axxb stats` (made by tests/cli/make_stats_sample.cc)",
         "200 poses H_i = G exp(xi_i), G = exp(0.4 -0.3 1.1 0.5 1.2 0.8),",
         "xi_i ~ N(0, diag(0.15^2 I3, 0.05^2 I3)) in (omega, v) order, rad and m; 10 Hz stamps",
         "timestamp tx ty tz qx qy qz qw   (seconds, metres, Hamilton quaternion x y z w)"});
  } catch (const std::exception& e) {
    std::fprintf(stderr, "axxb_make_stats_sample: error: %s\n", e.what());
    return 2;
  }
  return 0;
}
