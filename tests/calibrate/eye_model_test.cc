// The residual model of calibrate's refinement (calibrate/src/eye_model.h): the analytic Jacobian
// of eye_residual against central differences in the tangent space (X exp(dx), W exp(dw),
// tau + dt), the Ceres cost's ambient Jacobians against it through the manifold, and the
// residual's value against invariants::interpolate.
#include "eye_model.h"

#include <gtest/gtest.h>
#include <rapidcheck.h>
#include <rapidcheck/gtest.h>

#include <vector>

#include "axxb/invariants/stream.h"
#include "support/generators.h"
#include "support/numdiff.h"

namespace axxb::calibrate::detail {
namespace {

using Matrix6x13 = Eigen::Matrix<double, 6, 13>;
using Vector13d = Eigen::Matrix<double, 13, 1>;

// A hand log of 12 samples at irregular stamps (dt in [5, 15] ms), each step a random motion of
// up to 0.1 rad and 0.05 length units: segments with different velocities and durations.
rc::Gen<PoseStream> gen_hand() {
  return rc::gen::apply(
      [](const Se3d& H0, const std::vector<Vector6d>& steps, const std::vector<double>& dts) {
        PoseStream s;
        s.t.push_back(0.0);
        s.pose.push_back(H0);
        for (std::size_t k = 0; k < steps.size(); ++k) {
          s.t.push_back(s.t.back() + dts[k]);
          s.pose.push_back(s.pose.back() * Se3d::exp(steps[k]));
        }
        return s;
      },
      testing::gen_pose(),
      rc::gen::container<std::vector<Vector6d>>(11, testing::gen_vector6(0.05)),
      rc::gen::container<std::vector<double>>(11, testing::gen_uniform(0.005, 0.015)));
}

rc::Gen<NoiseModel> gen_noise() {
  return rc::gen::apply(
      [](double er, double et, double hr, double ht, double je, double jh) {
        NoiseModel n;
        n.eye_r = er;
        n.eye_t = et;
        n.hand_r = hr;
        n.hand_t = ht;
        n.jitter_eye = je;
        n.jitter_hand = jh;
        return n;
      },
      testing::gen_log_uniform(1e-7, 1e-5), testing::gen_log_uniform(1e-7, 1e-5),
      testing::gen_log_uniform(1e-7, 1e-5), testing::gen_log_uniform(1e-7, 1e-5),
      testing::gen_log_uniform(1e-8, 1e-5), testing::gen_log_uniform(1e-8, 1e-5));
}

struct Case {
  PoseStream hand;
  NoiseModel noise;
  Se3d X, W, Q_inv;
  Vector6d velocity;
  double s = 0, tau = 0;
};

// An eye sample whose hand time s + tau lies at fraction u in [0.1, 0.9] of an interior hand
// segment (the tau derivative is one-sided at segment ends), and whose pose is W P X off by a
// rotation of up to 0.5 rad, so that J_r^-1(log R_E) is not the identity.
rc::Gen<Case> gen_case() {
  return rc::gen::apply(
      [](const PoseStream& hand, const NoiseModel& noise, const Se3d& X, const Se3d& W, int k,
         double u, double tau, const Vector6d& miss, const Vector6d& v) {
        Case c{hand, noise, X, W, Se3d(), v};
        c.tau = tau;
        c.s = hand.t[k] + u * (hand.t[k + 1] - hand.t[k]) - tau;
        const Se3d Q = W * invariants::interpolate(hand, c.s + tau) * X * Se3d::exp(miss);
        c.Q_inv = Q.inverse();
        return c;
      },
      gen_hand(), gen_noise(), testing::gen_pose(), testing::gen_pose(), rc::gen::inRange(1, 10),
      testing::gen_uniform(0.1, 0.9), testing::gen_uniform(-2.0, 2.0),
      testing::gen_tangent(testing::gen_uniform(0.0, 0.5), 0.2), testing::gen_vector6(2.0));
}

Vector6d residual_at(const HandModel& m, const Case& c, const Vector13d& d) {
  return eye_residual(m, c.Q_inv, c.s, c.noise, c.velocity, c.X * Se3d::exp(d.head<6>()),
                      c.W * Se3d::exp(d.segment<6>(6)), c.tau + d(12));
}

RC_GTEST_PROP(EyeModel, AnalyticJacobianMatchesCentralDifferences, ()) {
  const Case c = *gen_case();
  const HandModel m(c.hand);
  Matrix6x13 J;
  const Vector6d r = eye_residual(m, c.Q_inv, c.s, c.noise, c.velocity, c.X, c.W, c.tau, &J);
  RC_ASSERT((r - residual_at(m, c, Vector13d::Zero())).norm() <= 1e-12 * (1 + r.norm()));
  const Matrix6x13 Jn = testing::central_difference<6, 13>(
      [&](const Vector13d& d) { return residual_at(m, c, d); }, Vector13d::Zero());
  // Whitened residuals are ~1/sigma times the pose error (up to ~3e3 here): a relative test.
  RC_ASSERT((J - Jn).norm() <= 1e-6 * std::max(1.0, Jn.norm()));
}

RC_GTEST_PROP(EyeModel, CostAmbientJacobiansMapToTheTangentJacobian, ()) {
  const Case c = *gen_case();
  const HandModel m(c.hand);
  double x[7], w[7], tau[1] = {c.tau};
  to_parameters(c.X, x);
  to_parameters(c.W, w);
  const double* params[3] = {x, w, tau};
  Eigen::Matrix<double, 6, 7, Eigen::RowMajor> Jx, Jw;
  Vector6d Jt, r;
  double* jac[3] = {Jx.data(), Jw.data(), Jt.data()};
  const EyeCost cost(&m, c.Q_inv, c.s, c.noise, c.velocity);
  RC_ASSERT(cost.Evaluate(params, r.data(), jac));

  Matrix6x13 J;
  const Vector6d r0 = eye_residual(m, c.Q_inv, c.s, c.noise, c.velocity, c.X, c.W, c.tau, &J);
  RC_ASSERT((r - r0).norm() <= 1e-12 * (1 + r0.norm()));
  const Se3RightManifold manifold;
  Eigen::Matrix<double, 7, 6, Eigen::RowMajor> Px, Pw;
  manifold.PlusJacobian(x, Px.data());
  manifold.PlusJacobian(w, Pw.data());
  const double scale = std::max(1.0, J.norm());
  RC_ASSERT((Jx * Px - J.leftCols<6>()).norm() <= 1e-12 * scale);
  RC_ASSERT((Jw * Pw - J.middleCols<6>(6)).norm() <= 1e-12 * scale);
  RC_ASSERT((Jt - J.col(12)).norm() <= 1e-12 * scale);
}

// With unit noise and no jitter the whitened residual is the plain pose error
// (log R_E, t_E), E = Q^-1 W P(s + tau) X, with P from invariants::interpolate.
RC_GTEST_PROP(EyeModel, UnitNoiseResidualIsThePoseError, ()) {
  Case c = *gen_case();
  c.noise = NoiseModel{};
  const HandModel m(c.hand);
  const Se3d E = c.Q_inv * c.W * invariants::interpolate(c.hand, c.s + c.tau) * c.X;
  Vector6d e;
  e << E.so3().log(), E.translation();
  const Vector6d r = eye_residual(m, c.Q_inv, c.s, c.noise, c.velocity, c.X, c.W, c.tau);
  RC_ASSERT((r - e).norm() <= 1e-9 * (1 + e.norm()));
}

}  // namespace
}  // namespace axxb::calibrate::detail
