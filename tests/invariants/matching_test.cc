// Tests of the Hungarian assignment and invariant matching (matching.h, docs/math.md 7 (i)).
#include "axxb/invariants/matching.h"

#include <gtest/gtest.h>
#include <rapidcheck/gtest.h>

#include <algorithm>
#include <numeric>
#include <random>

#include "invariants/gen.h"

namespace axxb::invariants {
namespace {

// Minimum total cost over all injective maps rows -> columns (n <= m) or columns -> rows.
double brute_force(const Eigen::MatrixXd& C) {
  const bool transpose = C.rows() > C.cols();
  const Eigen::MatrixXd M = transpose ? Eigen::MatrixXd(C.transpose()) : C;
  std::vector<long> cols(static_cast<std::size_t>(M.cols()));
  std::iota(cols.begin(), cols.end(), 0);
  double best = std::numeric_limits<double>::infinity();
  // Every permutation of the columns; the first M.rows() entries are the assignment (repeats of
  // the same prefix are harmless).
  do {
    double c = 0;
    for (long i = 0; i < M.rows(); ++i) c += M(i, cols[static_cast<std::size_t>(i)]);
    best = std::min(best, c);
  } while (std::next_permutation(cols.begin(), cols.end()));
  return best;
}

RC_GTEST_PROP(AssignmentProperty, MatchesBruteForce, ()) {
  const int n = *rc::gen::inRange(1, 7), m = *rc::gen::inRange(1, 7);
  // Integer-valued costs make ties common (the hard case for the potentials); some negative.
  const std::vector<int> v = *rc::gen::container<std::vector<int>>(static_cast<std::size_t>(n * m),
                                                                   rc::gen::inRange(-5, 20));
  Eigen::MatrixXd C(n, m);
  for (int i = 0; i < n; ++i) {
    for (int j = 0; j < m; ++j) C(i, j) = v[static_cast<std::size_t>(i * m + j)];
  }
  const Assignment a = solve_assignment(C);
  RC_ASSERT(a.row_to_col.size() == static_cast<std::size_t>(n));
  std::vector<char> used(static_cast<std::size_t>(m), 0);
  long assigned = 0;
  double total = 0;
  for (int i = 0; i < n; ++i) {
    const long j = a.row_to_col[static_cast<std::size_t>(i)];
    if (j < 0) continue;
    RC_ASSERT(j < m);
    RC_ASSERT(!used[static_cast<std::size_t>(j)]);
    used[static_cast<std::size_t>(j)] = 1;
    ++assigned;
    total += C(i, j);
  }
  RC_ASSERT(assigned == std::min(n, m));
  RC_ASSERT(std::abs(total - a.total_cost) < 1e-9);
  RC_ASSERT(std::abs(total - brute_force(C)) < 1e-9);
}

TEST(Assignment, RealValuedAgainstBruteForce) {
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-1, 1);
  for (int trial = 0; trial < 50; ++trial) {
    Eigen::MatrixXd C(6, 6);
    for (long i = 0; i < 36; ++i) C(i) = u(rng);
    EXPECT_NEAR(solve_assignment(C).total_cost, brute_force(C), 1e-12);
  }
}

TEST(Assignment, EdgeCases) {
  EXPECT_TRUE(solve_assignment(Eigen::MatrixXd(0, 3)).row_to_col.empty());
  const Assignment a = solve_assignment(Eigen::MatrixXd(2, 0));
  EXPECT_EQ(a.row_to_col, (std::vector<long>{-1, -1}));
  Eigen::MatrixXd C(1, 1);
  C << 4;
  EXPECT_EQ(solve_assignment(C).row_to_col, std::vector<long>{0});
  C(0, 0) = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW(solve_assignment(C), InvalidArgument);
}

TEST(Assignment, LargerPermutationIsRecovered) {
  const int n = 200;
  std::vector<long> perm(n);
  std::iota(perm.begin(), perm.end(), 0);
  std::shuffle(perm.begin(), perm.end(), std::mt19937(9));
  Eigen::MatrixXd C = Eigen::MatrixXd::Constant(n, n, 1.0);
  for (int i = 0; i < n; ++i) C(i, perm[static_cast<std::size_t>(i)]) = 0;
  EXPECT_EQ(solve_assignment(C).row_to_col, perm);
}

// A set of random motions (docs/math.md 7 (i) dispersions), B = X^-1 A X exp(noise), shuffled.
struct Sets {
  std::vector<lie::Se3d> A, B;
  std::vector<std::size_t> truth;  // truth[i] = index in B of A_i's partner
};

Sets make_sets(std::size_t n, double noise, unsigned seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> g(0, 1);
  const lie::Se3d X(lie::So3d::exp(Eigen::Vector3d(0.4, -0.8, 1.3)),
                    Eigen::Vector3d(0.1, 0.05, -0.2));
  Sets s;
  std::vector<lie::Se3d> b;
  for (std::size_t i = 0; i < n; ++i) {
    Vector6d xi;
    xi << 0.45 * g(rng), 0.3 * g(rng), 0.15 * g(rng), 0.135 * g(rng), 0.09 * g(rng), 0.045 * g(rng);
    const lie::Se3d A = lie::Se3d::exp(xi);
    Vector6d eta;
    for (int k = 0; k < 6; ++k) eta(k) = noise * g(rng);
    s.A.push_back(A);
    b.push_back(X.inverse() * A * X * lie::Se3d::exp(eta));
  }
  std::vector<std::size_t> perm(n);
  std::iota(perm.begin(), perm.end(), 0);
  std::shuffle(perm.begin(), perm.end(), rng);
  s.B.resize(n);
  s.truth.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    s.B[perm[i]] = b[i];
    s.truth[i] = perm[i];
  }
  return s;
}

