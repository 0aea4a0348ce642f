// axxb/solvers/verdict_options.h: the limits solve() and solve_poses() hold their answer to
// (axxb/solvers/verdict.h; docs/trust.md, "The checks of axxb solve", explains each one).
#pragma once

namespace axxb::solvers {

struct SolveVerdictOptions {
  /// excitation: the RMS rotation angle of the hand motions must exceed this many times the
  /// per-component rotation noise of a motion the residuals show. A motionless log still has
  /// motions: noise, whose RMS angle is ~sqrt(3) x its per-component sigma, so 10 leaves a wide
  /// margin on both sides (a static log scores ~1-2, a real calibration motion hundreds).
  double min_excitation_to_noise = 10.0;
  /// rotation_axes: the RMS rotation about the hand motions' second principal axis must exceed
  /// this many times the same noise. Rotation about one axis only leaves a spread off it that
  /// is pure noise (ratio ~1); X's rotation about that axis and its translation along it are
  /// then set by the noise.
  double min_second_axis_to_noise = 5.0;
  /// identifiability_rotation: largest 1-sigma (deg) of X's rotation in any direction
  /// (calibrate's limit: beyond a degree the answer is not worth using).
  double max_sigma_rotation_deg = 1.0;
  /// identifiability_translation: largest 1-sigma of X's translation in any direction, as a
  /// fraction of the lever arm L = max(|t_X|, RMS hand translation); calibrate's limit.
  double max_sigma_translation_fraction = 0.1;
  /// fit_rotation / fit_translation: residual RMS against the RMS motion (eye rotation angle;
  /// hand translation). Above this fraction the model A X = X B explains little of the motion
  /// (mixed-up conventions, units, or logs of different motions).
  double max_residual_to_motion = 0.2;
  /// units: the eye's screw slides over the hand's must lie within [1 / max_unit_ratio,
  /// max_unit_ratio]; they are equal under A X = X B whatever X is, so mm against m gives 1000.
  double max_unit_ratio = 2.0;
  /// solve_poses: run the convention check (axxb/solvers/pose_translation_check.h). Off only
  /// when the caller checked the conventions itself (`axxb solve --conventions off`).
  bool check_conventions = true;
};

}  // namespace axxb::solvers
