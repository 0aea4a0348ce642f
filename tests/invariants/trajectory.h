// tests/invariants/trajectory.h: the synthetic hand trajectory of docs/math.md 7 (ii) and stream
// builders for the time-alignment tests.
//
// Each of the 3 rotation-vector and 3 position components is a sum of 3 sinusoids with
// frequencies in 0.05-0.65 Hz, amplitudes 0.2-0.6 rad (rotation) and 0.05-0.25 m (position), and
// random phases; P(t) = [exp(r(t)), p(t)]. The eye stream is Q(s) = W P(h(s)) X exp(eta) with
// h(s) = s + tau + drift (s - s0), sampled on the eye's own clock.
#pragma once

#include <cmath>
#include <functional>
#include <random>
#include <vector>

#include "axxb/invariants/stream.h"
#include "axxb/lie/se3.h"

namespace axxb::invtest {

struct Sinusoids {
  double amp[3], freq[3], phase[3];
  double operator()(double t) const {
    double s = 0;
    for (int k = 0; k < 3; ++k) s += amp[k] * std::sin(2 * kPi * freq[k] * t + phase[k]);
    return s;
  }
};

/// A smooth random trajectory P(t) (deterministic for a seed).
class Trajectory {
 public:
  explicit Trajectory(unsigned seed) {
    std::mt19937 rng(seed);
    std::uniform_real_distribution<double> f(0.05, 0.65), ar(0.2, 0.6), at(0.05, 0.25),
        ph(0, 2 * kPi);
    for (int c = 0; c < 6; ++c) {
      for (int k = 0; k < 3; ++k) {
        comp_[c].amp[k] = c < 3 ? ar(rng) : at(rng);
        comp_[c].freq[k] = f(rng);
        comp_[c].phase[k] = ph(rng);
      }
    }
  }
  lie::Se3d operator()(double t) const {
    const Eigen::Vector3d r(comp_[0](t), comp_[1](t), comp_[2](t));
    const Eigen::Vector3d p(comp_[3](t), comp_[4](t), comp_[5](t));
    return lie::Se3d(lie::So3d::exp(r), p);
  }

 private:
  Sinusoids comp_[6];
};

/// Right-multiplied pose noise exp(eta), eta ~ N(0, s^2) rotation, N(0, (0.1 s)^2) translation.
inline lie::Se3d add_noise(const lie::Se3d& H, double s, std::mt19937& rng) {
  if (s <= 0) return H;
  std::normal_distribution<double> n(0, 1);
  Vector6d eta;
  for (int i = 0; i < 6; ++i) eta(i) = n(rng) * (i < 3 ? s : 0.1 * s);
  return H * lie::Se3d::exp(eta);
}

struct StreamSpec {
  double start = 0, end = 60;  ///< own-clock stamp range (s)
  double rate = 100;           ///< Hz
  double phase = 0;            ///< first stamp = start + phase
};

/// Stamps start + phase + k / rate up to end.
inline std::vector<double> stamps(const StreamSpec& spec) {
  std::vector<double> t;
  for (long k = 0;; ++k) {
    const double s = spec.start + spec.phase + static_cast<double>(k) / spec.rate;
    if (s > spec.end) break;
    t.push_back(s);
  }
  return t;
}

/// A stream with poses left * f(clock(t)) * right * noise.
inline invariants::PoseStream make_stream(const std::function<lie::Se3d(double)>& f,
                                          const std::vector<double>& t,
                                          const std::function<double(double)>& clock,
                                          const lie::Se3d& left, const lie::Se3d& right,
                                          double noise, std::mt19937& rng) {
  invariants::PoseStream s;
  s.t = t;
  for (double ti : t) s.pose.push_back(add_noise(left * f(clock(ti)) * right, noise, rng));
  return s;
}

/// The fixed X and W of the tests.
inline lie::Se3d test_X() {
  return lie::Se3d(lie::So3d::exp(Eigen::Vector3d(0.3, -0.5, 0.9)),
                   Eigen::Vector3d(0.05, -0.1, 0.2));
}
inline lie::Se3d test_W() {
  return lie::Se3d(lie::So3d::exp(Eigen::Vector3d(-1.2, 0.4, 0.2)),
                   Eigen::Vector3d(1.0, 2.0, -0.5));
}

}  // namespace axxb::invtest
