// RapidCheck properties (ctest pins seed and 300 cases): recovery of random X from random
// exact motions, and invariance of every method to the order of the pairs.
#include <gtest/gtest.h>
#include <rapidcheck/gtest.h>

#include <algorithm>
#include <cmath>

#include "axxb/solvers/solvers.h"
#include "solver_test_util.h"

namespace axxb::solvers {
namespace {

using lie::Se3d;

struct Case {
  Se3d X;
  std::vector<Se3d> A, B;
};

// n in [3, 20] motions with angles uniform in [0.05, 3.0] rad about uniform random axes. The
// randomness comes from one drawn seed, so a failure shrinks to (seed, n) and is reproducible.
Case draw_case(double noise) {
  const int seed = *rc::gen::inRange(0, 1 << 30);
  const int n = *rc::gen::inRange(3, 21);
  std::mt19937 rng(static_cast<unsigned>(seed));
  std::uniform_real_distribution<double> u(0.05, 3.0);
  std::vector<double> angles;
  for (int i = 0; i < n; ++i) angles.push_back(u(rng));
  Case c;
  c.X = testing::random_x(rng);
  c.A = testing::motions_with_angles(angles, rng);
  c.B = testing::eye_motions(c.A, c.X, rng, noise, noise);
  RC_LOG() << "seed " << seed << " n " << n;
  return c;
}

// Random axes can come close to parallel for n = 3; the closed forms then amplify rounding by
// the conditioning. 1e-8 holds with margin over the 300 pinned cases (the fixed tests use 1e-9
// on well-spread data).
constexpr double kRecovery = 1e-8;

RC_GTEST_PROP(SolverProperty, EveryMethodRecoversRandomX, ()) {
  const Case c = draw_case(0);
  for (const MethodInfo& m : methods()) {
    if (m.name == "gradient") continue;  // ~30 ms per solve: covered by gradient_test.cc
    Result<HandEyeSolution> s = solve(m.method, c.A, c.B);
    RC_ASSERT(s.ok());
    RC_LOG() << " " << m.name << " rot " << testing::rotation_error(c.X, s->X) << " tran "
             << testing::translation_error(c.X, s->X);
    // tsai-lenz cannot represent a half-turn of X (Cayley vector tan(theta/2)); its rounding
    // grows as 1/cos^2(theta_X/2), so its tolerance is scaled accordingly.
    const double c2 = std::pow(std::cos(0.5 * c.X.so3().angle()), 2);
    const double tol = m.name == "tsai-lenz" ? kRecovery / std::max(c2, 1e-4) : kRecovery;
    RC_ASSERT(testing::rotation_error(c.X, s->X) <= tol);
    RC_ASSERT(testing::translation_error(c.X, s->X) <= tol);
  }
}

RC_GTEST_PROP(SolverProperty, EveryMethodIgnoresPairOrder, ()) {
  Case c = draw_case(1e-3);  // noisy: with exact data any order gives X trivially
  std::vector<std::size_t> perm(c.A.size());
  for (std::size_t i = 0; i < perm.size(); ++i) perm[i] = i;
  const int shift = *rc::gen::inRange(1, static_cast<int>(perm.size()));
  std::rotate(perm.begin(), perm.begin() + shift, perm.end());
  std::reverse(perm.begin(), perm.end());
  std::vector<Se3d> A2, B2;
  for (std::size_t i : perm) {
    A2.push_back(c.A[i]);
    B2.push_back(c.B[i]);
  }
  for (const MethodInfo& m : methods()) {
    if (m.name == "gradient") continue;  // ~30 ms per solve: covered by gradient_test.cc
    Result<HandEyeSolution> s1 = solve(m.method, c.A, c.B), s2 = solve(m.method, A2, B2);
    RC_ASSERT(s1.ok() == s2.ok());
    if (!s1.ok()) continue;
    RC_LOG() << m.name << " ";
    if (m.name == "zhao-linf") {
      // The L-infinity optimum (delta) is unique, its minimizer often is not: only the worst
      // pairs' cones are active, leaving flat directions (seen: X moved by 1.6e-4).
      RC_ASSERT(std::abs(s1->diagnostics.at("delta") - s2->diagnostics.at("delta")) <=
                1e-7 * std::max(1.0, s1->diagnostics.at("delta")));
      continue;
    }
    // Same sums in another order: equal to rounding for the closed forms. The Ceres methods
    // stop at their convergence tolerances along a different path (seen: 8.5e-9), and
    // daniilidis' null space comes from an iterative SVD of the stacked T whose rounding is
    // amplified by 1 / (sigma_6 - sigma_7), small under noise (seen: 3.3e-8).
    const bool iterative = m.name == "horaud-nonlinear" || m.name == "ml" || m.name == "daniilidis";
    const double tol = iterative ? 1e-7 : 1e-10;
    RC_ASSERT(testing::rotation_error(s1->X, s2->X) <= tol);
    RC_ASSERT((s1->X.translation() - s2->X.translation()).norm() <= tol);
  }
}

RC_GTEST_PROP(SolverProperty, ParkMartinIsEquivariantUnderChangeOfHandFrame, ()) {
  // Replacing the hand frame by G (A' = G^-1 A G, X' = G^-1 X) must give X' exactly.
  const Case c = draw_case(1e-3);
  std::mt19937 rng(static_cast<unsigned>(*rc::gen::inRange(0, 1 << 30)));
  const Se3d G = testing::random_x(rng);
  std::vector<Se3d> A2;
  for (const Se3d& a : c.A) A2.push_back(G.inverse() * a * G);
  Result<HandEyeSolution> s1 = park_martin(c.A, c.B), s2 = park_martin(A2, c.B);
  RC_ASSERT(s1.ok() && s2.ok());
  const Se3d expected = G.inverse() * s1->X;
  RC_ASSERT(testing::rotation_error(expected, s2->X) <= 1e-9);
  RC_ASSERT((expected.translation() - s2->X.translation()).norm() <= 1e-9);
}

}  // namespace
}  // namespace axxb::solvers
