// Synthetic unordered AX = XB data for the batch tests and benchmarks (docs/math.md 6 setup).
#pragma once

#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

#include "axxb/lie/se3.h"

namespace axxb::testing {

struct BatchData {
  lie::Se3d X;
  std::vector<lie::Se3d> A, B;
};

struct BatchDataSpec {
  std::size_t n = 1000;
  /// Rotation stds of the motion cloud about the mean: k * stds_shape (rad).
  double k = 0.15;
  Eigen::Vector3d stds_shape{1, 2, 3};
  /// Translation stds: k * stds_shape * translation_scale (length).
  double translation_scale = 0.3;
  /// Mean motion M_A = exp(mean_angle n, mean_translation u), n and u random unit vectors.
  double mean_angle = 0.8;
  double mean_translation = 0.3;
  double t_X_norm = 0.5;
  /// Sensor noise eta ~ N(0, diag(s^2 I3, (0.1 s)^2 I3)), right-multiplied on B (and on A).
  double noise_B = 0;
  double noise_A = 0;
  double noise_translation_ratio = 0.1;
  /// Fraction of B dropped at random after shuffling.
  double drop_B = 0;
};

inline Eigen::Vector3d random_unit(std::mt19937_64& rng) {
  std::normal_distribution<double> g(0, 1);
  Eigen::Vector3d v;
  do {
    v = Eigen::Vector3d(g(rng), g(rng), g(rng));
  } while (v.norm() < 1e-6);
  return v.normalized();
}

inline lie::So3d random_rotation(std::mt19937_64& rng) {
  std::normal_distribution<double> g(0, 1);
  Eigen::Quaterniond q(g(rng), g(rng), g(rng), g(rng));
  q.normalize();
  return lie::So3d::unchecked(q.toRotationMatrix());
}

inline Vector6d noise_sample(std::mt19937_64& rng, double s, double ratio) {
  std::normal_distribution<double> g(0, 1);
  Vector6d e;
  for (int k = 0; k < 3; ++k) e(k) = s * g(rng);
  for (int k = 3; k < 6; ++k) e(k) = ratio * s * g(rng);
  return e;
}

/// The noise covariance the generator uses for a side with rotation noise s.
inline Matrix6d noise_covariance(double s, double ratio = 0.1) {
  Vector6d d;
  d << s * s, s * s, s * s, ratio * ratio * s * s, ratio * ratio * s * s, ratio * ratio * s * s;
  return d.asDiagonal();
}

/// A_i = M_A exp(x_i), x_i = (P_r diag(k stds) g1, P_t diag(k stds) L g2); X random
/// (R uniform, |t| = t_X_norm); B_i = X^-1 A_i X exp(eta_i); A_i <- A_i exp(eta'_i) after B is
/// formed (noise on A); B shuffled, then drop_B of it removed.
inline BatchData make_batch_data(const BatchDataSpec& spec, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> g(0, 1);
  BatchData d;
  d.X = lie::Se3d(random_rotation(rng), spec.t_X_norm * random_unit(rng));
  Vector6d m;
  m << spec.mean_angle * random_unit(rng), spec.mean_translation * random_unit(rng);
  const lie::Se3d M_A = lie::Se3d::exp(m);
  const Eigen::Matrix3d Pr = random_rotation(rng).matrix(), Pt = random_rotation(rng).matrix();
  const Eigen::Vector3d sd = spec.k * spec.stds_shape;
  const lie::Se3d Xi = d.X.inverse();
  for (std::size_t i = 0; i < spec.n; ++i) {
    Vector6d x;
    x << Pr * sd.cwiseProduct(Eigen::Vector3d(g(rng), g(rng), g(rng))),
        spec.translation_scale * (Pt * sd.cwiseProduct(Eigen::Vector3d(g(rng), g(rng), g(rng))));
    lie::Se3d Ai = M_A * lie::Se3d::exp(x);
    lie::Se3d Bi = Xi * Ai * d.X;
    if (spec.noise_B > 0) {
      Bi = Bi * lie::Se3d::exp(noise_sample(rng, spec.noise_B, spec.noise_translation_ratio));
    }
    if (spec.noise_A > 0) {
      Ai = Ai * lie::Se3d::exp(noise_sample(rng, spec.noise_A, spec.noise_translation_ratio));
    }
    d.A.push_back(Ai);
    d.B.push_back(Bi);
  }
  std::shuffle(d.B.begin(), d.B.end(), rng);
  if (spec.drop_B > 0) {
    d.B.resize(static_cast<std::size_t>(std::lround((1 - spec.drop_B) * d.B.size())));
  }
  return d;
}

}  // namespace axxb::testing
