// Tests of the AR(1) pose noise of axxb/sim/simulate.h (StreamOptions::noise_correlation_time):
// its autocorrelation, its marginal sigma, and that T = 0 is the i.i.d. noise of before.
#include <gtest/gtest.h>

#include <cmath>

#include "axxb/sim/simulate.h"

namespace axxb::sim {
namespace {

// 60 s logs: 6001 hand and 1801 eye samples, enough for a lag-1 correlation within +-0.01.
SimulationOptions log_with_correlation(double T) {
  SimulationOptions o;
  o.seed = 17;
  o.hand.noise_correlation_time = o.eye.noise_correlation_time = T;
  return o;
}

// The noise eta_i = log(true_i^-1 pose_i) of every sample of a stream.
std::vector<Vector6d> noise_of(const StreamSamples& s) {
  std::vector<Vector6d> eta;
  for (std::size_t i = 0; i < s.poses.size(); ++i) {
    eta.push_back((s.true_poses[i].inverse() * s.poses[i]).log());
  }
  return eta;
}

// Correlation of eta at a lag of `lag` samples, pooled over the six components (each scaled by
// its own variance).
double autocorrelation(const std::vector<Vector6d>& eta, std::size_t lag) {
  double num = 0, den = 0;
  for (int k = 0; k < 6; ++k) {
    double v = 0, c = 0;
    for (std::size_t i = 0; i < eta.size(); ++i) v += eta[i](k) * eta[i](k);
    for (std::size_t i = 0; i + lag < eta.size(); ++i) c += eta[i](k) * eta[i + lag](k);
    num += c / v;
    den += 1;
  }
  return num / den;
}

TEST(CorrelatedNoise, AutocorrelationIsExpOfMinusLagOverT) {
  constexpr double kT = 0.2;
  const auto r = simulate(log_with_correlation(kT));
  ASSERT_TRUE(r.ok());
  for (const auto& [s, rate] : {std::pair{&r->hand, 100.0}, std::pair{&r->eye, 30.0}}) {
    const std::vector<Vector6d> eta = noise_of(*s);
    for (std::size_t lag : {1, 3, 6}) {
      const double expected = std::exp(-static_cast<double>(lag) / rate / kT);
      // Standard error of a pooled AR(1) sample correlation: sqrt((1 - rho^2) / (6 n_eff)).
      const double n_eff = static_cast<double>(eta.size()) * (1 - expected) / (1 + expected);
      const double tol = 5 * std::sqrt((1 - expected * expected) / (6 * n_eff)) + 0.01;
      EXPECT_NEAR(autocorrelation(eta, lag), expected, tol) << "rate " << rate << " lag " << lag;
    }
  }
}

TEST(CorrelatedNoise, MarginalSigmaIsTheIidSigma) {
  const auto r = simulate(log_with_correlation(0.1));
  ASSERT_TRUE(r.ok());
  const std::vector<Vector6d> eta = noise_of(r->hand);
  // phi = exp(-0.01 / 0.1) at 100 Hz: n_eff = n (1 - phi) / (1 + phi) ~ 300 per component.
  const double phi = std::exp(-0.1);
  const double n_eff = static_cast<double>(eta.size()) * (1 - phi) / (1 + phi);
  for (int k = 0; k < 6; ++k) {
    double s2 = 0;
    for (const Vector6d& e : eta) s2 += e(k) * e(k);
    const double sigma = std::sqrt(s2 / static_cast<double>(eta.size()));
    EXPECT_NEAR(sigma, 1e-3, 5 * 1e-3 / std::sqrt(2 * n_eff)) << "component " << k;
  }
}

TEST(CorrelatedNoise, ZeroIsIidAndOnlyTheNoiseChanges) {
  const auto iid = simulate(log_with_correlation(0));
  const auto ar = simulate(log_with_correlation(0.5));
  ASSERT_TRUE(iid.ok() && ar.ok());
  const std::vector<Vector6d> eta = noise_of(iid->hand);
  EXPECT_LT(std::abs(autocorrelation(eta, 1)), 5 / std::sqrt(6.0 * eta.size()));
  // The correlation time changes the noise only: stamps, truth and the first draw are shared.
  ASSERT_EQ(iid->hand.stamps, ar->hand.stamps);
  EXPECT_TRUE(iid->hand.true_poses[10].matrix() == ar->hand.true_poses[10].matrix());
  EXPECT_TRUE(iid->hand.poses[0].matrix() == ar->hand.poses[0].matrix());
  EXPECT_FALSE(iid->hand.poses[10].matrix() == ar->hand.poses[10].matrix());
}

TEST(CorrelatedNoise, RefusesANegativeCorrelationTime) {
  SimulationOptions o = log_with_correlation(-1);
  EXPECT_THROW((void)simulate(o), InvalidArgument);
  o.eye.noise_correlation_time = NAN;
  o.hand.noise_correlation_time = 0;
  EXPECT_THROW((void)simulate(o), InvalidArgument);
}

}  // namespace
}  // namespace axxb::sim
