// Tests of axxb/sim/simulate.h: clocks, the eye/hand relation, noise statistics, gaps,
// dropouts, outliers, truth and reproducibility.
#include "axxb/sim/simulate.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <iostream>

namespace axxb::sim {
namespace {

using lie::Se3d;

double pose_distance(const Se3d& a, const Se3d& b) { return (a.inverse() * b).log().norm(); }

SimulationOptions short_log(double duration = 20) {
  SimulationOptions o;
  o.hand.duration = duration;
  o.eye.duration = duration;
  o.seed = 99;
  return o;
}

SimulationOptions noise_free(double duration = 20) {
  SimulationOptions o = short_log(duration);
  for (StreamOptions* s : {&o.hand, &o.eye}) s->rotation_noise = s->translation_noise = 0;
  return o;
}

TEST(Simulate, DefaultsAreTheRealisticLog) {
  const SimulationOptions o;
  EXPECT_EQ(o.hand.rate_hz, 100);
  EXPECT_EQ(o.eye.rate_hz, 30);
  EXPECT_EQ(o.hand.duration, 60);
  EXPECT_EQ(o.time_offset, 0.1234);
  EXPECT_EQ(o.hand.rotation_noise, 1e-3);
  EXPECT_EQ(o.eye.translation_noise, 1e-3);
  const auto r = simulate(o);
  ASSERT_TRUE(r.ok()) << r.error().message;
  EXPECT_EQ(r->hand.stamps.size(), 6001u);
  EXPECT_EQ(r->eye.stamps.size(), 1801u);
  std::cout << "[ measured ] default 60 s log: " << r->integration.steps << " CVODE steps, "
            << r->integration.reanchors << " re-anchors\n";
}

TEST(Simulate, SameSeedSameLogOtherSeedOtherLog) {
  SimulationOptions o = short_log();
  o.hand.jitter_std = 1e-3;
  o.eye.dropout_probability = 0.1;
  o.eye.outlier_fraction = 0.05;
  const auto a = simulate(o), b = simulate(o);
  o.seed = 100;
  const auto c = simulate(o);
  ASSERT_TRUE(a.ok() && b.ok() && c.ok());
  ASSERT_EQ(a->eye.stamps, b->eye.stamps);
  ASSERT_EQ(a->hand.stamps, b->hand.stamps);
  for (std::size_t i = 0; i < a->eye.poses.size(); ++i) {
    ASSERT_EQ(a->eye.poses[i].matrix(), b->eye.poses[i].matrix());
  }
  EXPECT_EQ(a->eye.outlier_indices, b->eye.outlier_indices);
  EXPECT_EQ(a->X.matrix(), b->X.matrix());
  EXPECT_NE(a->X.matrix(), c->X.matrix());
  EXPECT_NE(a->hand.stamps, c->hand.stamps);
}

// Changing one stream's options must not change the other stream or the trajectory.
TEST(Simulate, StreamsDrawFromIndependentEngines) {
  SimulationOptions o = short_log();
  const auto a = simulate(o);
  o.eye.rotation_noise = 5e-3;
  o.eye.dropout_probability = 0.3;
  const auto b = simulate(o);
  ASSERT_TRUE(a.ok() && b.ok());
  ASSERT_EQ(a->hand.stamps, b->hand.stamps);
  for (std::size_t i = 0; i < a->hand.poses.size(); ++i) {
    ASSERT_EQ(a->hand.poses[i].matrix(), b->hand.poses[i].matrix());
  }
}

TEST(Simulate, StampsSortedAndRatesRight) {
  SimulationOptions o = short_log();
  o.eye.start = 0.0037;
  const auto r = simulate(o);
  ASSERT_TRUE(r.ok());
  for (const auto* s : {&r->hand, &r->eye}) {
    EXPECT_TRUE(std::is_sorted(s->stamps.begin(), s->stamps.end()));
  }
  EXPECT_EQ(r->hand.stamps.size(), 2001u);
  EXPECT_EQ(r->eye.stamps.size(), 601u);
  for (std::size_t k = 0; k < r->hand.stamps.size(); ++k) {
    ASSERT_EQ(r->hand.stamps[k], k / 100.0);
  }
  for (std::size_t k = 0; k < r->eye.stamps.size(); ++k) {
    ASSERT_EQ(r->eye.stamps[k], 0.0037 + k / 30.0);
  }

  // With jitter: still sorted, stamp - capture time has the requested spread.
  o.hand.jitter_std = 2e-3;
  const auto j = simulate(o);
  ASSERT_TRUE(j.ok());
  EXPECT_TRUE(std::is_sorted(j->hand.stamps.begin(), j->hand.stamps.end()));
  double s2 = 0;
  for (std::size_t k = 0; k < j->hand.stamps.size(); ++k) {
    const double e = j->hand.stamps[k] - j->hand.capture_times[k];
    s2 += e * e;
  }
  const double std = std::sqrt(s2 / j->hand.stamps.size());
  EXPECT_NEAR(std, 2e-3, 2e-3 * 5 / std::sqrt(2.0 * 2001));  // 5 sigma of a sample std
}

// Q(s) = W P(s + tau) X on noise-free output, with P evaluated by a separate integration.
TEST(Simulate, EyeIsWorldTimesHandAtShiftedTimeTimesX) {
  for (double tau : {0.1234, -7.5, 30.0}) {
    SimulationOptions o = noise_free();
    o.time_offset = tau;
    const auto r = simulate(o);
    ASSERT_TRUE(r.ok()) << r.error().message;
    std::vector<double> shifted;
    for (double s : r->eye.stamps) shifted.push_back(s + tau);
    const auto P = r->trajectory().evaluate(shifted);
    const auto Ph = r->trajectory().evaluate(r->hand.stamps);
    ASSERT_TRUE(P.ok() && Ph.ok());
    double worst = 0, worst_hand = 0;
    for (std::size_t i = 0; i < shifted.size(); ++i) {
      worst = std::max(worst, pose_distance(r->W * (*P)[i] * r->X, r->eye.poses[i]));
    }
    for (std::size_t i = 0; i < Ph->size(); ++i) {
      worst_hand = std::max(worst_hand, pose_distance((*Ph)[i], r->hand.poses[i]));
    }
    EXPECT_LT(worst, 1e-9) << "tau " << tau;
    EXPECT_LT(worst_hand, 1e-9) << "tau " << tau;
    // The relation is not trivially true: with the wrong offset it fails clearly.
    const auto wrong = r->trajectory().evaluate(shifted[100] + 0.05);
    ASSERT_TRUE(wrong.ok());
    EXPECT_GT(pose_distance(r->W * *wrong * r->X, r->eye.poses[100]), 1e-3);
  }
}

TEST(Simulate, DriftFollowsTheLinearClockModel) {
  SimulationOptions o = noise_free(40);
  o.drift_ppm = 200;
  o.eye.start = 1.5;
  const auto r = simulate(o);
  ASSERT_TRUE(r.ok());
  EXPECT_EQ(r->drift_reference_time, r->eye.stamps.front());
  for (std::size_t i = 0; i < r->eye.stamps.size(); ++i) {
    const double s = r->eye.stamps[i];
    ASSERT_NEAR(r->eye.capture_times[i], s + 0.1234 + 200e-6 * (s - 1.5), 1e-12);
  }
  const std::size_t last = r->eye.stamps.size() - 1;
  const auto P = r->trajectory().evaluate(r->eye.capture_times[last]);
  ASSERT_TRUE(P.ok());
  EXPECT_LT(pose_distance(r->W * *P * r->X, r->eye.poses[last]), 1e-9);
}

// eta = log(true^-1 measured) has the requested sigma per component, zero mean.
TEST(Simulate, NoiseStatisticsMatchTheSigmas) {
  SimulationOptions o = short_log(60);
  o.hand.rotation_noise = 2e-3;
  o.hand.translation_noise = 5e-3;
  o.eye.rotation_noise = 1e-3;
  o.eye.translation_noise = 0.5e-3;
  const auto r = simulate(o);
  ASSERT_TRUE(r.ok());
  for (const auto& [s, opt] : {std::pair{&r->hand, &o.hand}, std::pair{&r->eye, &o.eye}}) {
    const std::size_t n = s->poses.size();
    Vector6d sum = Vector6d::Zero(), sum2 = Vector6d::Zero();
    for (std::size_t i = 0; i < n; ++i) {
      const Vector6d eta = (s->true_poses[i].inverse() * s->poses[i]).log();
      sum += eta;
      sum2 += eta.cwiseProduct(eta);
    }
    for (int k = 0; k < 6; ++k) {
      const double sigma = k < 3 ? opt->rotation_noise : opt->translation_noise;
      const double std = std::sqrt(sum2(k) / n);
      EXPECT_NEAR(std, sigma, 5 * sigma / std::sqrt(2.0 * n)) << "component " << k;
      EXPECT_NEAR(sum(k) / n, 0.0, 5 * sigma / std::sqrt(1.0 * n)) << "component " << k;
    }
  }
}

TEST(Simulate, GapsRemoveExactlyTheirSamples) {
  SimulationOptions o = short_log(60);
  o.eye.gaps = {{10.0, 15.0}, {40.0, 40.5}};
  o.hand.random_gaps = 2;
  o.hand.random_gap_length = 5;
  const auto r = simulate(o);
  ASSERT_TRUE(r.ok());
  // Eye at 30 Hz, nominal stamps k / 30: [10, 15) holds k = 300..449, [40, 40.5) k = 1200..1214.
  EXPECT_EQ(r->eye.gap_count, 150u + 15u);
  EXPECT_EQ(r->eye.stamps.size(), 1801u - 165u);
  ASSERT_EQ(r->hand.gaps.size(), 2u);
  for (const auto* s : {&r->hand, &r->eye}) {
    for (const Interval& g : s->gaps) {
      for (double t : s->stamps) ASSERT_FALSE(t >= g.start && t < g.end) << t;
    }
    EXPECT_EQ(s->stamps.size() + s->gap_count + s->dropout_count, s->nominal_count);
  }
  // Two random 5 s gaps at 100 Hz remove 500 samples each, fewer where they overlap.
  EXPECT_GE(r->hand.gap_count, 500u);
  EXPECT_LE(r->hand.gap_count, 1000u);
  for (const Interval& g : r->hand.gaps) {
    EXPECT_GE(g.start, 0.0);
    EXPECT_LE(g.end, 60.0);
    EXPECT_DOUBLE_EQ(g.end - g.start, 5.0);
  }
}

TEST(Simulate, DropoutsAndOutliersInTheRequestedAmounts) {
  SimulationOptions o = short_log(60);
  o.hand.dropout_probability = 0.1;
  o.eye.outlier_fraction = 0.02;
  o.hand.outlier_fraction = 0.05;
  const auto r = simulate(o);
  ASSERT_TRUE(r.ok());
  const double n = 6001, p = 0.1;
  EXPECT_NEAR(static_cast<double>(r->hand.dropout_count), n * p, 5 * std::sqrt(n * p * (1 - p)));
  EXPECT_EQ(r->hand.stamps.size() + r->hand.dropout_count, 6001u);
  EXPECT_EQ(r->eye.dropout_count, 0u);
  EXPECT_EQ(r->eye.outlier_indices.size(), static_cast<std::size_t>(std::llround(0.02 * 1801)));
  EXPECT_EQ(r->hand.outlier_indices.size(),
            static_cast<std::size_t>(std::llround(0.05 * r->hand.stamps.size())));
  for (const auto* s : {&r->hand, &r->eye}) {
    EXPECT_TRUE(std::is_sorted(s->outlier_indices.begin(), s->outlier_indices.end()));
    std::vector<bool> is_out(s->poses.size(), false);
    for (std::size_t i : s->outlier_indices) is_out[i] = true;
    std::size_t far = 0;
    for (std::size_t i = 0; i < s->poses.size(); ++i) {
      const double d = pose_distance(s->true_poses[i], s->poses[i]);
      if (!is_out[i]) {
        ASSERT_LT(d, 0.02);  // 1 mrad / 1 mm noise: |eta| < 20 sigma
      } else if (d > 0.05) {
        ++far;
      }
    }
    // Random rotations are almost never within 0.05 of the truth.
    EXPECT_GE(far + 1, s->outlier_indices.size());
  }
}

TEST(Simulate, GivenTruthIsUsedAndRandomTruthIsPlausible) {
  SimulationOptions o = noise_free(5);
  const auto r0 = simulate(o);
  ASSERT_TRUE(r0.ok());
  const double tx = r0->X.translation().norm(), tw = r0->W.translation().norm();
  EXPECT_GE(tx, 0.05);
  EXPECT_LE(tx, 0.2);
  EXPECT_GE(tw, 0.5);
  EXPECT_LE(tw, 2.0);
  Vector6d x, w;
  x << 0.1, 0.2, -0.3, 0.05, 0.0, 0.1;
  w << -1.0, 0.4, 0.2, 1.0, 2.0, 0.5;
  o.X = Se3d::exp(x);
  o.W = Se3d::exp(w);
  const auto r = simulate(o);
  ASSERT_TRUE(r.ok());
  EXPECT_EQ(r->X.matrix(), Se3d::exp(x).matrix());
  EXPECT_EQ(r->W.matrix(), Se3d::exp(w).matrix());
  // Giving X and W does not change the drawn trajectory.
  EXPECT_EQ(r->hand.poses[10].matrix(), r0->hand.poses[10].matrix());
}

TEST(Simulate, DegenerateMotionKindsReachTheStreams) {
  SimulationOptions o = noise_free(10);
  o.motion.kind = MotionKind::kPureTranslation;
  const auto r = simulate(o);
  ASSERT_TRUE(r.ok());
  for (const Se3d& H : r->hand.poses) {
    ASSERT_LT((H.rotation() - r->hand.poses[0].rotation()).norm(), 1e-12);
  }
  for (const Se3d& Q : r->eye.poses) {
    ASSERT_LT((Q.rotation() - r->eye.poses[0].rotation()).norm(), 1e-12);
  }
}

TEST(Simulate, RefusesBadOptionsAndEmptyStreams) {
  auto bad = [](auto change) {
    SimulationOptions o = short_log(5);
    change(o);
    return o;
  };
  EXPECT_THROW((void)simulate(bad([](auto& o) { o.hand.rate_hz = 0; })), InvalidArgument);
  EXPECT_THROW((void)simulate(bad([](auto& o) { o.eye.duration = -1; })), InvalidArgument);
  EXPECT_THROW((void)simulate(bad([](auto& o) { o.eye.jitter_std = -1e-3; })), InvalidArgument);
  EXPECT_THROW((void)simulate(bad([](auto& o) { o.eye.dropout_probability = 1.5; })),
               InvalidArgument);
  EXPECT_THROW((void)simulate(bad([](auto& o) { o.hand.outlier_fraction = -0.1; })),
               InvalidArgument);
  EXPECT_THROW((void)simulate(bad([](auto& o) { o.hand.rotation_noise = NAN; })), InvalidArgument);
  EXPECT_THROW((void)simulate(bad([](auto& o) { o.eye.gaps = {{3.0, 2.0}}; })), InvalidArgument);
  EXPECT_THROW((void)simulate(bad([](auto& o) {
                 o.hand.random_gaps = 1;
                 o.hand.random_gap_length = 10;
               })),
               InvalidArgument);
  EXPECT_THROW((void)simulate(bad([](auto& o) { o.time_offset = INFINITY; })), InvalidArgument);
  EXPECT_THROW((void)simulate(bad([](auto& o) { o.drift_ppm = 2e5; })), InvalidArgument);
  EXPECT_THROW((void)simulate(bad([](auto& o) { o.motion.min_frequency_hz = 1.0; })),
               InvalidArgument);
  const auto empty = simulate(bad([](auto& o) { o.eye.gaps = {{-1.0, 100.0}}; }));
  ASSERT_FALSE(empty.ok());
  EXPECT_EQ(empty.error().code, ErrorCode::kTooFewSamples);
  const auto dropped = simulate(bad([](auto& o) { o.hand.dropout_probability = 1.0; }));
  ASSERT_FALSE(dropped.ok());
  EXPECT_EQ(dropped.error().code, ErrorCode::kTooFewSamples);
}

}  // namespace
}  // namespace axxb::sim
