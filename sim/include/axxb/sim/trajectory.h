// axxb/sim/trajectory.h: smooth rigid-body trajectories from body-velocity profiles.
//
// A hand trajectory P(t) = T_base_hand solves the kinematic equation on SE(3)
//   dP/dt = P hat6(xi(t)),  P(t0) = P0,
// with xi = (omega, v) the body velocity (rad/s, m/s), rotation first (docs/conventions.md). It is
// integrated with SUNDIALS CVODE in local exponential coordinates around a moving anchor:
//   P(t) = P_a exp(z(t)),  dz/dt = J_r(z)^-1 xi(t)   (docs/math.md 1, right Jacobian),
// which follows from exp(z + dz) = exp(z) exp(J_r(z) dz). When the rotation part of z exceeds
// IntegratorOptions::reanchor_angle the anchor moves to the current pose and z restarts at 0,
// so J_r^-1 stays far from its singularity at |omega_z| = 2 pi and exp/log stay accurate.
#pragma once

#include <cstdint>
#include <random>
#include <string>
#include <vector>

#include "axxb/lie/core.h"
#include "axxb/lie/se3.h"

namespace axxb::sim {

/// One term a sin(2 pi f t + phi) of a body-velocity profile; amplitude is a 6-vector in the
/// (omega, v) order (rad/s, m/s), so one term may drive several components along a direction.
struct Sinusoid {
  Vector6d amplitude = Vector6d::Zero();
  double frequency_hz = 0;
  double phase_rad = 0;
};

/// What kind of motion random_profile draws.
enum class MotionKind {
  kGeneral,          ///< each of the 6 components is its own sum of sinusoids (all rotation axes)
  kSingleAxis,       ///< omega(t) = axis s(t): every relative rotation is about one body axis
  kPureTranslation,  ///< omega = 0: the rotation never changes
  kPeriodic,         ///< as kGeneral, with harmonics k / period and zero phase: P(t + T) = P(t)
};

/// A stable lower-case name ("general", "single_axis", "pure_translation", "periodic").
const char* to_string(MotionKind kind);
/// Inverse of to_string. Throws InvalidArgument on an unknown name.
MotionKind motion_kind_from_string(const std::string& name);

/// Options for random_profile. Frequencies are drawn uniformly in [min_frequency_hz,
/// max_frequency_hz], phases uniformly in [0, 2 pi), amplitudes uniformly in the given ranges.
/// Amplitudes are those of the displacement each sinusoid causes (rad, m): a term of amplitude A
/// and frequency f has velocity amplitude 2 pi f A. The defaults are the setup of docs/math.md 7 (3
/// sinusoids per component, 0.05-0.65 Hz, 0.2-0.6 rad and 0.05-0.25 m).
struct ProfileOptions {
  MotionKind kind = MotionKind::kGeneral;
  int sinusoids_per_component = 3;
  double min_frequency_hz = 0.05;
  double max_frequency_hz = 0.65;
  double min_angular_amplitude = 0.2;  ///< rad, per sinusoid
  double max_angular_amplitude = 0.6;  ///< rad, per sinusoid
  double min_linear_amplitude = 0.05;  ///< m, per sinusoid
  double max_linear_amplitude = 0.25;  ///< m, per sinusoid
  /// kSingleAxis: the body rotation axis (normalized; must be non-zero).
  Eigen::Vector3d axis = Eigen::Vector3d::UnitZ();
  /// kPeriodic: the period T (s). The harmonics k / T that fall in the frequency range are used,
  /// each with zero phase; then xi(T - t) = -xi(t), so the motion retraces itself and returns to
  /// P(t0) exactly after T (and P(t0 + T/2 + s) = P(t0 + T/2 - s)).
  double period_s = 10.0;
};

/// A body-velocity profile xi(t) = offset + sum_j a_j sin(2 pi f_j (t - t_ref) + phi_j).
/// Precondition for every member: finite values (checked by validate()).
struct VelocityProfile {
  Vector6d offset = Vector6d::Zero();  ///< constant part (rad/s, m/s)
  std::vector<Sinusoid> terms;
  double reference_time = 0;  ///< t_ref: the phases refer to this time (s)

  /// xi(t) (rad/s, m/s).
  Vector6d operator()(double t) const;
  /// Throws InvalidArgument when a value is not finite or a frequency is negative.
  void validate() const;

  /// A constant body velocity: then P(t) = P0 exp((t - t0) xi) in closed form.
  static VelocityProfile constant(const Vector6d& xi);
};

/// Draws a profile (MotionKind semantics above) using rng. reference_time is set to t_ref.
/// Throws InvalidArgument on a bad range (min > max, negative amplitude, frequency <= 0,
/// sinusoids_per_component < 1, zero axis, or kPeriodic with no harmonic k / period_s in range).
VelocityProfile random_profile(const ProfileOptions& options, std::mt19937_64& rng,
                               double t_ref = 0);

/// CVODE settings (Adams-Moulton, Newton iteration with a dense 6x6 linear solver).
struct IntegratorOptions {
  double relative_tolerance = 1e-12;
  double absolute_tolerance = 1e-14;  ///< on z (rad, m)
  /// Re-anchor when the rotation part of z exceeds this (rad). Must be in (0, pi).
  double reanchor_angle = 0.5;
  /// Give up (kSolverFailure) after this many CVODE steps in one call.
  long max_steps = 10'000'000;
};

/// Statistics of one integration.
struct IntegrationStats {
  long steps = 0;  ///< CVODE internal steps (both directions)
  long rhs_evaluations = 0;
  int reanchors = 0;
};

/// The trajectory dP/dt = P hat6(xi(t)) through P(t0) = P0, evaluated by integration.
class Trajectory {
 public:
  /// Throws InvalidArgument when the profile or options are invalid or t0 is not finite.
  Trajectory(VelocityProfile profile, const lie::Se3d& P0, double t0,
             const IntegratorOptions& options = {});

  /// P(t_i) for every t_i (any order, any side of t0; duplicates allowed). One CVODE pass forward
  /// from t0 over the t_i >= t0 and one backward over the t_i < t0; the poses at the requested
  /// times come from CVODE's dense output (CVodeGetDky), whose error is of the order of the
  /// tolerances. Throws InvalidArgument on a non-finite time. Returns kSolverFailure when CVODE
  /// fails (the message holds CVODE's flag and time) or needs more than max_steps steps.
  [[nodiscard]] Result<std::vector<lie::Se3d>> evaluate(const std::vector<double>& times,
                                                        IntegrationStats* stats = nullptr) const;

  /// P(t) for one time (a full integration from t0: use the vector form for many times).
  [[nodiscard]] Result<lie::Se3d> evaluate(double t) const;

  const VelocityProfile& profile() const { return profile_; }
  const lie::Se3d& initial_pose() const { return P0_; }
  double initial_time() const { return t0_; }
  const IntegratorOptions& options() const { return options_; }

 private:
  VelocityProfile profile_;
  lie::Se3d P0_;
  double t0_;
  IntegratorOptions options_;
};

}  // namespace axxb::sim
