// Tests of data selection (selection.h, Ma and Chirikjian's review, Section 4.1).
#include "axxb/invariants/selection.h"

#include <gtest/gtest.h>
#include <rapidcheck/gtest.h>

#include <random>

#include "invariants/gen.h"

namespace axxb::invariants {
namespace {

lie::Se3d motion(const Eigen::Vector3d& axis, double angle) {
  return lie::Se3d(lie::So3d::exp(axis.normalized() * angle), Eigen::Vector3d(0.1, 0.2, 0.3));
}

TEST(Selection, AxisAngleIsBetweenLines) {
  const lie::Se3d a = motion({1, 0, 0}, 0.5), b = motion({-1, 0, 0}, 0.7),
                  c = motion({0, 1, 1}, 1.0);
  EXPECT_NEAR(axis_angle(a, b), 0, 1e-15);  // anti-parallel axes are parallel lines
  EXPECT_NEAR(axis_angle(a, c), kPi / 2, 1e-15);
  EXPECT_NEAR(axis_angle(motion({1, 1, 0}, 0.3), motion({1, 0, 0}, 2.0)), kPi / 4, 1e-15);
  EXPECT_THROW(axis_angle(lie::Se3d(), a), InvalidArgument);
}

TEST(Selection, WellConditionedAngles) {
  EXPECT_FALSE(well_conditioned(motion({0, 0, 1}, 0.05)));
  EXPECT_TRUE(well_conditioned(motion({0, 0, 1}, 0.5)));
  EXPECT_FALSE(well_conditioned(motion({0, 0, 1}, kPi - 0.01)));
  SelectionOptions o;
  o.min_angle = 0;
  EXPECT_THROW(well_conditioned(motion({0, 0, 1}, 0.5), o), InvalidArgument);
}

TEST(Selection, PairsAreNonParallelAndWellConditioned) {
  // 0, 1: near-parallel about z; 2: about x; 3: tiny angle; 4: near pi; 5: about y.
  const std::vector<lie::Se3d> A = {motion({0, 0, 1}, 0.8),        motion({0, 0.05, 1}, 1.0),
                                    motion({1, 0, 0}, 0.6),        motion({0, 1, 0}, 0.01),
                                    motion({1, 1, 0}, kPi - 0.05), motion({0, 1, 0}, 0.9)};
  const auto pairs = well_conditioned_pairs(A);
  ASSERT_TRUE(pairs.ok()) << pairs.error().message;
  const std::vector<std::pair<std::size_t, std::size_t>> expected = {
      {0, 2}, {0, 5}, {1, 2}, {1, 5}, {2, 5}};
  EXPECT_EQ(*pairs, expected);
  for (const auto& p : *pairs) EXPECT_GE(axis_angle(A[p.first], A[p.second]), 0.35);
  const auto sel = select_well_conditioned(A);
  ASSERT_TRUE(sel.ok());
  EXPECT_EQ(*sel, (std::vector<std::size_t>{0, 1, 2, 5}));
}

TEST(Selection, ParallelAxesAreDegenerate) {
  const std::vector<lie::Se3d> A = {motion({0, 0, 1}, 0.8), motion({0, 0, -1}, 1.0),
                                    motion({0, 0.01, 1}, 0.5)};
  const auto pairs = well_conditioned_pairs(A);
  ASSERT_FALSE(pairs.ok());
  EXPECT_EQ(pairs.error().code, ErrorCode::kDegenerateMotion);
  EXPECT_FALSE(select_vector_quantization(A).ok());
}

// Consecutive motions of a slow trajectory: many nearly parallel axes in a few directions. VQ
// keeps one per direction cluster, the one with the largest angle.
TEST(Selection, VectorQuantizationSpreadsAxes) {
  std::mt19937 rng(4);
  std::normal_distribution<double> g(0, 0.05);
  const std::vector<Eigen::Vector3d> dirs = {{1, 0, 0}, {0, 1, 0}, {0, 0, 1}, {1, 1, 1}};
  std::vector<lie::Se3d> A;
  std::vector<std::size_t> dir_of;
  for (int k = 0; k < 200; ++k) {
    const std::size_t d = static_cast<std::size_t>(k) % dirs.size();
    const Eigen::Vector3d axis = dirs[d].normalized() + Eigen::Vector3d(g(rng), g(rng), g(rng));
    // Flip half of the axes: the same line, so the same cluster.
    const double sign = (k / 4) % 2 ? -1.0 : 1.0;
    A.push_back(motion(sign * axis, 0.3 + 0.002 * k));
    dir_of.push_back(d);
  }
  VectorQuantizationOptions o;
  o.clusters = 4;
  const auto sel = select_vector_quantization(A, o);
  ASSERT_TRUE(sel.ok()) << sel.error().message;
  ASSERT_EQ(sel->size(), 4u);
  std::vector<int> seen(4, 0);
  for (std::size_t i : *sel) ++seen[dir_of[i]];
  EXPECT_EQ(seen, (std::vector<int>{1, 1, 1, 1}));  // one per direction
  for (std::size_t a = 0; a < sel->size(); ++a) {
    for (std::size_t b = a + 1; b < sel->size(); ++b) {
      EXPECT_GT(axis_angle(A[(*sel)[a]], A[(*sel)[b]]), 0.5);
    }
  }
  // Each representative has the largest angle of its direction (the last ones of each).
  for (std::size_t i : *sel) EXPECT_GE(i, 190u);
  // Deterministic for a fixed seed.
  EXPECT_EQ(*select_vector_quantization(A, o), *sel);
}

TEST(Selection, VectorQuantizationArguments) {
  VectorQuantizationOptions o;
  o.clusters = 1;
  EXPECT_THROW((void)select_vector_quantization({motion({1, 0, 0}, 1)}, o), InvalidArgument);
  const auto few = select_vector_quantization({motion({1, 0, 0}, 1)});
  ASSERT_FALSE(few.ok());
  EXPECT_EQ(few.error().code, ErrorCode::kDegenerateMotion);
}

// Property: every selected pair satisfies the thresholds, and every pair of the result does.
RC_GTEST_PROP(SelectionProperty, SelectedPairsMeetThresholds, ()) {
  const int n = *rc::gen::inRange(2, 25);
  std::vector<lie::Se3d> A;
  for (int i = 0; i < n; ++i) A.push_back(*invtest::pose(invtest::uniform(0.0, kPi), 1.0));
  const SelectionOptions o;
  const auto pairs = well_conditioned_pairs(A, o);
  std::size_t expected = 0;
  for (int i = 0; i < n; ++i) {
    for (int j = i + 1; j < n; ++j) {
      const bool ok = well_conditioned(A[static_cast<std::size_t>(i)], o) &&
                      well_conditioned(A[static_cast<std::size_t>(j)], o) &&
                      axis_angle(A[static_cast<std::size_t>(i)], A[static_cast<std::size_t>(j)]) >=
                          o.min_axis_angle;
      expected += ok ? 1 : 0;
    }
  }
  if (expected == 0) {
    RC_ASSERT(!pairs.ok());
  } else {
    RC_ASSERT(pairs.ok());
    RC_ASSERT(pairs->size() == expected);
  }
}

}  // namespace
}  // namespace axxb::invariants
