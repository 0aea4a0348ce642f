// Tests of PoseStream validation and piecewise-geodesic interpolation (stream.h).
#include "axxb/invariants/stream.h"

#include <gtest/gtest.h>
#include <rapidcheck/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>

#include "invariants/gen.h"

namespace axxb::invariants {
namespace {

PoseStream three_poses() {
  PoseStream s;
  s.t = {0.0, 1.0, 3.0};
  s.pose = {lie::Se3d(),
            lie::Se3d(lie::So3d::exp(Eigen::Vector3d(0, 0, 1)), Eigen::Vector3d(1, 0, 0)),
            lie::Se3d(lie::So3d::exp(Eigen::Vector3d(0.5, 0, 1)), Eigen::Vector3d(1, 2, 0))};
  return s;
}

TEST(PoseStream, ValidateAcceptsSortedFiniteStream) { EXPECT_NO_THROW(three_poses().validate()); }

TEST(PoseStream, ValidateRefusesBadStreams) {
  PoseStream s = three_poses();
  s.t.pop_back();
  EXPECT_THROW(s.validate(), InvalidArgument);  // size mismatch
  s = three_poses();
  s.t[2] = 1.0;
  EXPECT_THROW(s.validate(), InvalidArgument);  // duplicate stamp
  s = three_poses();
  std::swap(s.t[0], s.t[1]);
  EXPECT_THROW(s.validate(), InvalidArgument);  // unsorted
  s = three_poses();
  s.t[1] = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW(s.validate(), InvalidArgument);
  s = three_poses();
  s.pose[1] =
      lie::Se3d(lie::So3d(), Eigen::Vector3d(std::numeric_limits<double>::infinity(), 0, 0));
  EXPECT_THROW(s.validate(), InvalidArgument);
  PoseStream one;
  one.t = {0.0};
  one.pose = {lie::Se3d()};
  EXPECT_THROW(one.validate(), InvalidArgument);  // cannot interpolate
}

TEST(PoseStream, SegmentIndexAndRange) {
  const PoseStream s = three_poses();
  EXPECT_EQ(segment_index(s, -1.0), 0u);
  EXPECT_EQ(segment_index(s, 0.0), 0u);
  EXPECT_EQ(segment_index(s, 0.999), 0u);
  EXPECT_EQ(segment_index(s, 1.0), 1u);
  EXPECT_EQ(segment_index(s, 3.0), 1u);
  EXPECT_EQ(segment_index(s, 10.0), 1u);
  EXPECT_TRUE(contains(s, 0.0));
  EXPECT_TRUE(contains(s, 3.0));
  EXPECT_FALSE(contains(s, 3.0001));
  // Intervals {1, 2}: the median of an even count is the mean of the two middle values
  // (stats/robust.h), not the upper one (2) that the former private copy returned.
  EXPECT_DOUBLE_EQ(median_period(s), 1.5);
}

TEST(PoseStream, InterpolationHitsSamplesAndFollowsTheScrew) {
  const PoseStream s = three_poses();
  for (std::size_t k = 0; k < 3; ++k) {
    EXPECT_LT((interpolate(s, s.t[k]).matrix() - s.pose[k].matrix()).norm(), 1e-15);
  }
  // Midpoint of segment 0: exp(log(H0^-1 H1) / 2), and applying it twice gives H1.
  const lie::Se3d half = interpolate(s, 0.5);
  EXPECT_LT(((half * half).matrix() - s.pose[1].matrix()).norm(), 1e-14);
}

// The SE(3) geodesic commutes with fixed left and right factors: interp(W H X) = W interp(H) X.
RC_GTEST_PROP(PoseStreamProperty, InterpolationIsBiInvariant, ()) {
  PoseStream s = three_poses(), c = three_poses();
  const lie::Se3d W(lie::So3d::exp(*invtest::uniform(0.0, 3.1) * *invtest::unit_vector()),
                    Eigen::Vector3d(*invtest::uniform(-2, 2), 0.5, -1));
  const lie::Se3d X(lie::So3d::exp(Eigen::Vector3d(*invtest::uniform(-1.5, 1.5), 0.3, -0.7)),
                    Eigen::Vector3d(0.1, *invtest::uniform(-1, 1), 0.2));
  for (lie::Se3d& p : c.pose) p = W * p * X;
  const double u = *invtest::uniform(0.0, 3.0);
  const Matrix4<double> lhs = interpolate(c, u).matrix(),
                        rhs = (W * interpolate(s, u) * X).matrix();
  RC_ASSERT((lhs - rhs).norm() < 1e-12);
}

// A smooth noisy stream with 2% of its poses replaced by gross outliers: every spike is removed,
// and only a few good samples with it.
TEST(PoseStream, RejectOutlierPosesRemovesSpikes) {
  std::mt19937 rng(8);
  std::normal_distribution<double> g(0, 1);
  PoseStream s;
  for (int k = 0; k < 3000; ++k) {
    const double t = 0.01 * k;
    Vector6d xi;
    xi << 0.4 * std::sin(0.7 * t), 0.3 * std::cos(0.5 * t), 0.2 * std::sin(1.1 * t + 1),
        0.2 * std::sin(0.3 * t), 0.1 * t, 0.05 * std::cos(t);
    Vector6d eta;
    for (int i = 0; i < 6; ++i) eta(i) = 1e-3 * g(rng) * (i < 3 ? 1.0 : 0.1);
    s.t.push_back(t);
    s.pose.push_back(lie::Se3d::exp(xi) * lie::Se3d::exp(eta));
  }
  std::vector<std::size_t> spikes;
  for (std::size_t k = 5; k < s.size(); k += 50) {
    Vector6d e;
    for (int i = 0; i < 6; ++i) e(i) = 0.5 * g(rng);
    s.pose[k] = s.pose[k] * lie::Se3d::exp(e);
    spikes.push_back(k);
  }
  const OutlierRejection r = reject_outlier_poses(s);
  for (std::size_t k : spikes) {
    EXPECT_TRUE(std::binary_search(r.removed.begin(), r.removed.end(), k)) << k;
  }
  EXPECT_LE(r.removed.size(), spikes.size() + 15);
  EXPECT_EQ(r.kept.size() + r.removed.size(), s.size());
  EXPECT_NO_THROW(r.kept.validate());
  EXPECT_THROW(reject_outlier_poses(s, 0.0), InvalidArgument);
  // The copy-free form the pipeline uses: the same indices; without_samples keeps the rest in
  // order (the sample after each removed one follows the one before it).
  EXPECT_EQ(outlier_pose_indices(s), r.removed);
  const PoseStream w = without_samples(s, r.removed);
  ASSERT_EQ(w.size(), r.kept.size());
  for (std::size_t k = 0, j = 0; k < s.size(); ++k) {
    if (std::binary_search(r.removed.begin(), r.removed.end(), k)) continue;
    EXPECT_EQ(w.t[j], s.t[k]);
    EXPECT_TRUE(w.pose[j].matrix() == s.pose[k].matrix());
    ++j;
  }
}

// A noise-free stop-and-go stream: still for 60 % of its samples, then smooth motion. The static
// samples make the residuals' median and MAD ~0, and the moving samples' curvature residuals
// (|acceleration| dt^2 / 8) must not read as spikes (they all did before the step floor, and the
// time alignment then found no motion). One gross spike in the motion is still removed.
TEST(PoseStream, RejectOutlierPosesKeepsTheMotionOfAMostlyStaticLog) {
  PoseStream s;
  for (int k = 0; k < 1000; ++k) {
    // Still until t = 6 s, then a smooth start (m' = 0 at the start: no velocity jump).
    const double t = 0.01 * k, m0 = std::max(0.0, t - 6.0), m = m0 * m0 / (1 + m0);
    Vector6d xi;
    xi << 0.4 * std::sin(0.9 * m), 0.3 * (1 - std::cos(0.7 * m)), 0.2 * std::sin(1.3 * m),
        0.2 * std::sin(0.5 * m), 0.1 * m * m, 0.05 * (1 - std::cos(m));
    s.t.push_back(t);
    s.pose.push_back(lie::Se3d::exp(xi));
  }
  EXPECT_TRUE(reject_outlier_poses(s).removed.empty());
  Vector6d e;
  e << 0.3, -0.2, 0.4, 0.1, 0.2, -0.1;
  s.pose[850] = s.pose[850] * lie::Se3d::exp(e);
  const OutlierRejection r = reject_outlier_poses(s);
  EXPECT_EQ(r.removed, std::vector<std::size_t>{850});
}

TEST(PoseStream, CursorMatchesInterpolate) {
  const PoseStream s = three_poses();
  StreamCursor cur(s);
  for (double u : {0.0, 0.2, 0.9, 1.0, 1.5, 2.9, 3.0, 0.1, 2.0}) {  // the last two go backwards
    EXPECT_LT((cur.at(u).matrix() - interpolate(s, u).matrix()).norm(), 1e-15) << u;
    EXPECT_EQ(cur.segment(), segment_index(s, u));
  }
}

}  // namespace
}  // namespace axxb::invariants
