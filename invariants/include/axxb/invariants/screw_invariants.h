// axxb/invariants/screw_invariants.h: Euclidean-group (conjugacy) invariants of a rigid motion.
//
// For A = X B X^-1 (hand-eye: A X = X B) the screw angle and the slide along the screw axis are
// equal for A and B (docs/math.md 7; Ackerman et al., "Euclidean group invariants"; Ma and
// Chirikjian's review, Section 3.8):
//   theta = angle(R)  in [0, pi], atan2 form;  d = n . t = (w . v) / theta = (w . t) / theta,
// with w = theta n = log^v(R) and v = J_l^-1(w) t (n^T J_l^-1 = n^T, so w . v = w . t).
#pragma once

#include "axxb/lie/se3.h"

namespace axxb::invariants {

/// Which definition the slide takes for this motion (docs/math.md 7).
enum class SlideKind {
  kSigned,           ///< theta in (0, pi): d = n . t, signed and invariant
  kMagnitudeOnly,    ///< theta within the near-pi tolerance of pi: n and -n are both axes, so
                     ///< only |d| is defined; slide holds |n . t|
  kPureTranslation,  ///< theta <= the pure-translation angle: no usable axis; slide holds |t|,
                     ///< the invariant of a translation
};

/// The screw invariants of one motion.
struct ScrewInvariants {
  double theta = 0;             ///< rotation angle (rad), in [0, pi]
  double slide = 0;             ///< d = n . t (m); |d| or |t| as kind says
  double theta_slide = 0;       ///< w . v = w . t = theta d (rad m): invariant and smooth at 0
  double translation_norm = 0;  ///< |t| (m); invariant only when theta == 0
  SlideKind kind = SlideKind::kSigned;
};

/// Default near-pi tolerance (rad). The sign of n comes from the quaternion's w = cos(theta/2)
/// ~ (pi - theta)/2 being positive; Shepperd's construction has an absolute rounding error of a
/// few 1e-16 in w, so the sign is reliable once pi - theta >> 1e-15. 1e-9 leaves a wide margin.
inline constexpr double kNearPiTolerance = 1e-9;

/// Default pure-translation angle (rad). A conjugated translation X^-1 A X has a rotation of
/// rounding size (~1e-16), not exactly 0, so "theta == 0" is tested with a threshold. The axis of a
/// rotation matrix with angle theta carries an absolute rounding error ~1e-16 / theta, so at
/// 1e-10 d = n . t is still known to ~1e-6 |t|; below it d is noise and |t| is used.
inline constexpr double kPureTranslationAngle = 1e-10;

/// The invariants of H = [R t; 0 1]:
///  * theta = atan2(|vee(R - R^T)|/2, (tr R - 1)/2) (docs/math.md 1), exact to rounding at 0 and
///  pi;
///  * w = log^v(R) through the quaternion (2 atan2(s, w) q / s), n = w / theta;
///  * theta_slide = w . t;
///  * slide = n . t for theta in (pure_translation_angle, pi - near_pi_tolerance), |n . t| when
///    pi - theta <= near_pi_tolerance, |t| when theta <= pure_translation_angle.
/// Conjugation invariance (checked in tests/invariants): theta and theta_slide to ~1e-15
/// (relative to |t|), slide to ~1e-16 |t| / theta (docs/math.md 7: 1.3e-15, 7e-15, 1.8e-9 at 1e-7).
/// Throws InvalidArgument if a tolerance is negative or not finite.
ScrewInvariants screw_invariants(const lie::Se3d& H, double near_pi_tolerance = kNearPiTolerance,
                                 double pure_translation_angle = kPureTranslationAngle);

}  // namespace axxb::invariants
