// Tests of axxb/sim/trajectory.h: CVODE integration of dP/dt = P hat6(xi(t)) against closed
// forms, finite differences, the group structure, and the degenerate motion kinds.
#include "axxb/sim/trajectory.h"

#include <gtest/gtest.h>
#include <rapidcheck/gtest.h>

#include <Eigen/Eigenvalues>
#include <cmath>
#include <iostream>
#include <random>

#include "axxb/lie/se3.h"

namespace axxb::sim {
namespace {

using lie::Se3d;
using lie::So3d;

// Tolerance for the integrator against exact solutions: the default tolerances are 1e-12
// (relative) and 1e-14 (absolute) per step; over 60 s and ~1e4 steps the global error measured
// below stays under 1e-10, so 1e-9 is the brief's figure with a margin of 10.
constexpr double kIntegratorTolerance = 1e-9;

double pose_distance(const Se3d& a, const Se3d& b) { return (a.inverse() * b).log().norm(); }

Se3d some_pose() {
  Vector6d xi;
  xi << 0.3, -1.2, 2.0, 0.4, -0.1, 0.7;
  return Se3d::exp(xi);
}

TEST(Trajectory, ConstantVelocityMatchesClosedForm) {
  Vector6d xi;
  xi << 0.7, -0.4, 0.9, 0.1, 0.2, -0.3;
  const Se3d P0 = some_pose();
  const double t0 = 2.5;
  const Trajectory traj(VelocityProfile::constant(xi), P0, t0);
  std::vector<double> times;
  for (double t = -30; t <= 60; t += 0.37) times.push_back(t);
  times.push_back(t0);
  IntegrationStats stats;
  const auto P = traj.evaluate(times, &stats);
  ASSERT_TRUE(P.ok()) << P.error().message;
  double worst = 0;
  for (std::size_t i = 0; i < times.size(); ++i) {
    const Se3d exact = P0 * Se3d::exp((times[i] - t0) * xi);
    worst = std::max(worst, pose_distance(exact, (*P)[i]));
  }
  std::cout << "[ measured ] constant velocity, t in [-30, 60] s: max |log(P_exact^-1 P)| = "
            << worst << ", " << stats.steps << " steps, " << stats.reanchors << " re-anchors\n";
  EXPECT_LT(worst, kIntegratorTolerance);
  EXPECT_GT(stats.reanchors, 10);  // |omega| t reaches ~110 rad: re-anchoring was exercised
}

// A screw about one fixed body axis n with time-varying rates: xi(t) = (n a(t), n b(t)).
// All such xi commute (ad(xi1) xi2 = 0), so P(t) = P0 exp(int_t0^t xi) exactly, and z is not
// linear in t (unlike the constant case).
TEST(Trajectory, FixedAxisScrewWithVaryingRateMatchesClosedForm) {
  const Eigen::Vector3d n = Eigen::Vector3d(1, -2, 0.5).normalized();
  VelocityProfile p;
  p.offset << 0.2 * n, 0.05 * n;
  const double f[3] = {0.07, 0.31, 0.62}, a[3] = {0.8, 0.5, 0.3}, b[3] = {0.1, -0.05, 0.02},
               ph[3] = {0.3, 1.7, 4.0};
  for (int k = 0; k < 3; ++k) {
    Sinusoid s;
    s.amplitude << a[k] * n, b[k] * n;
    s.frequency_hz = f[k];
    s.phase_rad = ph[k];
    p.terms.push_back(s);
  }
  const double t0 = 1.0;
  auto integral = [&](double t) {  // int_t0^t xi
    Vector6d I = (t - t0) * p.offset;
    for (const Sinusoid& s : p.terms) {
      const double w = 2 * kPi * s.frequency_hz;
      I += (std::cos(w * t0 + s.phase_rad) - std::cos(w * t + s.phase_rad)) / w * s.amplitude;
    }
    return I;
  };
  const Se3d P0 = some_pose();
  const Trajectory traj(p, P0, t0);
  std::vector<double> times;
  for (double t = -20; t <= 60; t += 0.113) times.push_back(t);
  const auto P = traj.evaluate(times);
  ASSERT_TRUE(P.ok()) << P.error().message;
  double worst = 0;
  for (std::size_t i = 0; i < times.size(); ++i) {
    worst = std::max(worst, pose_distance(P0 * Se3d::exp(integral(times[i])), (*P)[i]));
  }
  std::cout << "[ measured ] fixed-axis screw, varying rate: max error " << worst << "\n";
  EXPECT_LT(worst, kIntegratorTolerance);
}

// For a general (non-commuting) profile there is no closed form: check the defining equation
// P^-1 dP/dt = hat6(xi(t)) with a Richardson-extrapolated central difference on the group,
// D(h) = (log(P(t)^-1 P(t+h)) - log(P(t)^-1 P(t-h))) / (2h), D = (4 D(h) - D(2h)) / 3.
TEST(Trajectory, GeneralProfileSatisfiesTheKinematicEquation) {
  std::mt19937_64 rng(42);
  const VelocityProfile p = random_profile(ProfileOptions{}, rng);
  const Se3d P0 = some_pose();
  const Trajectory traj(p, P0, 0.0);
  const double h = 1e-3;
  std::vector<double> times;
  for (int i = 0; i < 60; ++i) {
    const double t = 0.5 + i * 0.987;
    for (double d : {-2 * h, -h, 0.0, h, 2 * h}) times.push_back(t + d);
  }
  const auto P = traj.evaluate(times);
  ASSERT_TRUE(P.ok()) << P.error().message;
  double worst = 0, scale = 0;
  for (std::size_t i = 0; i < times.size(); i += 5) {
    const Se3d& Pt = (*P)[i + 2];
    const Se3d Pti = Pt.inverse();
    auto D = [&](std::size_t minus, std::size_t plus, double step) -> Vector6d {
      return ((Pti * (*P)[plus]).log() - (Pti * (*P)[minus]).log()) / (2 * step);
    };
    const Vector6d d = (4 * D(i + 1, i + 3, h) - D(i, i + 4, 2 * h)) / 3;
    const Vector6d xi = p(times[i + 2]);
    worst = std::max(worst, (d - xi).norm());
    scale = std::max(scale, xi.norm());
  }
  std::cout << "[ measured ] general profile: max |P^-1 dP/dt - xi| = " << worst
            << " (max |xi| = " << scale << ")\n";
  // Measured 1e-11; the O(h^4) truncation error of the extrapolated difference is ~1e-11.
  EXPECT_LT(worst, 1e-8);
  EXPECT_GT(scale, 0.1);
}

// The answer must not depend on the anchor schedule (a property of the exact solution).
TEST(Trajectory, ReanchoringScheduleDoesNotChangeTheAnswer) {
  std::mt19937_64 rng(7);
  const VelocityProfile p = random_profile(ProfileOptions{}, rng);
  IntegratorOptions tight, loose;
  tight.reanchor_angle = 0.1;
  loose.reanchor_angle = 2.5;
  std::vector<double> times;
  for (double t = 0; t <= 40; t += 0.5) times.push_back(t);
  const auto a = Trajectory(p, some_pose(), 0.0, tight).evaluate(times);
  const auto b = Trajectory(p, some_pose(), 0.0, loose).evaluate(times);
  ASSERT_TRUE(a.ok() && b.ok());
  double worst = 0;
  for (std::size_t i = 0; i < times.size(); ++i)
    worst = std::max(worst, pose_distance((*a)[i], (*b)[i]));
  EXPECT_LT(worst, kIntegratorTolerance);
}

// Global accuracy on a general profile: the default tolerances against a reference integrated
// with tolerances 100 times tighter and another anchor schedule, over the 60 s of a log.
TEST(Trajectory, DefaultTolerancesAreConvergedOnAGeneralProfile) {
  std::mt19937_64 rng(2024);
  const VelocityProfile p = random_profile(ProfileOptions{}, rng);
  IntegratorOptions reference;
  reference.relative_tolerance = 1e-14;
  reference.absolute_tolerance = 1e-16;
  reference.reanchor_angle = 0.3;
  std::vector<double> times;
  for (double t = 0; t <= 60; t += 0.25) times.push_back(t);
  const auto a = Trajectory(p, some_pose(), 0.0).evaluate(times);
  const auto b = Trajectory(p, some_pose(), 0.0, reference).evaluate(times);
  ASSERT_TRUE(a.ok() && b.ok());
  double worst = 0;
  for (std::size_t i = 0; i < times.size(); ++i) {
    worst = std::max(worst, pose_distance((*a)[i], (*b)[i]));
  }
  std::cout << "[ measured ] general profile, 60 s: default vs 100x tighter tolerances: " << worst
            << "\n";
  EXPECT_LT(worst, kIntegratorTolerance);
}

// Flow property: starting again from P(t1) at t1 gives the same P(t2); order of the requested
// times and single evaluations do not matter.
TEST(Trajectory, FlowPropertyAndEvaluationOrder) {
  std::mt19937_64 rng(3);
  const VelocityProfile p = random_profile(ProfileOptions{}, rng, 0.0);
  const Trajectory traj(p, some_pose(), 0.0);
  const auto P1 = traj.evaluate(13.7);
  ASSERT_TRUE(P1.ok());
  const Trajectory restarted(p, *P1, 13.7);
  const auto direct = traj.evaluate(std::vector<double>{31.2, -4.0, 13.7, 31.2});
  const auto via = restarted.evaluate(std::vector<double>{-4.0, 31.2});
  ASSERT_TRUE(direct.ok() && via.ok());
  EXPECT_LT(pose_distance((*direct)[0], (*via)[1]), kIntegratorTolerance);
  EXPECT_LT(pose_distance((*direct)[1], (*via)[0]), kIntegratorTolerance);
  EXPECT_LT(pose_distance((*direct)[2], *P1), kIntegratorTolerance);
  EXPECT_EQ(((*direct)[0].matrix() - (*direct)[3].matrix()).norm(), 0.0);
  const auto at_start = traj.evaluate(0.0);
  ASSERT_TRUE(at_start.ok());
  EXPECT_EQ((at_start->matrix() - some_pose().matrix()).norm(), 0.0);
}

TEST(Trajectory, PeriodicMotionReturnsAndRetraces) {
  ProfileOptions o;
  o.kind = MotionKind::kPeriodic;
  o.period_s = 10;
  std::mt19937_64 rng(11);
  const double t0 = 3.0;
  const VelocityProfile p = random_profile(o, rng, t0);
  for (const Sinusoid& s : p.terms) {
    const double k = s.frequency_hz * o.period_s;
    EXPECT_NEAR(k, std::round(k), 1e-12);
    EXPECT_EQ(s.phase_rad, 0.0);
  }
  const Trajectory traj(p, some_pose(), t0);
  const auto P = traj.evaluate(std::vector<double>{t0, t0 + 10, t0 + 30, t0 + 3.2, t0 + 6.8});
  ASSERT_TRUE(P.ok());
  EXPECT_LT(pose_distance((*P)[0], (*P)[1]), kIntegratorTolerance);
  EXPECT_LT(pose_distance((*P)[0], (*P)[2]), kIntegratorTolerance);
  EXPECT_LT(pose_distance((*P)[3], (*P)[4]), kIntegratorTolerance);  // symmetric about T/2
  EXPECT_GT(pose_distance((*P)[0], (*P)[3]), 1e-2);                  // but it does move
}

// Gram matrix of the relative rotation vectors log(R(t)^T R(t + 1 s)) over the log.
Eigen::Matrix3d rotation_gram(const ProfileOptions& o, unsigned seed) {
  std::mt19937_64 rng(seed);
  const Trajectory traj(random_profile(o, rng), Se3d(), 0.0);
  std::vector<double> times;
  for (double t = 0; t <= 60; t += 0.5) times.push_back(t);
  const auto P = traj.evaluate(times);
  EXPECT_TRUE(P.ok());
  Eigen::Matrix3d G = Eigen::Matrix3d::Zero();
  for (std::size_t i = 0; i + 2 < times.size(); ++i) {
    const Eigen::Vector3d w = ((*P)[i].so3().inverse() * (*P)[i + 2].so3()).log();
    G += w * w.transpose();
  }
  return G / static_cast<double>(times.size());
}

TEST(Trajectory, GeneralMotionExcitesRotationAboutAllAxes) {
  for (unsigned seed : {1u, 2u, 3u, 4u, 5u}) {
    const Eigen::Vector3d ev =
        Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(rotation_gram(ProfileOptions{}, seed))
            .eigenvalues();
    EXPECT_GT(ev(0), 0.05 * ev(2)) << "seed " << seed << ": eigenvalues " << ev.transpose();
    EXPECT_GT(std::sqrt(ev(2)), 0.05);  // relative rotations over 1 s of several degrees
  }
}

TEST(Trajectory, SingleAxisMotionRotatesAboutOneBodyAxis) {
  ProfileOptions o;
  o.kind = MotionKind::kSingleAxis;
  o.axis = Eigen::Vector3d(0, 3, 4);
  std::mt19937_64 rng(5);
  const Trajectory traj(random_profile(o, rng), some_pose(), 0.0);
  std::vector<double> times;
  for (double t = 0; t <= 30; t += 0.7) times.push_back(t);
  const auto P = traj.evaluate(times);
  ASSERT_TRUE(P.ok());
  const Eigen::Vector3d n = o.axis.normalized();
  for (std::size_t i = 1; i < times.size(); ++i) {
    const Eigen::Vector3d w = ((*P)[0].so3().inverse() * (*P)[i].so3()).log();
    if (w.norm() > 1e-3) {
      EXPECT_LT(w.cross(n).norm(), 1e-9 * std::max(1.0, w.norm()));
    }
  }
}

TEST(Trajectory, PureTranslationKeepsTheRotation) {
  ProfileOptions o;
  o.kind = MotionKind::kPureTranslation;
  std::mt19937_64 rng(5);
  const VelocityProfile p = random_profile(o, rng);
  const Trajectory traj(p, some_pose(), 0.0);
  const auto P = traj.evaluate(std::vector<double>{5, 17, 29});
  ASSERT_TRUE(P.ok());
  for (const Se3d& H : *P) {
    EXPECT_LT((H.rotation() - some_pose().rotation()).norm(), 1e-14);
    EXPECT_GT((H.translation() - some_pose().translation()).norm(), 1e-3);
  }
}

TEST(Trajectory, RefusesBadInput) {
  std::mt19937_64 rng(1);
  ProfileOptions bad;
  bad.min_frequency_hz = 0.7;
  EXPECT_THROW(random_profile(bad, rng), InvalidArgument);
  ProfileOptions periodic;
  periodic.kind = MotionKind::kPeriodic;
  periodic.period_s = 1.0;  // harmonics 1, 2, ... Hz: none in [0.05, 0.65]
  EXPECT_THROW(random_profile(periodic, rng), InvalidArgument);
  ProfileOptions axis;
  axis.kind = MotionKind::kSingleAxis;
  axis.axis.setZero();
  EXPECT_THROW(random_profile(axis, rng), InvalidArgument);
  IntegratorOptions io;
  io.reanchor_angle = 0;
  EXPECT_THROW(Trajectory(VelocityProfile::constant(Vector6d::Ones()), Se3d(), 0, io),
               InvalidArgument);
  Vector6d nan = Vector6d::Zero();
  nan(2) = std::nan("");
  EXPECT_THROW(VelocityProfile::constant(nan), InvalidArgument);
  const Trajectory ok(VelocityProfile::constant(Vector6d::Ones()), Se3d(), 0);
  EXPECT_THROW((void)ok.evaluate(std::vector<double>{1.0, INFINITY}), InvalidArgument);
  EXPECT_THROW(motion_kind_from_string("spiral"), InvalidArgument);
  EXPECT_EQ(motion_kind_from_string("single_axis"), MotionKind::kSingleAxis);
}

TEST(Trajectory, ReportsSolverFailureWhenStepsRunOut) {
  IntegratorOptions o;
  o.max_steps = 5;
  std::mt19937_64 rng(1);
  const Trajectory traj(random_profile(ProfileOptions{}, rng), Se3d(), 0, o);
  const auto P = traj.evaluate(std::vector<double>{60.0});
  ASSERT_FALSE(P.ok());
  EXPECT_EQ(P.error().code, ErrorCode::kSolverFailure);
  EXPECT_NE(P.error().message.find("5 steps"), std::string::npos) << P.error().message;
}

// Random constant velocities and start poses, over a few seconds either side of t0.
RC_GTEST_PROP(TrajectoryProperty, ConstantVelocityClosedForm, ()) {
  auto coord = [] {
    return *rc::gen::map(rc::gen::inRange(-1000, 1001), [](int k) { return k / 500.0; });
  };
  Vector6d xi, x0;
  for (int i = 0; i < 6; ++i) xi(i) = coord();
  for (int i = 0; i < 6; ++i) x0(i) = coord();
  const double t = coord() * 2;
  const Se3d P0 = Se3d::exp(x0);
  const auto P = Trajectory(VelocityProfile::constant(xi), P0, 0.5).evaluate(t);
  RC_ASSERT(P.ok());
  RC_LOG() << "xi = " << xi.transpose() << ", t = " << t;
  RC_ASSERT(pose_distance(P0 * Se3d::exp((t - 0.5) * xi), *P) < kIntegratorTolerance);
}

}  // namespace
}  // namespace axxb::sim
