// Screw invariants (docs/math.md 7).
#include "axxb/invariants/screw_invariants.h"

#include <cmath>

namespace axxb::invariants {

ScrewInvariants screw_invariants(const lie::Se3d& H, double near_pi_tolerance,
                                 double pure_translation_angle) {
  if (!(near_pi_tolerance >= 0) || !std::isfinite(near_pi_tolerance) ||
      !(pure_translation_angle >= 0) || !std::isfinite(pure_translation_angle)) {
    throw InvalidArgument("screw_invariants: tolerances must be finite and >= 0");
  }
  ScrewInvariants out;
  const Eigen::Vector3d& t = H.translation();
  out.translation_norm = t.norm();
  // The angle from atan2 of the skew part and the trace: no acos, so no loss at 0 and pi.
  out.theta = H.so3().angle();
  // w from the quaternion log: its direction n = q / |q| is accurate even for tiny angles,
  // where vee(R - R^T) / (2 sin theta) would lose digits.
  const Eigen::Vector3d w = H.so3().log();
  out.theta_slide = w.dot(t);
  const double wn = w.norm();
  if (wn == 0 || out.theta <= pure_translation_angle) {
    out.kind = SlideKind::kPureTranslation;
    out.slide = out.translation_norm;
    return out;
  }
  // n . t with n = w / |w| (|w| and theta agree to rounding; |w| keeps n a unit vector).
  const double d = w.dot(t) / wn;
  if (kPi - out.theta <= near_pi_tolerance) {
    out.kind = SlideKind::kMagnitudeOnly;
    out.slide = std::abs(d);
  } else {
    out.kind = SlideKind::kSigned;
    out.slide = d;
  }
  return out;
}

}  // namespace axxb::invariants
