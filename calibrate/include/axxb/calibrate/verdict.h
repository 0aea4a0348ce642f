// axxb/calibrate/verdict.h: the limits of the checks calibrate() holds its answer to
// (axxb/lie/verdict.h; docs/trust.md explains each check, its limit and why).
//
// Checks of a calibration, in the order they are listed in Calibration::verdict:
//  * excitation: the hand's rotation range over the fitted samples (a motionless or nearly
//    motionless log determines nothing);
//  * identifiability_rotation / identifiability_translation: the largest standard deviation of
//    X's rotation and translation over all directions (eigenvalues of the covariance blocks),
//    which names the direction the motion did not excite;
//  * time_offset_significance: the ZNCC peak of the alignment against the largest peak chance
//    correlation reaches over the searched offsets, given the overlap's independent samples;
//  * time_offset_consistency: the refined offset against the alignment's;
//  * inlier_fraction, fit_rotation, fit_translation: the share of samples the model explains
//    and the residuals against the motion itself;
//  * units: the screw slides of paired hand and eye motions (equal under A X = X B, whatever X
//    is) in one length unit;
//  * plausibility (warning): |t_X| against the hand's lever arm; names the dual solution of two
//    logs both stored inverted;
//  * halves (warning): the two halves of the recording against each other, under the reported
//    covariances (only when split_halves ran).
#pragma once

namespace axxb::calibrate {

struct VerdictOptions {
  /// Smallest rotation range (deg) of the hand over the fitted samples (the 90th percentile of
  /// the angle of each hand orientation to their chordal mean, doubled). Below a few degrees the
  /// rotation of X is set by the noise, not by the motion; hand-eye guides ask for tens of
  /// degrees about two or more axes.
  double min_rotation_range_deg = 5.0;
  /// The rotation range must also exceed this many times the hand log's own per-component
  /// rotation noise: a range made of noise alone is no motion.
  double min_range_to_noise = 20.0;
  /// Largest 1-sigma (deg) of X's rotation in any direction.
  double max_sigma_rotation_deg = 1.0;
  /// Largest 1-sigma of X's translation in any direction, as a fraction of the hand's lever arm
  /// L = max(|t_X|, RMS distance of the hand positions from their mean). X's translation along
  /// a rotation axis the hand never left is not determined at all (sigma >> L).
  double max_sigma_translation_fraction = 0.1;
  /// The ZNCC peak must exceed the level chance reaches by this many standard deviations:
  /// Fisher's z = atanh(peak) sqrt(N_eff - 3) >= sqrt(2 ln M) + margin, N_eff the independent
  /// samples of the overlap and M the independent offsets searched (sqrt(2 ln M) is about the
  /// largest of M standard normals; docs/trust.md).
  double min_peak_significance_margin = 3.0;
  /// The refined offset may differ from the alignment's by at most this many combined sigmas,
  /// and at least by half the signal's correlation time before it counts as a disagreement.
  double max_offset_disagreement_sigmas = 4.0;
  /// At least this fraction of the correspondences must pass the inlier gate.
  double min_inlier_fraction = 0.5;
  /// Residual RMS of the inliers against the RMS motion of the eye (rotation: angle of the eye
  /// orientations to their mean; translation: distance of the eye positions to their mean):
  /// above this fraction the model explains little of the motion.
  double max_residual_to_motion = 0.2;
  /// The eye's screw slides over the hand's must lie within [1 / max_unit_ratio,
  /// max_unit_ratio] (mm against m gives 1000).
  double max_unit_ratio = 2.0;
  /// Plausibility warning when |t_X| exceeds this many times the hand's RMS position spread.
  double max_translation_to_lever = 10.0;
  /// halves (warning): the Mahalanobis distance d2 of the two halves' X's under their summed
  /// covariances (Calibration::halves) above the 99 % point of a 6-dof chi-square (16.81) says
  /// the reported sigmas are too small for this recording. A warning, not a refusal: one split
  /// is one draw of the statistic, and X itself may still be right within the halves' spread,
  /// which the message gives.
  double max_halves_d2 = 16.81;
};

}  // namespace axxb::calibrate