double fraction_correct(const Match& m, const Sets& s) {
  std::size_t ok = 0;
  for (const auto& p : m.pairs) ok += s.truth[p.first] == p.second ? 1 : 0;
  return static_cast<double>(ok) / static_cast<double>(s.A.size());
}

TEST(Matching, NoiseFreeRecoversThePermutation) {
  const Sets s = make_sets(100, 0, 1);
  const Result<Match> m = match_by_invariants(s.A, s.B);
  ASSERT_TRUE(m.ok()) << m.error().message;
  EXPECT_EQ(m->pairs.size(), 100u);
  EXPECT_EQ(m->fraction_matched, 1.0);
  EXPECT_EQ(fraction_correct(*m, s), 1.0);
}

// docs/math.md 7 (i): n = 100, s = 1e-3 gave a fraction matched of 1.000.
TEST(Matching, LowNoiseRecoversThePermutation) {
  const Sets s = make_sets(100, 1e-3, 2);
  const Result<Match> m = match_by_invariants(s.A, s.B);
  ASSERT_TRUE(m.ok()) << m.error().message;
  const double correct = fraction_correct(*m, s);
  std::printf("n = 100, s = 1e-3: correct %.3f, kept %.3f, rejected %zu\n", correct,
              m->fraction_matched, m->rejected);
  EXPECT_GE(correct, 0.98);
  // Every kept pair is correct or close: the gate refuses the gross mismatches.
  EXPECT_GE(m->fraction_matched, 0.95);
}

// Gating: 20 of the 100 motions of B are replaced by unrelated ones, so 20 motions of A have no
// partner. The assignment still pairs them (it is complete); the gate must refuse those pairs.
TEST(Matching, GateRejectsMotionsWithoutPartner) {
  Sets s = make_sets(100, 1e-4, 3);
  const Sets other = make_sets(20, 0, 99);
  std::vector<char> orphan_a(100, 0);
  for (std::size_t i = 80; i < 100; ++i) {
    s.B[s.truth[i]] = other.B[i - 80];
    orphan_a[i] = 1;
  }
  const Result<Match> m = match_by_invariants(s.A, s.B);
  ASSERT_TRUE(m.ok()) << m.error().message;
  std::size_t wrong = 0, correct = 0;
  for (const auto& p : m->pairs) {
    if (orphan_a[p.first] || s.truth[p.first] != p.second) {
      ++wrong;
    } else {
      ++correct;
    }
  }
  std::printf("gate: kept %zu (correct %zu, wrong %zu), rejected %zu\n", m->pairs.size(), correct,
              wrong, m->rejected);
  EXPECT_GE(correct, 78u);
  EXPECT_LE(wrong, 2u);
  EXPECT_GE(m->rejected, 18u);
}

TEST(Matching, SameInvariantsAreAmbiguous) {
  const lie::Se3d A(lie::So3d::exp(Eigen::Vector3d(0.3, 0, 0)), Eigen::Vector3d(0, 0, 0.1));
  const std::vector<lie::Se3d> set(5, A);
  const Result<Match> m = match_by_invariants(set, set);
  ASSERT_FALSE(m.ok());
  EXPECT_EQ(m.error().code, ErrorCode::kAmbiguous);
}

TEST(Matching, BadArgumentsThrow) {
  const Sets s = make_sets(5, 0, 1);
  EXPECT_THROW((void)match_by_invariants({}, s.B), InvalidArgument);
  MatchOptions o;
  o.gate_chi2 = 0;
  EXPECT_THROW((void)match_by_invariants(s.A, s.B, o), InvalidArgument);
}

// The answer does not depend on the order of the inputs: permuting B permutes the pairs.
RC_GTEST_PROP(MatchingProperty, IndependentOfInputOrder, ()) {
  static const Sets s = make_sets(30, 1e-3, 4);
  static const Result<Match> m0 = match_by_invariants(s.A, s.B);
  RC_ASSERT(m0.ok());
  std::vector<std::size_t> perm(30);
  std::iota(perm.begin(), perm.end(), 0);
  std::shuffle(perm.begin(), perm.end(), std::mt19937(*rc::gen::arbitrary<unsigned>()));
  std::vector<lie::Se3d> B(30);
  for (std::size_t j = 0; j < 30; ++j) B[perm[j]] = s.B[j];
  const Result<Match> m = match_by_invariants(s.A, B);
  RC_ASSERT(m.ok());
  RC_ASSERT(m->pairs.size() == m0->pairs.size());
  for (std::size_t k = 0; k < m->pairs.size(); ++k) {
    RC_ASSERT(m->pairs[k].first == m0->pairs[k].first);
    RC_ASSERT(m->pairs[k].second == perm[m0->pairs[k].second]);
  }
}

}  // namespace
}  // namespace axxb::invariants
