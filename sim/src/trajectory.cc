// Trajectories dP/dt = P hat6(xi(t)) integrated with SUNDIALS CVODE (v6.4 API) in local
// exponential coordinates around a moving anchor. See axxb/sim/trajectory.h.
#include "axxb/sim/trajectory.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <memory>
#include <optional>
#include <sstream>
#include <type_traits>

#include "random.h"
#include "sundials_raii.h"

namespace axxb::sim {

const char* to_string(MotionKind kind) {
  switch (kind) {
    case MotionKind::kGeneral:
      return "general";
    case MotionKind::kSingleAxis:
      return "single_axis";
    case MotionKind::kPureTranslation:
      return "pure_translation";
    case MotionKind::kPeriodic:
      return "periodic";
  }
  return "unknown";
}

MotionKind motion_kind_from_string(const std::string& name) {
  for (MotionKind k : {MotionKind::kGeneral, MotionKind::kSingleAxis, MotionKind::kPureTranslation,
                       MotionKind::kPeriodic}) {
    if (name == to_string(k)) return k;
  }
  throw InvalidArgument("unknown motion kind '" + name +
                        "' (expected general, single_axis, pure_translation or periodic)");
}

Vector6d VelocityProfile::operator()(double t) const {
  Vector6d xi = offset;
  const double dt = t - reference_time;
  for (const Sinusoid& s : terms) {
    xi += std::sin(2 * kPi * s.frequency_hz * dt + s.phase_rad) * s.amplitude;
  }
  return xi;
}

void VelocityProfile::validate() const {
  if (!offset.allFinite() || !std::isfinite(reference_time)) {
    throw InvalidArgument("velocity profile has a non-finite offset or reference time");
  }
  for (const Sinusoid& s : terms) {
    if (!s.amplitude.allFinite() || !std::isfinite(s.frequency_hz) || !std::isfinite(s.phase_rad)) {
      throw InvalidArgument("velocity profile has a non-finite sinusoid");
    }
    if (s.frequency_hz < 0) {
      std::ostringstream msg;
      msg << "velocity profile has a negative frequency " << s.frequency_hz << " Hz";
      throw InvalidArgument(msg.str());
    }
  }
}

VelocityProfile VelocityProfile::constant(const Vector6d& xi) {
  VelocityProfile p;
  p.offset = xi;
  p.validate();
  return p;
}

namespace {

using detail::uniform;
using detail::uniform01;

void require_range(double lo, double hi, const char* what) {
  if (!std::isfinite(lo) || !std::isfinite(hi) || lo > hi) {
    std::ostringstream msg;
    msg << "bad " << what << " range [" << lo << ", " << hi << "]";
    throw InvalidArgument(msg.str());
  }
}

}  // namespace

VelocityProfile random_profile(const ProfileOptions& o, std::mt19937_64& rng, double t_ref) {
  require_range(o.min_frequency_hz, o.max_frequency_hz, "frequency");
  require_range(o.min_angular_amplitude, o.max_angular_amplitude, "angular amplitude");
  require_range(o.min_linear_amplitude, o.max_linear_amplitude, "linear amplitude");
  if (!(o.min_frequency_hz > 0)) throw InvalidArgument("min_frequency_hz must be > 0");
  if (o.min_angular_amplitude < 0 || o.min_linear_amplitude < 0) {
    throw InvalidArgument("amplitudes must be >= 0");
  }
  if (o.sinusoids_per_component < 1) throw InvalidArgument("sinusoids_per_component must be >= 1");
  if (!std::isfinite(t_ref)) throw InvalidArgument("profile reference time is not finite");

  VelocityProfile p;
  p.reference_time = t_ref;
  std::vector<double> harmonics;
  if (o.kind == MotionKind::kPeriodic) {
    if (!(o.period_s > 0) || !std::isfinite(o.period_s)) {
      throw InvalidArgument("period_s must be finite and > 0");
    }
    const int kmin = static_cast<int>(std::ceil(o.min_frequency_hz * o.period_s - 1e-12));
    const int kmax = static_cast<int>(std::floor(o.max_frequency_hz * o.period_s + 1e-12));
    for (int k = std::max(kmin, 1); k <= kmax; ++k) harmonics.push_back(k / o.period_s);
    if (harmonics.empty()) {
      std::ostringstream msg;
      msg << "no harmonic k / " << o.period_s << " s lies in [" << o.min_frequency_hz << ", "
          << o.max_frequency_hz << "] Hz";
      throw InvalidArgument(msg.str());
    }
  }
  Eigen::Vector3d axis = o.axis;
  if (o.kind == MotionKind::kSingleAxis) {
    if (!axis.allFinite() || !(axis.norm() > 0)) {
      throw InvalidArgument("single-axis motion needs a finite non-zero axis");
    }
    axis.normalize();
  }

  auto add_terms = [&](const Vector6d& direction, double amp_lo, double amp_hi) {
    for (int j = 0; j < o.sinusoids_per_component; ++j) {
      Sinusoid s;
      const double amp = uniform(rng, amp_lo, amp_hi);
      if (o.kind == MotionKind::kPeriodic) {
        // Zero phase and harmonics of 1/T make xi odd about t_ref + T/2 and T-periodic, so
        // the motion retraces itself (see ProfileOptions::period_s).
        s.frequency_hz = harmonics[static_cast<std::size_t>(uniform01(rng) * harmonics.size())];
        s.phase_rad = 0;
      } else {
        s.frequency_hz = uniform(rng, o.min_frequency_hz, o.max_frequency_hz);
        s.phase_rad = uniform(rng, 0, 2 * kPi);
      }
      s.amplitude = (2 * kPi * s.frequency_hz * amp) * direction;  // velocity amplitude
      p.terms.push_back(s);
    }
  };
  for (int k = 0; k < 6; ++k) {
    const bool rotation = k < 3;
    if (rotation && o.kind == MotionKind::kPureTranslation) continue;
    if (rotation && o.kind == MotionKind::kSingleAxis && k > 0) continue;
    Vector6d dir = Vector6d::Zero();
    if (rotation && o.kind == MotionKind::kSingleAxis) {
      dir.head<3>() = axis;
    } else {
      dir(k) = 1;
    }
    if (rotation) {
      add_terms(dir, o.min_angular_amplitude, o.max_angular_amplitude);
    } else {
      add_terms(dir, o.min_linear_amplitude, o.max_linear_amplitude);
    }
  }
  return p;
}

namespace {

using sundials::CvodePtr;
using sundials::LinSolPtr;
using sundials::MatrixPtr;
using sundials::NVectorPtr;
using sundials::SunContext;

struct RhsData {
  const VelocityProfile* profile = nullptr;
  std::string handler_message;  // the last message CVODE's error handler reported
};

// dz/dt = J_r(z)^-1 xi(t). Never lets an exception unwind through C code (STYLE.md).
extern "C" int trajectory_rhs(sunrealtype t, N_Vector y, N_Vector ydot, void* user) {
  try {
    const RhsData* data = static_cast<const RhsData*>(user);
    const Vector6d z = Eigen::Map<const Vector6d>(N_VGetArrayPointer(y));
    const Vector6d dz = lie::se3_right_jacobian_inverse<double>(z) * (*data->profile)(t);
    if (!dz.allFinite()) return -1;
    Eigen::Map<Vector6d>(N_VGetArrayPointer(ydot)) = dz;
    return 0;
  } catch (...) {
    return -1;
  }
}

// Keeps CVODE's messages out of stderr; they go into the Error returned to the caller.
extern "C" void trajectory_error_handler(int, const char* module, const char* function, char* msg,
                                         void* user) {
  try {
    RhsData* data = static_cast<RhsData*>(user);
    data->handler_message = std::string(module) + "/" + function + ": " + msg;
  } catch (...) {
  }
}

std::string flag_name(long flag) {
  // CVodeGetReturnFlagName returns a malloc'ed string.
  char* name = CVodeGetReturnFlagName(flag);
  std::string s = name ? name : "unknown";
  std::free(name);
  return s;
}

Error cvode_error(const char* call, long flag, double t, const RhsData& data) {
  std::ostringstream msg;
  msg << "CVODE " << call << " failed with " << flag_name(flag) << " (" << flag << ") at t = " << t
      << " s";
  if (!data.handler_message.empty()) msg << ": " << data.handler_message;
  return Error{ErrorCode::kSolverFailure, msg.str()};
}

lie::Se3d compose(const lie::Se3d& anchor, const Vector6d& z) { return anchor * lie::Se3d::exp(z); }

// One CVODE pass from (t0, P0) through times[order[0]], times[order[1]], ... (monotone in the
// direction of integration), writing P(times[i]) into out[i].
std::optional<Error> integrate_pass(const VelocityProfile& profile, const lie::Se3d& P0, double t0,
                                    const IntegratorOptions& o, const std::vector<double>& times,
                                    const std::vector<std::size_t>& order,
                                    std::vector<lie::Se3d>& out, IntegrationStats& stats) {
  if (order.empty()) return std::nullopt;
  const double t_last = times[order.back()];
  const double dir = t_last >= t0 ? 1.0 : -1.0;
  std::size_t next = 0;
  while (next < order.size() && times[order[next]] == t0) out[order[next++]] = P0;
  if (next == order.size()) return std::nullopt;

  SunContext sun;
  if (!sun.ctx) return Error{ErrorCode::kSolverFailure, "SUNContext_Create failed"};
  RhsData data;
  data.profile = &profile;
  NVectorPtr y(N_VNew_Serial(6, sun.ctx)), dky(N_VNew_Serial(6, sun.ctx));
  if (!y || !dky) return Error{ErrorCode::kSolverFailure, "N_VNew_Serial failed"};
  N_VConst(0.0, y.get());
  CvodePtr mem(CVodeCreate(CV_ADAMS, sun.ctx));
  if (!mem) return Error{ErrorCode::kSolverFailure, "CVodeCreate failed"};
  void* cv = mem.get();
  int flag = CVodeSetErrHandlerFn(cv, trajectory_error_handler, &data);
  if (flag == CV_SUCCESS) flag = CVodeInit(cv, trajectory_rhs, t0, y.get());
  if (flag != CV_SUCCESS) return cvode_error("CVodeInit", flag, t0, data);
  flag = CVodeSStolerances(cv, o.relative_tolerance, o.absolute_tolerance);
  if (flag == CV_SUCCESS) flag = CVodeSetUserData(cv, &data);
  // Adams with Newton iteration on a dense 6x6 system (difference-quotient Jacobian): robust
  // at the tight tolerances used here, and the system is tiny.
  MatrixPtr A(SUNDenseMatrix(6, 6, sun.ctx));
  LinSolPtr ls(A ? SUNLinSol_Dense(y.get(), A.get(), sun.ctx) : nullptr);
  if (!A || !ls) return Error{ErrorCode::kSolverFailure, "dense linear solver creation failed"};
  if (flag == CV_SUCCESS) flag = CVodeSetLinearSolver(cv, ls.get(), A.get());
  if (flag == CV_SUCCESS) flag = CVodeSetMaxOrd(cv, 12);
  if (flag == CV_SUCCESS) flag = CVodeSetStopTime(cv, t_last);
  if (flag != CV_SUCCESS) return cvode_error("setup", flag, t0, data);

  lie::Se3d anchor = P0;
  long steps = 0;
  while (next < order.size()) {
    sunrealtype tret = t0;
    flag = CVode(cv, t_last, y.get(), &tret, CV_ONE_STEP);
    if (flag < 0) return cvode_error("CVode", flag, tret, data);
    if (++steps > o.max_steps) {
      std::ostringstream msg;
      msg << "CVODE needed more than " << o.max_steps << " steps (reached t = " << tret << " s)";
      return Error{ErrorCode::kSolverFailure, msg.str()};
    }
    // Every requested time inside the step just taken comes from CVODE's interpolant, which is
    // valid on [t_n - h_n, t_n]; this must happen before a re-anchor resets the history.
    while (next < order.size() && dir * (times[order[next]] - tret) <= 0) {
      const double ti = times[order[next]];
      flag = CVodeGetDky(cv, ti, 0, dky.get());
      if (flag != CV_SUCCESS) return cvode_error("CVodeGetDky", flag, ti, data);
      out[order[next++]] =
          compose(anchor, Eigen::Map<const Vector6d>(N_VGetArrayPointer(dky.get())));
    }
    if (next == order.size()) break;
    const Vector6d z = Eigen::Map<const Vector6d>(N_VGetArrayPointer(y.get()));
    if (z.head<3>().norm() > o.reanchor_angle) {
      const lie::Se3d moved = compose(anchor, z);
      // Re-project so that thousands of products do not let R drift off SO(3).
      anchor = lie::Se3d(lie::So3d::project(moved.rotation()), moved.translation());
      N_VConst(0.0, y.get());
      long n = 0, nf = 0;
      CVodeGetNumSteps(cv, &n);
      CVodeGetNumRhsEvals(cv, &nf);
      stats.steps += n;
      stats.rhs_evaluations += nf;
      ++stats.reanchors;
      flag = CVodeReInit(cv, tret, y.get());
      if (flag == CV_SUCCESS) flag = CVodeSetStopTime(cv, t_last);
      if (flag != CV_SUCCESS) return cvode_error("CVodeReInit", flag, tret, data);
    }
  }
  long n = 0, nf = 0;
  CVodeGetNumSteps(cv, &n);
  CVodeGetNumRhsEvals(cv, &nf);
  stats.steps += n;
  stats.rhs_evaluations += nf;
  return std::nullopt;
}

}  // namespace

Trajectory::Trajectory(VelocityProfile profile, const lie::Se3d& P0, double t0,
                       const IntegratorOptions& options)
    : profile_(std::move(profile)), P0_(P0), t0_(t0), options_(options) {
  profile_.validate();
  if (!std::isfinite(t0)) throw InvalidArgument("trajectory start time is not finite");
  if (!P0.matrix().allFinite()) throw InvalidArgument("initial pose is not finite");
  const IntegratorOptions& o = options_;
  if (!(o.relative_tolerance > 0) || !(o.absolute_tolerance > 0) ||
      !std::isfinite(o.relative_tolerance) || !std::isfinite(o.absolute_tolerance)) {
    throw InvalidArgument("integrator tolerances must be finite and > 0");
  }
  if (!(o.reanchor_angle > 0 && o.reanchor_angle < kPi)) {
    throw InvalidArgument("reanchor_angle must be in (0, pi)");
  }
  if (o.max_steps < 1) throw InvalidArgument("max_steps must be >= 1");
}

Result<std::vector<lie::Se3d>> Trajectory::evaluate(const std::vector<double>& times,
                                                    IntegrationStats* stats) const {
  for (double t : times) {
    if (!std::isfinite(t)) throw InvalidArgument("trajectory evaluation time is not finite");
  }
  std::vector<std::size_t> forward, backward;
  for (std::size_t i = 0; i < times.size(); ++i)
    (times[i] >= t0_ ? forward : backward).push_back(i);
  std::stable_sort(forward.begin(), forward.end(),
                   [&](std::size_t a, std::size_t b) { return times[a] < times[b]; });
  std::stable_sort(backward.begin(), backward.end(),
                   [&](std::size_t a, std::size_t b) { return times[a] > times[b]; });
  std::vector<lie::Se3d> out(times.size());
  IntegrationStats local;
  for (const auto* order : {&forward, &backward}) {
    if (auto err = integrate_pass(profile_, P0_, t0_, options_, times, *order, out, local)) {
      return *err;
    }
  }
  if (stats) *stats = local;
  return out;
}

Result<lie::Se3d> Trajectory::evaluate(double t) const {
  Result<std::vector<lie::Se3d>> r = evaluate(std::vector<double>{t});
  if (!r) return r.error();
  return r.value()[0];
}

}  // namespace axxb::sim
