// The global methods of Ma and Chirikjian's review, Sections 3.6.2-3.6.3 (heller-global: Shor SDP
// relaxation of Eq. 35; zhao-linf: the SOCP of Eq. 40), both solved with CSDP: exact recovery (X
// near half-turns too), global optimality of their own objectives against other methods' answers,
// the certificate, refusals, silence on stdout (also with a param.csdp in the working directory),
// unit equivariance and concurrent calls.
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <string>
#include <thread>

#include "axxb/lie/kronecker.h"
#include "axxb/solvers/solvers.h"
#include "common.h"
#include "csdp_problem.h"
#include "solver_test_util.h"

namespace axxb::solvers {
namespace {

using lie::Se3d;
using lie::So3d;
using testing::eye_motions;
using testing::motions_with_angles;
using testing::random_x;
using testing::rotation_error;
using testing::spread_angles;
using testing::translation_error;

// Required: SDP methods exact to their solver tolerance, <= 1e-6. (Measured <= 1e-14 for
// heller-global, whose SDP point is refined by Newton on the same cost, and <= 1e-12 for
// zhao-linf.)
constexpr double kSdpExact = 1e-6;
constexpr double kDeg = kPi / 180;
const char* const kGlobal[] = {"heller-global", "zhao-linf"};

bool contains(const std::string& s, const std::string& part) {
  return s.find(part) != std::string::npos;
}

// Eq. 35's cost as heller-global defines it: (1/n) sum |A_i X - X B_i|_F^2 with every
// translation (of A, B and X) divided by the length scale L; computed from the 4x4 matrices,
// independently of the solver's quadratic form.
double heller_cost(const std::vector<Se3d>& A, const std::vector<Se3d>& B, const Se3d& X,
                   double L) {
  const auto scaled = [L](const Se3d& H) { return Se3d(H.so3(), H.translation() / L).matrix(); };
  double c = 0;
  for (std::size_t i = 0; i < A.size(); ++i) {
    c += (scaled(A[i]) * scaled(X) - scaled(X) * scaled(B[i])).squaredNorm();
  }
  return c / static_cast<double>(A.size());
}

// Eq. 40's objective max_i |C_i x - d_i| at X (translations / L).
double linf_objective(const std::vector<Se3d>& A, const std::vector<Se3d>& B, const Se3d& X,
                      double L) {
  Eigen::Matrix<double, 12, 1> x;
  x.head<9>() = Eigen::Map<const Eigen::Matrix<double, 9, 1>>(X.rotation().data());
  x.tail<3>() = X.translation() / L;
  double m = 0;
  for (std::size_t i = 0; i < A.size(); ++i) {
    const lie::KroneckerSystem<double> s = lie::kronecker_system(
        Se3d(A[i].so3(), A[i].translation() / L), Se3d(B[i].so3(), B[i].translation() / L));
    m = std::max(m, (s.C * x - s.d).norm());
  }
  return m;
}

// X with rotation angle pi - delta about a random axis.
Se3d x_near_half_turn(std::mt19937& rng, double delta) {
  return Se3d(So3d::exp((kPi - delta) * testing::random_unit(rng)),
              0.3 * testing::random_unit(rng));
}

TEST(GlobalMethods, AreListedAndDispatchedBySolve) {
  std::vector<std::string> names;
  for (const MethodInfo& m : methods()) names.push_back(m.name);
  for (const char* name : kGlobal) {
    EXPECT_EQ(std::count(names.begin(), names.end(), name), 1) << name;
  }
  std::mt19937 rng(1);
  const Se3d X = random_x(rng);
  const std::vector<Se3d> A = motions_with_angles({0.5, 1.0, 1.5}, rng);
  for (const char* name : kGlobal) {
    Result<HandEyeSolution> s = solve(method_named(name), A, eye_motions(A, X, rng));
    ASSERT_TRUE(s.ok()) << name << ": " << s.error().message;
    EXPECT_EQ(s->method, name);
    EXPECT_LE(rotation_error(X, s->X), kSdpExact) << name;
  }
}

TEST(GlobalMethods, ExactOnExactDataWithAnglesFromSmallTo170Degrees) {
  for (unsigned seed = 1; seed <= 10; ++seed) {
    std::mt19937 rng(seed);
    const Se3d X = random_x(rng);
    const std::vector<Se3d> A = motions_with_angles(spread_angles(12, 0.01, 170 * kDeg), rng);
    const std::vector<Se3d> B = eye_motions(A, X, rng);
    for (const char* name : kGlobal) {
      Result<HandEyeSolution> s = solve(method_named(name), A, B);
      ASSERT_TRUE(s.ok()) << name << " seed " << seed << ": " << s.error().message;
      EXPECT_LE(rotation_error(X, s->X), kSdpExact) << name << " seed " << seed;
      EXPECT_LE(translation_error(X, s->X), kSdpExact) << name << " seed " << seed;
      EXPECT_LE(s->diagnostics.at("rotation_residual_rms"), kSdpExact) << name;
    }
  }
}

TEST(GlobalMethods, ExactForXNearAndAtHalfTurns) {
  // delta = 0 is an exact half-turn of X (R_X symmetric, vec(R_X) still a unique point for
  // the relaxation and for Eq. 40).
  unsigned seed = 30;
  for (double delta : {0.0, 1e-12, 1e-9, 1e-6, 1e-3, 0.1}) {
    std::mt19937 rng(++seed);
    const Se3d X = x_near_half_turn(rng, delta);
    const std::vector<Se3d> A = motions_with_angles(spread_angles(8, 0.3, 3.0), rng);
    const std::vector<Se3d> B = eye_motions(A, X, rng);
    for (const char* name : kGlobal) {
      Result<HandEyeSolution> s = solve(method_named(name), A, B);
      ASSERT_TRUE(s.ok()) << name << " delta " << delta << ": " << s.error().message;
      EXPECT_LE(rotation_error(X, s->X), kSdpExact) << name << " delta " << delta;
      EXPECT_LE(translation_error(X, s->X), kSdpExact) << name << " delta " << delta;
    }
  }
}

TEST(GlobalMethods, ExactOnMinimalTwoMotionsAndOnRelativeRotationsBeyond120Degrees) {
  for (unsigned seed = 1; seed <= 5; ++seed) {
    std::mt19937 rng(100 + seed);
    const Se3d X = random_x(rng);
    const Eigen::Vector3d n1 = testing::random_unit(rng);
    const std::vector<Se3d> two = {
        Se3d(So3d::exp(0.7 * n1), Eigen::Vector3d(0.2, -0.1, 0.4)),
        Se3d(So3d::exp(1.9 * n1.unitOrthogonal()), Eigen::Vector3d(-0.3, 0.5, 0.1))};
    const std::vector<Se3d> wide =
        motions_with_angles(spread_angles(8, 125 * kDeg, 178 * kDeg), rng);
    for (const std::vector<Se3d>* A : {&two, &wide}) {
      const std::vector<Se3d> B = eye_motions(*A, X, rng);
      for (const char* name : kGlobal) {
        Result<HandEyeSolution> s = solve(method_named(name), *A, B);
        ASSERT_TRUE(s.ok()) << name << ": " << s.error().message;
        EXPECT_LE(rotation_error(X, s->X), kSdpExact) << name << " n " << A->size();
        EXPECT_LE(translation_error(X, s->X), kSdpExact) << name << " n " << A->size();
      }
    }
  }
}

TEST(HellerGlobal, CertificateOnExactData) {
  std::mt19937 rng(7);
  const Se3d X = random_x(rng);
  const std::vector<Se3d> A = motions_with_angles(spread_angles(10, 0.2, 2.5), rng);
  Result<HandEyeSolution> s = heller_global(A, eye_motions(A, X, rng));
  ASSERT_TRUE(s.ok()) << s.error().message;
  const auto& d = s->diagnostics;
  EXPECT_EQ(d.at("relaxation_tight"), 1);
  EXPECT_LE(d.at("rank_ratio"), 1e-5);
  EXPECT_NEAR(d.at("eigenvalue_1"), 4.0, 1e-6);  // |(vec R, 1)|^2 = 3 + 1
  EXPECT_LE(std::abs(d.at("sdp_relative_gap")), 1e-6);
  EXPECT_LE(std::abs(d.at("cost")), 1e-12);  // the global minimum of exact data is 0
  EXPECT_LE(std::abs(d.at("sdp_dual_objective")), 1e-6);
  EXPECT_LE(d.at("optimality_gap_bound"), 1e-6);
}

TEST(HellerGlobal, NoisyDataCostIsAtMostThatOfParkMartinAndMlAndTheCertificateIsTight) {
  for (unsigned seed = 1; seed <= 8; ++seed) {
    std::mt19937 rng(500 + seed);
    const Se3d X = random_x(rng);
    const int n = seed % 2 ? 10 : 40;
    const std::vector<Se3d> A = motions_with_angles(spread_angles(n, 0.1, 3.0), rng);
    const double noise = seed <= 4 ? 1e-3 : 2e-2;
    const std::vector<Se3d> B = eye_motions(A, X, rng, noise, noise);
    Result<HandEyeSolution> h = heller_global(A, B);
    ASSERT_TRUE(h.ok()) << h.error().message;
    const auto& d = h->diagnostics;
    const double L = d.at("length_scale");
    EXPECT_NEAR(L, detail::global_length_scale(A, B), 1e-15);
    const double cost = heller_cost(A, B, h->X, L);
    EXPECT_NEAR(cost, d.at("cost"), 1e-12 * (1 + cost));
    // Certificate: rank 1, zero gap, and the cost of the returned X at the SDP lower bound.
    EXPECT_EQ(d.at("relaxation_tight"), 1) << "seed " << seed;
    EXPECT_LE(d.at("rank_ratio"), 1e-5) << "seed " << seed;
    EXPECT_LE(std::abs(d.at("sdp_relative_gap")), 1e-6) << "seed " << seed;
    EXPECT_LE(d.at("optimality_gap_bound"), 1e-6) << "seed " << seed;
    // Global optimality: no other estimate does better on the same objective (rounding aside).
    for (const char* other : {"park-martin", "ml", "andreff", "daniilidis"}) {
      Result<HandEyeSolution> o = solve(method_named(other), A, B);
      ASSERT_TRUE(o.ok()) << other;
      EXPECT_LE(cost, heller_cost(A, B, o->X, L) + 1e-13) << other << " seed " << seed;
    }
    // Nor does any small perturbation of X (local check of the Newton refinement).
    for (int k = 0; k < 6; ++k) {
      Vector6d e = Vector6d::Zero();
      e(k) = 1e-4;
      EXPECT_LT(cost, heller_cost(A, B, h->X * Se3d::exp(e), L)) << "seed " << seed;
    }
  }
}

TEST(ZhaoLinf, NoisyDataMaxResidualIsAtMostThatOfParkMartin) {
  for (unsigned seed = 1; seed <= 8; ++seed) {
    std::mt19937 rng(600 + seed);
    const Se3d X = random_x(rng);
    const int n = seed % 2 ? 10 : 40;
    const std::vector<Se3d> A = motions_with_angles(spread_angles(n, 0.1, 3.0), rng);
    const double noise = seed <= 4 ? 1e-3 : 2e-2;
    const std::vector<Se3d> B = eye_motions(A, X, rng, noise, noise);
    Result<HandEyeSolution> z = zhao_linf(A, B);
    ASSERT_TRUE(z.ok()) << z.error().message;
    const auto& d = z->diagnostics;
    const double L = d.at("length_scale");
    const double final_delta = linf_objective(A, B, z->X, L);
    EXPECT_NEAR(final_delta, d.at("delta_final"), 1e-12);
    // delta (Eq. 40 over all 3x3 matrices) is a lower bound on the max residual of any X.
    EXPECT_LE(d.at("delta"), final_delta + 1e-9);
    EXPECT_LE(std::abs(d.at("duality_gap")), 1e-6);
    EXPECT_LE(std::abs(d.at("translation_duality_gap")), 1e-6);
    EXPECT_NEAR(d.at("rotation_scale"), 1.0, 0.1);
    for (const char* other : {"park-martin", "andreff", "heller-global"}) {
      Result<HandEyeSolution> o = solve(method_named(other), A, B);
      ASSERT_TRUE(o.ok()) << other;
      const double theirs = linf_objective(A, B, o->X, L);
      EXPECT_LE(d.at("delta"), theirs + 1e-9) << other << " seed " << seed;
      EXPECT_LE(final_delta, theirs) << other << " seed " << seed;
    }
  }
}

TEST(GlobalMethods, PairOrderChangesNeitherTheHellerXNorTheZhaoOptimum) {
  // heller-global's minimizer is unique (certified rank 1, then Newton to rounding); Eq. 40's
  // optimal value is unique but its minimizer need not be (zhao_linf.cc), so only delta is
  // compared there.
  for (unsigned seed = 1; seed <= 4; ++seed) {
    std::mt19937 rng(700 + seed);
    const Se3d X = random_x(rng);
    const std::vector<Se3d> A = motions_with_angles(spread_angles(3 + 4 * seed, 0.05, 3.0), rng);
    const std::vector<Se3d> B = eye_motions(A, X, rng, 1e-3, 1e-3);
    const std::vector<Se3d> A2(A.rbegin(), A.rend()), B2(B.rbegin(), B.rend());
    Result<HandEyeSolution> h1 = heller_global(A, B), h2 = heller_global(A2, B2);
    ASSERT_TRUE(h1.ok() && h2.ok());
    EXPECT_LE(rotation_error(h1->X, h2->X), 1e-12) << "seed " << seed;
    EXPECT_LE((h1->X.translation() - h2->X.translation()).norm(), 1e-12) << "seed " << seed;
    Result<HandEyeSolution> z1 = zhao_linf(A, B), z2 = zhao_linf(A2, B2);
    ASSERT_TRUE(z1.ok() && z2.ok());
    EXPECT_NEAR(z1->diagnostics.at("delta"), z2->diagnostics.at("delta"), 1e-8) << seed;
  }
}

TEST(GlobalMethods, ResultsAreEquivariantUnderAChangeOfLengthUnit) {
  std::mt19937 rng(8);
  const Se3d X = random_x(rng);
  const std::vector<Se3d> A = motions_with_angles(spread_angles(12, 0.2, 2.8), rng);
  const std::vector<Se3d> B = eye_motions(A, X, rng, 1e-3, 1e-3);
  std::vector<Se3d> Amm, Bmm;
  for (std::size_t i = 0; i < A.size(); ++i) {
    Amm.emplace_back(A[i].so3(), 1000 * A[i].translation());
    Bmm.emplace_back(B[i].so3(), 1000 * B[i].translation());
  }
  for (const char* name : kGlobal) {
    Result<HandEyeSolution> m = solve(method_named(name), A, B),
                            mm = solve(method_named(name), Amm, Bmm);
    ASSERT_TRUE(m.ok() && mm.ok()) << name;
    // Same problem after scaling by L: equal up to CSDP's path (heller-global: to rounding).
    EXPECT_LE(rotation_error(m->X, mm->X), 1e-8) << name;
    EXPECT_LE((1000 * m->X.translation() - mm->X.translation()).norm(), 1e-5) << name;
  }
}

TEST(GlobalMethods, RefuseDegenerateData) {
  std::mt19937 rng(9);
  const Se3d X = random_x(rng);
  const Eigen::Vector3d n = testing::random_unit(rng);
  const std::vector<Se3d> parallel = {Se3d(So3d::exp(0.4 * n), Eigen::Vector3d(0.3, 0, 0.1)),
                                      Se3d(So3d::exp(1.3 * n), Eigen::Vector3d(0, 0.2, -0.1)),
                                      Se3d(So3d::exp(-2.2 * n), Eigen::Vector3d(0.1, -0.1, 0.4))};
  const std::vector<Se3d> translations = {Se3d(So3d(), Eigen::Vector3d(0.3, 0, 0)),
                                          Se3d(So3d(), Eigen::Vector3d(0, 0.2, 0.1)),
                                          Se3d(So3d(), Eigen::Vector3d(0.1, -0.1, 0.4))};
  const std::vector<Se3d> one = motions_with_angles({0.8}, rng);
  for (const char* name : kGlobal) {
    Result<HandEyeSolution> s = solve(method_named(name), parallel, eye_motions(parallel, X, rng));
    ASSERT_FALSE(s.ok()) << name;
    EXPECT_EQ(s.error().code, ErrorCode::kDegenerateMotion) << name;
    EXPECT_TRUE(contains(s.error().message, "parallel")) << s.error().message;
    EXPECT_TRUE(contains(s.error().message, name)) << s.error().message;
    s = solve(method_named(name), translations, eye_motions(translations, X, rng));
    ASSERT_FALSE(s.ok()) << name;
    EXPECT_EQ(s.error().code, ErrorCode::kDegenerateMotion) << name;
    EXPECT_TRUE(contains(s.error().message, "pure translations")) << s.error().message;
    s = solve(method_named(name), one, eye_motions(one, X, rng));
    ASSERT_FALSE(s.ok()) << name;
    EXPECT_EQ(s.error().code, ErrorCode::kTooFewSamples) << name;
  }
}

TEST(ZhaoLinf, RefusesWhenTheTranslationsDoNotFixTheScaleOfVecR) {
  // Rotations about the hand origin: t_A = 0, so d_i = 0 in Eq. 40 and x = 0 is optimal.
  std::mt19937 rng(10);
  const Se3d X = random_x(rng);
  std::vector<Se3d> A;
  for (double th : {0.5, 1.2, 2.0, 2.7})
    A.emplace_back(So3d::exp(th * testing::random_unit(rng)), Eigen::Vector3d::Zero());
  const std::vector<Se3d> B = eye_motions(A, X, rng);
  Result<HandEyeSolution> z = zhao_linf(A, B);
  ASSERT_FALSE(z.ok());
  EXPECT_EQ(z.error().code, ErrorCode::kDegenerateMotion);
  EXPECT_TRUE(contains(z.error().message, "shrank vec(R_X)")) << z.error().message;
  // The same data are fine for heller-global, whose rotation is constrained to SO(3).
  Result<HandEyeSolution> h = heller_global(A, B);
  ASSERT_TRUE(h.ok()) << h.error().message;
  EXPECT_LE(rotation_error(X, h->X), kSdpExact);
  EXPECT_LE(translation_error(X, h->X), kSdpExact);
}

TEST(HellerGlobal, RefusesWhenTheRelaxationIsNotTight) {
  // Two half-turns about orthogonal axes with no translation (t_A = t_B = 0, X a pure
  // rotation): R_X n_B = +-n_A for each axis, so four rotations fit exactly (cost 0). The
  // relaxation's solution is a mixture of them (measured: four eigenvalues 1, ratio 1), so X
  // is not determined: refused as ambiguous although the rounded rotation attains the bound.
  std::mt19937 rng(11);
  const Se3d X(testing::random_rotation(rng), Eigen::Vector3d::Zero());
  const Eigen::Vector3d n1 = testing::random_unit(rng);
  const std::vector<Se3d> A = {Se3d(So3d::exp(kPi * n1), Eigen::Vector3d::Zero()),
                               Se3d(So3d::exp(kPi * n1.unitOrthogonal()), Eigen::Vector3d::Zero())};
  Result<HandEyeSolution> h = heller_global(A, eye_motions(A, X, rng));
  ASSERT_FALSE(h.ok());
  EXPECT_EQ(h.error().code, ErrorCode::kAmbiguous) << h.error().message;
  EXPECT_TRUE(contains(h.error().message, "not tight")) << h.error().message;
  EXPECT_TRUE(contains(h.error().message, "relaxation_tight = 0")) << h.error().message;
}

TEST(GlobalMethods, PrintNothingEvenWithAParamCsdpInTheWorkingDirectory) {
  // CSDP's initparams() would read ./param.csdp: with these lines CSDP would print every
  // iteration and stop after one. The solvers must neither read it nor print.
  char dir_template[] = "/tmp/axxb_global_test_XXXXXX";
  const char* dir = mkdtemp(dir_template);
  ASSERT_NE(dir, nullptr);
  const std::string param = std::string(dir) + "/param.csdp";
  {
    std::ofstream f(param);
    f << "axtol=1.0e-1\natytol=1.0e-1\nobjtol=1.0e-1\nmaxiter=1\nprintlevel=3\n";
  }
  char old_dir[4096];
  ASSERT_NE(getcwd(old_dir, sizeof old_dir), nullptr);
  ASSERT_EQ(chdir(dir), 0);
  std::mt19937 rng(12);
  const Se3d X = random_x(rng);
  const std::vector<Se3d> A = motions_with_angles(spread_angles(10, 0.2, 2.5), rng);
  const std::vector<Se3d> B = eye_motions(A, X, rng);
  ::testing::internal::CaptureStdout();
  std::vector<Result<HandEyeSolution>> results;
  for (const char* name : kGlobal) results.push_back(solve(method_named(name), A, B));
  std::fflush(stdout);
  const std::string printed = ::testing::internal::GetCapturedStdout();
  EXPECT_EQ(chdir(old_dir), 0);
  std::remove(param.c_str());
  rmdir(dir);
  EXPECT_EQ(printed, "");
  for (const Result<HandEyeSolution>& s : results) {
    ASSERT_TRUE(s.ok()) << s.error().message;
    EXPECT_LE(rotation_error(X, s->X), kSdpExact) << s->method;  // not stopped after 1 step
  }
}

TEST(GlobalMethods, ConcurrentCallsGiveTheSerialResults) {
  // CSDP is not re-entrant (a function-static work table in op_o.c); the SDP glue serializes
  // the calls, so threads are safe and get the answers of serial calls.
  std::mt19937 rng(13);
  std::vector<std::vector<Se3d>> As, Bs;
  for (int k = 0; k < 4; ++k) {
    const Se3d X = random_x(rng);
    As.push_back(motions_with_angles(spread_angles(12, 0.2, 2.5), rng));
    Bs.push_back(eye_motions(As.back(), X, rng, 1e-3, 1e-3));
  }
  for (const char* name : kGlobal) {
    std::vector<Se3d> serial, parallel(4);
    for (int k = 0; k < 4; ++k) serial.push_back(solve(method_named(name), As[k], Bs[k])->X);
    std::vector<std::thread> threads;
    for (int k = 0; k < 4; ++k) {
      threads.emplace_back([&, k] { parallel[k] = solve(method_named(name), As[k], Bs[k])->X; });
    }
    for (std::thread& t : threads) t.join();
    for (int k = 0; k < 4; ++k) {
      EXPECT_LE((serial[k].matrix() - parallel[k].matrix()).norm(), 1e-12) << name << " " << k;
    }
  }
}

TEST(SdpProblem, SolvesASmallKnownSdpAndRefusesAnEmptyConstraint) {
  // max tr(C X) over 2x2 X >= 0 with tr(X) = 1: the largest eigenvalue of C.
  detail::SdpProblem p({2});
  p.add_objective_entry(0, 0, 0, 2.0);
  p.add_objective_entry(0, 0, 1, 1.0);
  p.add_objective_entry(0, 1, 1, 2.0);
  const int k = p.add_constraint(1.0);
  p.add_constraint_term(k, 0, 0, 0, 1.0);
  p.add_constraint_term(k, 0, 1, 1, 1.0);
  Result<detail::SdpSolution> s = p.solve();
  ASSERT_TRUE(s.ok()) << s.error().message;
  EXPECT_NEAR(s->primal_objective, 3.0, 1e-7);
  EXPECT_NEAR(s->dual_objective, 3.0, 1e-7);
  EXPECT_NEAR(s->X[0](0, 1), 0.5, 1e-6);  // X = v v^T, v = (1, 1) / sqrt(2)
  p.add_constraint(0.0);                  // no entry
  Result<detail::SdpSolution> e = p.solve();
  ASSERT_FALSE(e.ok());
  EXPECT_EQ(e.error().code, ErrorCode::kSolverFailure);
  EXPECT_THROW(p.add_constraint_term(0, 0, 2, 0, 1.0), InvalidArgument);
  EXPECT_THROW(detail::SdpProblem({0}), InvalidArgument);
}

}  // namespace
}  // namespace axxb::solvers
