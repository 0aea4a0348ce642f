// The checks of a calibration (pipeline.h, axxb/calibrate/verdict.h; docs/trust.md): what in
// the answer's evidence would make it a wrong answer, measured on the fitted samples.
#include "axxb/solvers/verdict.h"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>

#include "axxb/invariants/alignment_evidence.h"
#include "pipeline.h"

namespace axxb::calibrate::detail {

namespace {

using lie::So3d;

// Window (s) of the paired motions of the axis and unit checks: the convention check's (long
// windows give large motions and slides against the same noise).
constexpr double kPairWindow = 2.0;
// Smallest RMS rotation (deg) about the second axis of the hand's motions: with less, X's
// rotation about the remaining axes and its translation along the main axis are set by noise.
constexpr double kMinSecondAxisDeg = 2.0;
// ... and at least this many times the per-component noise of a relative rotation.
constexpr double kMinSecondAxisToNoise = 10.0;
// Percentile of the angles of the hand orientations to their mean that defines the rotation
// range (a high percentile, not the maximum, so one outlier pose does not make a range).
constexpr double kRangePercentile = 0.9;
// Paired poses (one pose per robot stop, both logs stamped alike, e.g. by the stop's index) tell
// themselves from continuous streams on one clock by either of: a sample period of at least
// kPairedMinPeriod (s; pose sensors stream at 10 Hz or more, a calibration routine stops every
// second or slower: data/usda_ds1 is stamped 0, 1, 2, ...), or a median hand rotation above
// kPairedStepDeg between consecutive poses (a stream at 10 Hz or more turns well under a degree
// per sample; stops are tens of degrees apart). calibrate interpolates between samples, which
// such logs do not support.
constexpr double kPairedMinPeriod = 0.5;
constexpr double kPairedStepDeg = 5.0;
// Stamps within this (s, relative to max(1, |t|)) of each other are the same stamp: a log
// written twice from one list of stamps, not two clocks.
constexpr double kSameStampTolerance = 1e-9;

std::string fmt(double v, int digits = 3) {
  std::ostringstream s;
  s.precision(digits);
  s << v;
  return s.str();
}

std::string vec(const Eigen::Vector3d& v) {
  return "(" + fmt(v(0), 2) + ", " + fmt(v(1), 2) + ", " + fmt(v(2), 2) + ")";
}

double percentile(std::vector<double> v, double q) {
  if (v.empty()) return 0;
  const std::size_t k = std::min(v.size() - 1, static_cast<std::size_t>(q * (v.size() - 1)));
  std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(k), v.end());
  return v[k];
}

// Angles (rad) of the orientations to their chordal mean, and distances of the positions to
// their mean.
struct Spread {
  std::vector<double> angle, distance;
  double rms_angle() const { return rms(angle); }
  double rms_distance() const { return rms(distance); }
  static double rms(const std::vector<double>& x) {
    double s = 0;
    for (double a : x) s += a * a;
    return x.empty() ? 0 : std::sqrt(s / static_cast<double>(x.size()));
  }
};

Spread spread_of(const std::vector<Se3d>& H) {
  Eigen::Matrix3d S = Eigen::Matrix3d::Zero();
  Eigen::Vector3d m = Eigen::Vector3d::Zero();
  for (const Se3d& h : H) {
    S += h.rotation();
    m += h.translation();
  }
  Spread out;
  if (H.empty()) return out;
  const So3d R = So3d::project(S);
  m /= static_cast<double>(H.size());
  for (const Se3d& h : H) {
    out.angle.push_back((R.inverse() * h.so3()).angle());
    out.distance.push_back((h.translation() - m).norm());
  }
  return out;
}

// The inlier samples of the fit: eye poses and the hand poses at their hand times.
struct FittedSamples {
  std::vector<double> time;  // eye clock
  std::vector<Se3d> hand, eye;
};

FittedSamples fitted_samples(const PoseStream& hand, const PoseStream& eye,
                             const Calibration& cal) {
  FittedSamples f;
  invariants::StreamCursor cursor(hand);
  const SampleTrace& s = cal.samples;
  for (std::size_t i = 0; i < s.eye_index.size(); ++i) {
    if (!s.inlier[i]) continue;
    const double th = s.eye_time[i] + cal.time_offset;
    if (!invariants::contains(hand, th)) continue;
    f.time.push_back(s.eye_time[i]);
    f.hand.push_back(cursor.at(th));
    f.eye.push_back(eye.pose[s.eye_index[i]]);
  }
  return f;
}

// Paired motions (A_k, B_k) between fitted samples about kPairWindow apart (pairs across an eye
// gap, much longer than the window, are left out).
void paired_motions(const FittedSamples& f, std::vector<Se3d>* A, std::vector<Se3d>* B) {
  std::size_t j = 0;
  for (std::size_t i = 0; i < f.time.size(); ++i) {
    j = std::max(j, i + 1);
    while (j < f.time.size() && f.time[j] < f.time[i] + kPairWindow) ++j;
    if (j >= f.time.size()) break;
    if (f.time[j] - f.time[i] > 2 * kPairWindow) continue;
    A->push_back(f.hand[i].inverse() * f.hand[j]);
    B->push_back(f.eye[i].inverse() * f.eye[j]);
  }
}

// Both logs hold the same stamps, sparse in time or far apart in rotation: paired poses, for
// solve. value: the median stamp interval (s).
Check paired_poses(const PoseStream& hand, const PoseStream& eye) {
  Check c;
  c.name = "paired_poses";
  c.limit = kPairedMinPeriod;
  bool same = hand.size() == eye.size();
  for (std::size_t k = 0; same && k < hand.size(); ++k) {
    same =
        std::abs(hand.t[k] - eye.t[k]) <= kSameStampTolerance * std::max(1.0, std::abs(hand.t[k]));
  }
  if (!same) {
    c.message = "the two logs' stamps differ: continuous streams, not paired poses";
    return c;
  }
  std::vector<double> steps, periods;
  for (std::size_t k = 0; k + 1 < hand.size(); ++k) {
    steps.push_back((hand.pose[k].so3().inverse() * hand.pose[k + 1].so3()).angle() * kRadToDeg);
    periods.push_back(hand.t[k + 1] - hand.t[k]);
  }
  const double step = stats::median(std::move(steps));
  c.value = stats::median(std::move(periods));
  c.ok = c.value < kPairedMinPeriod && step <= kPairedStepDeg;
  c.message = "the two logs hold " + std::to_string(hand.size()) +
              " poses at the same stamps, a median " + fmt(c.value) + " s and " + fmt(step) +
              " deg of hand rotation apart (a continuous stream: under " + fmt(kPairedMinPeriod) +
              " s and " + fmt(kPairedStepDeg) + " deg)";
  c.advice =
      "these are paired poses (one per robot stop), not continuous streams, and calibrate "
      "interpolates between samples: solve them with `axxb solve --hand HAND --eye EYE` "
      "(Python: axxb.solve_poses)";
  return c;
}

Check excitation(const Spread& hand, const Calibration& cal, const VerdictOptions& v) {
  Check c;
  c.name = "excitation";
  c.value = 2 * percentile(hand.angle, kRangePercentile) * kRadToDeg;
  c.limit = std::max(v.min_rotation_range_deg,
                     v.min_range_to_noise * cal.diagnostics.hand_noise_rotation * kRadToDeg);
  c.ok = c.value >= c.limit;
  c.message = "the hand's rotation range over the fitted samples is " + fmt(c.value) +
              " deg (at least " + fmt(c.limit) + " deg needed)";
  c.advice = "record motion that rotates the hand by tens of degrees about two or more axes";
  return c;
}

Check rotation_axes(const std::vector<Se3d>& A, const Calibration& cal) {
  Eigen::Matrix3d M = Eigen::Matrix3d::Zero();
  for (const Se3d& a : A) {
    const Eigen::Vector3d w = a.so3().log();
    M += w * w.transpose();
  }
  if (!A.empty()) M /= static_cast<double>(A.size());
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(M);
  Check c;
  c.name = "rotation_axes";
  c.value = std::sqrt(std::max(es.eigenvalues()(1), 0.0)) * kRadToDeg;
  // A relative rotation between two noisy hand poses carries sqrt(2) times their noise.
  c.limit = std::max(kMinSecondAxisDeg, kMinSecondAxisToNoise * std::sqrt(2.0) *
                                            cal.diagnostics.hand_noise_rotation * kRadToDeg);
  c.ok = c.value >= c.limit;
  const Eigen::Vector3d main_axis = es.eigenvectors().col(2);
  c.message = "the hand's " + std::to_string(A.size()) + " motions over " + fmt(kPairWindow) +
              " s rotate by " + fmt(c.value) + " deg RMS about their second axis (at least " +
              fmt(c.limit) + " deg needed); their main axis is " + vec(main_axis) +
              " in the hand frame";
  c.advice = "rotate the hand about an axis other than " + vec(main_axis) +
             " (hand frame) as well: rotation about one axis leaves X's translation along it "
             "undetermined";
  return c;
}

// Largest standard deviation over directions of a 3x3 covariance block, and its direction.
std::pair<double, Eigen::Vector3d> largest_sigma(const Eigen::Matrix3d& S) {
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(0.5 * (S + S.transpose()));
  return {std::sqrt(std::max(es.eigenvalues()(2), 0.0)), es.eigenvectors().col(2)};
}

void identifiability(const Calibration& cal, double lever, const VerdictOptions& v, Verdict* out) {
  Check r, t;
  r.name = "identifiability_rotation";
  t.name = "identifiability_translation";
  r.limit = v.max_sigma_rotation_deg;
  t.limit = v.max_sigma_translation_fraction * lever;
  if (!cal.covariance) {
    r.ok = t.ok = false;
    r.value = t.value = std::numeric_limits<double>::infinity();
    r.message = t.message =
        "X has no covariance: the information matrix of the fit is singular (some direction "
        "of X is not determined by the motion)";
    r.advice = t.advice = "record motion that rotates the hand about two or more axes";
    out->add(r);
    out->add(t);
    return;
  }
  const Matrix6d& S = *cal.covariance;
  const auto [sr, dr] = largest_sigma(S.block<3, 3>(0, 0));
  const Eigen::Matrix3d R = cal.X.rotation();
  const auto [st, dt] = largest_sigma(R * S.block<3, 3>(3, 3) * R.transpose());
  r.value = sr * kRadToDeg;
  r.ok = r.value <= r.limit;
  r.message = "X's rotation has a 1-sigma of " + fmt(r.value) + " deg about " + vec(dr) +
              " (eye frame; at most " + fmt(r.limit) + " deg allowed)";
  r.advice = "record more rotation about axes other than the hand's main rotation axis";
  t.value = st;
  t.ok = t.value <= t.limit;
  t.message = "X's translation has a 1-sigma of " + fmt(t.value) + " along " + vec(dt) +
              " (hand frame; at most " + fmt(t.limit) + " = " +
              fmt(v.max_sigma_translation_fraction) + " x the lever arm " + fmt(lever) + ")";
  t.advice = "rotate the hand about an axis that is not parallel to " + vec(dt) +
             " (hand frame): X's translation along the rotation axis is not observed";
  out->add(r);
  out->add(t);
}

void time_offset(const PoseStream& hand, const PoseStream& eye, const Calibration& cal,
                 const CalibrateOptions& o, Verdict* out) {
  const invariants::TimeAlignment& a = cal.diagnostics.alignment;
  out->add(invariants::time_offset_significance(a, hand, eye, o.alignment,
                                                o.verdict.min_peak_significance_margin));
  const double T = invariants::correlation_time(a, o.alignment);
  Check c;
  c.name = "time_offset_consistency";
  const double d = std::abs(cal.time_offset - a.offset);
  const double sa = std::isfinite(a.offset_sigma) ? a.offset_sigma : 0.0;
  const double sf = std::isfinite(cal.time_offset_std) ? cal.time_offset_std : 0.0;
  c.value = d;
  c.limit = std::max(o.verdict.max_offset_disagreement_sigmas * std::hypot(sa, sf), 0.5 * T);
  c.ok = d <= c.limit;
  c.message = "the refined time offset " + fmt(cal.time_offset, 6) +
              " s differs from the "
              "alignment's " +
              fmt(a.offset, 6) + " s by " + fmt(d) + " s (at most " + fmt(c.limit) + " s allowed)";
  c.advice =
      "the two time estimates disagree: check the logs' clocks (drift: axxb align "
      "--drift) or bound the search with --max-offset";
  out->add(c);
}

void fit(const Spread& eye, const Calibration& cal, const VerdictOptions& v, Verdict* out) {
  Check in;
  in.name = "inlier_fraction";
  in.value = cal.inlier_fraction;
  in.limit = v.min_inlier_fraction;
  in.ok = in.value >= in.limit;
  in.message = std::to_string(cal.inliers) + " of " + std::to_string(cal.correspondences) +
               " eye samples fit the model (" + fmt(100 * in.value) + " %, at least " +
               fmt(100 * in.limit) + " % needed)";
  in.advice =
      "most samples contradict the model: check the time offset (--max-offset), the "
      "conventions (--invert-eye) and that both logs saw the same motion";
  out->add(in);

  Check r;
  r.name = "fit_rotation";
  const double motion_deg = eye.rms_angle() * kRadToDeg;
  r.value = cal.residuals.rotation_rms_deg / motion_deg;
  r.limit = v.max_residual_to_motion;
  r.ok = r.value <= r.limit;
  r.message = "the rotation residual RMS " + fmt(cal.residuals.rotation_rms_deg) + " deg is " +
              fmt(r.value) + " of the eye's RMS rotation " + fmt(motion_deg) + " deg (at most " +
              fmt(r.limit) + ")";
  r.advice =
      "the model Q = W P X does not explain the motion: check the conventions "
      "(--invert-eye / --invert-hand), the time offset and that both logs saw one rigid "
      "motion";
  out->add(r);

  Check t;
  t.name = "fit_translation";
  t.value = cal.residuals.translation_rms / eye.rms_distance();
  t.limit = v.max_residual_to_motion;
  t.ok = t.value <= t.limit;
  t.message = "the translation residual RMS " + fmt(cal.residuals.translation_rms) + " is " +
              fmt(t.value) + " of the eye's RMS displacement " + fmt(eye.rms_distance()) +
              " (at most " + fmt(t.limit) + ")";
  t.advice = "check the length units of the two logs (mm against m) and the conventions";
  out->add(t);
}

// The logs' length units from the screw slides (solvers::units_check). calibrate has no scale
// option: the user converts one log.
Check units(const std::vector<Se3d>& A, const std::vector<Se3d>& B, const VerdictOptions& v) {
  Check c = solvers::units_check(A, B, v.max_unit_ratio);
  c.advice += " Convert one log to the other's length unit";
  return c;
}

Check conventions(const ConventionRecord& r) {
  Check c;
  c.name = "conventions";
  c.ok = true;
  if (!r.check) {
    c.message = "not checked (conventions off)";
    return c;
  }
  const ConventionCheck& k = *r.check;
  c.value = k.checked.empty() ? 0 : k.checked[0].ratio;
  c.limit = ConventionOptions{}.consistent_ratio;
  c.message = k.summary;
  if (r.inverted_eye || r.inverted_hand) {
    c.message = std::string("the ") + (r.inverted_eye ? "eye" : "hand") +
                " log was inverted by conventions auto: " + k.summary;
  }
  return c;
}

Check plausibility(const Calibration& cal, double hand_spread, const VerdictOptions& v) {
  Check c;
  c.name = "plausibility";
  c.warning = true;
  c.value = cal.X.translation().norm();
  c.limit = v.max_translation_to_lever * hand_spread;
  c.ok = c.value <= c.limit;
  const Se3d alt = cal.W.inverse();
  c.message = "|t_X| = " + fmt(c.value) + " against the hand's RMS position spread " +
              fmt(hand_spread) + " (a warning above " + fmt(c.limit) + ")";
  c.advice =
      "a large X can be real (a long rig); if both logs are stored inverted, X is W^-1 "
      "of this fit, t = " +
      vec(alt.translation()) +
      ": then pass --invert-hand "
      "--invert-eye";
  return c;
}

// The two halves' X's against their summed covariances: a second recording, as near as one
// recording gets to one (CalibrateOptions::split_halves). s2: the factor covariance was already
// widened by (CalibrateOptions::halves_scale; 1 when not).
Check halves(const HalvesAgreement& h, const VerdictOptions& v, double s2) {
  Check c;
  c.name = "halves";
  c.warning = true;
  c.value = h.d2;
  c.limit = v.max_halves_d2;
  c.ok = !(h.d2 > c.limit);  // NaN (no covariances) is no evidence either way
  c.message = "the recording's two halves give X's " + fmt(h.rotation_deg) + " deg and " +
              fmt(h.translation) + " (length unit) apart, d2 = " + fmt(h.d2) +
              " under their summed covariances (a warning above " + fmt(c.limit) + ")";
  const std::string scale = fmt(std::sqrt(std::max(h.d2, 0.0) / 6.0), 2);
  c.advice = s2 > 1
                 ? "the recording holds an error slower than its halves (drift, or an error that "
                   "depends on the pose); the reported sigmas of X and W are already widened x" +
                       scale +
                       " to cover the halves' disagreement (diagnostics.covariance_estimator."
                       "halves_scale); record longer and more varied motion to confirm them"
                 : "the reported sigmas are likely too small for this recording (under them d2 "
                   "exceeds " +
                       fmt(c.limit) + " 1 % of the time; scale estimate x" + scale +
                       "): take the halves' difference as the error scale, or record longer and "
                       "more varied motion";
  return c;
}

}  // namespace

Verdict calibration_verdict(const PoseStream& hand, const PoseStream& eye, const Calibration& cal,
                            const CalibrateOptions& o) {
  const VerdictOptions& v = o.verdict;
  const FittedSamples f = fitted_samples(hand, eye, cal);
  const Spread hs = spread_of(f.hand), es = spread_of(f.eye);
  std::vector<Se3d> A, B;
  paired_motions(f, &A, &B);
  const double lever = std::max(cal.X.translation().norm(), hs.rms_distance());

  Verdict out;
  out.add(paired_poses(hand, eye));
  out.add(excitation(hs, cal, v));
  out.add(rotation_axes(A, cal));
  identifiability(cal, lever, v, &out);
  time_offset(hand, eye, cal, o, &out);
  fit(es, cal, v, &out);
  out.add(units(A, B, v));
  out.add(conventions(cal.conventions));
  out.add(plausibility(cal, hs.rms_distance(), v));
  if (cal.halves) {
    out.add(halves(*cal.halves, v, cal.diagnostics.covariance_estimator.halves_scale));
  }
  return out;
}

}  // namespace axxb::calibrate::detail
