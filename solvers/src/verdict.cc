// The checks of solve() and solve_poses() (axxb/solvers/verdict.h; docs/trust.md, "The checks of
// axxb solve"): what in the answer's evidence would make it a wrong answer.
#include "axxb/solvers/verdict.h"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>

#include "axxb/solvers/pose_translation_check.h"

namespace axxb::solvers {

using lie::Se3d;

namespace {

// A motion's screw slide d = t . n needs a defined axis n: motions rotating less than this
// (rad) are left out of the unit check.
constexpr double kMinSlideAngle = 0.05;
constexpr double kRadToDeg = 180.0 / kPi;
// The unit check is conclusive only when the slides of the two logs correlate at least this well
// (below, the slides are mostly noise and say nothing about units).
constexpr double kMinSlideCorrelation = 0.5;
// An axis within this cosine of a coordinate axis is named by it ("z"), as the advice reads.
constexpr double kNamedAxisCosine = 0.95;

std::string fmt(double v, int digits = 3) {
  std::ostringstream s;
  s.precision(digits);
  s << v;
  return s.str();
}

// "z" for an axis near a coordinate axis, else "(0.12, 0.7, 0.7)".
std::string axis_name(const Eigen::Vector3d& d) {
  const char* names[] = {"x", "y", "z"};
  for (int k = 0; k < 3; ++k) {
    if (std::abs(d(k)) >= kNamedAxisCosine) return names[k];
  }
  return "(" + fmt(d(0), 2) + ", " + fmt(d(1), 2) + ", " + fmt(d(2), 2) + ")";
}

double rms(const std::vector<double>& x) {
  double s = 0;
  for (double a : x) s += a * a;
  return x.empty() ? 0 : std::sqrt(s / static_cast<double>(x.size()));
}

// S = (1/n) sum alpha alpha^T of the hand's rotation vectors: eigenvalues descending, main axis.
struct RotationSpread {
  Eigen::Vector3d rms_along;  // sqrt of the eigenvalues, descending
  Eigen::Vector3d main_axis;
};

RotationSpread rotation_spread(const std::vector<Se3d>& A) {
  Eigen::Matrix3d S = Eigen::Matrix3d::Zero();
  for (const Se3d& a : A) {
    const Eigen::Vector3d w = a.so3().log();
    S += w * w.transpose();
  }
  if (!A.empty()) S /= static_cast<double>(A.size());
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(S);
  const Eigen::Vector3d ev = es.eigenvalues().cwiseMax(0.0);
  return {Eigen::Vector3d(std::sqrt(ev(2)), std::sqrt(ev(1)), std::sqrt(ev(0))),
          es.eigenvectors().col(2)};
}

Check excitation(const RotationSpread& s, double noise, const SolveOptions& o) {
  Check c;
  c.name = "excitation";
  c.value = s.rms_along(0) * kRadToDeg;
  c.limit = std::max(o.degeneracy.min_rotation_angle, o.verdict.min_excitation_to_noise * noise) *
            kRadToDeg;
  c.ok = c.value >= c.limit;
  c.message = "the hand motions rotate by " + fmt(c.value) + " deg RMS (at least " + fmt(c.limit) +
              " deg needed: " + fmt(o.verdict.min_excitation_to_noise) + " x the rotation noise " +
              fmt(noise * kRadToDeg) + " deg the residuals show)";
  c.advice =
      "the hand hardly moved (a motionless log): record motion that rotates the hand by tens "
      "of degrees about two or more axes";
  return c;
}

Check rotation_axes(const RotationSpread& s, double noise, const SolveOptions& o) {
  Check c;
  c.name = "rotation_axes";
  c.value = s.rms_along(1) * kRadToDeg;
  c.limit = std::max(o.degeneracy.min_rotation_angle, o.verdict.min_second_axis_to_noise * noise) *
            kRadToDeg;
  c.ok = c.value >= c.limit;
  c.message = "the hand motions rotate by " + fmt(c.value) +
              " deg RMS about their second axis (at least " + fmt(c.limit) +
              " deg needed); their main axis is " + axis_name(s.main_axis) + " in the hand frame";
  c.advice = "rotate the hand about an axis other than " + axis_name(s.main_axis) +
             " (hand frame) as well: rotation about one axis leaves X's rotation about it and "
             "its translation along it undetermined";
  return c;
}

// Largest standard deviation over directions of a 3x3 covariance block, and its direction.
std::pair<double, Eigen::Vector3d> largest_sigma(const Eigen::Matrix3d& S) {
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(0.5 * (S + S.transpose()));
  return {std::sqrt(std::max(es.eigenvalues()(2), 0.0)), es.eigenvectors().col(2)};
}

void identifiability(const HandEyeSolution& s, double lever, const SolveOptions& o, Verdict* out) {
  Check r, t;
  r.name = "identifiability_rotation";
  t.name = "identifiability_translation";
  r.limit = o.verdict.max_sigma_rotation_deg;
  t.limit = o.verdict.max_sigma_translation_fraction * lever;
  if (!s.covariance) {
    r.ok = t.ok = false;
    r.value = t.value = std::numeric_limits<double>::infinity();
    r.message = t.message =
        "X has no covariance: the information matrix of the residuals is singular (some "
        "direction of X is not determined by the motions)";
    r.advice = t.advice = "record motion that rotates the hand about two or more axes";
    out->add(r);
    out->add(t);
    return;
  }
  const Matrix6d& S = *s.covariance;
  const Eigen::Matrix3d R = s.X.rotation();
  const auto [sr, dr] = largest_sigma(S.block<3, 3>(0, 0));
  const auto [st, dt] = largest_sigma(R * S.block<3, 3>(3, 3) * R.transpose());
  r.value = sr * kRadToDeg;
  r.ok = r.value <= r.limit;
  r.message = "X's rotation has a 1-sigma of " + fmt(r.value) + " deg about " + axis_name(dr) +
              " (eye frame; at most " + fmt(r.limit) + " deg allowed)";
  r.advice = "rotate the hand about an axis other than " + axis_name(R * dr) +
             " (hand frame): X's rotation about the axis the hand turns about is not observed";
  t.value = st;
  t.ok = t.value <= t.limit;
  t.message = "X's translation has a 1-sigma of " + fmt(t.value) + " along " + axis_name(dt) +
              " (hand frame; at most " + fmt(t.limit) + " = " +
              fmt(o.verdict.max_sigma_translation_fraction) + " x the lever arm " + fmt(lever) +
              ")";
  t.advice = "rotate the hand about an axis other than " + axis_name(dt) +
             " (hand frame): X's translation along the rotation axis is not observed";
  out->add(r);
  out->add(t);
}

void fit(const std::vector<Se3d>& A, const std::vector<Se3d>& B, const Se3d& X,
         const SolveOptions& o, Verdict* out) {
  std::vector<double> res_r, res_t, eye_angle, hand_t;
  for (std::size_t i = 0; i < A.size(); ++i) {
    const Se3d e = (A[i] * X) * (X * B[i]).inverse();
    res_r.push_back(e.so3().log().norm());
    res_t.push_back(e.translation().norm());
    eye_angle.push_back(B[i].so3().log().norm());
    hand_t.push_back(A[i].translation().norm());
  }
  // A ratio of nothing to nothing (exact pure rotations) is a perfect fit.
  auto ratio = [](double res, double motion) {
    return motion > 0 ? res / motion : (res > 0 ? std::numeric_limits<double>::infinity() : 0);
  };
  Check r;
  r.name = "fit_rotation";
  r.value = ratio(rms(res_r), rms(eye_angle));
  r.limit = o.verdict.max_residual_to_motion;
  r.ok = r.value <= r.limit;
  r.message = "the rotation residual RMS " + fmt(rms(res_r) * kRadToDeg) + " deg is " +
              fmt(r.value) + " of the eye's RMS rotation " + fmt(rms(eye_angle) * kRadToDeg) +
              " deg (at most " + fmt(r.limit) + ")";
  r.advice =
      "A X = X B does not explain the motions: check the conventions (a log stored inverted: "
      "--invert-eye / --invert-hand) and that the rows of the two logs pair up";
  out->add(r);
  Check t;
  t.name = "fit_translation";
  t.value = ratio(rms(res_t), rms(hand_t));
  t.limit = o.verdict.max_residual_to_motion;
  t.ok = t.value <= t.limit;
  t.message = "the translation residual RMS " + fmt(rms(res_t)) + " is " + fmt(t.value) +
              " of the hand's RMS translation " + fmt(rms(hand_t)) + " (at most " + fmt(t.limit) +
              ")";
  t.advice = "check the length units of the two logs (mm against m) and the conventions";
  out->add(t);
}

Check units(const std::vector<Se3d>& A, const std::vector<Se3d>& B, const SolveOptions& o) {
  Check c = units_check(A, B, o.verdict.max_unit_ratio);
  c.advice += " Convert one log to the other's length unit (axxb solve: --eye-scale " +
              fmt(1 / c.value) + " multiplies the eye translations by " + fmt(1 / c.value) +
              ", or --hand-scale " + fmt(c.value) + " the hand's)";
  return c;
}

double rms_hand_translation(const std::vector<Se3d>& A) {
  double s = 0;
  for (const Se3d& a : A) s += a.translation().squaredNorm();
  return A.empty() ? 0 : std::sqrt(s / static_cast<double>(A.size()));
}

// The checks shared by both entry points; noise: per-component rotation noise of a motion.
Verdict motion_checks(const std::vector<Se3d>& A, const std::vector<Se3d>& B,
                      const HandEyeSolution& s, double noise, double lever, const SolveOptions& o) {
  const RotationSpread spread = rotation_spread(A);
  Verdict v;
  v.add(excitation(spread, noise, o));
  v.add(rotation_axes(spread, noise, o));
  identifiability(s, lever, o, &v);
  fit(A, B, s.X, o, &v);
  v.add(units(A, B, o));
  return v;
}

// Every pair (i < j) of the poses, or of an evenly thinned subset when there would be more than
// kVerdictMaxPairs.
MotionPairs verdict_pairs(const std::vector<Se3d>& P, const std::vector<Se3d>& Q) {
  std::size_t m = P.size();
  while (m > 2 && m * (m - 1) / 2 > kVerdictMaxPairs) --m;
  std::vector<Se3d> Ps, Qs;
  for (std::size_t k = 0; k < m; ++k) {
    const std::size_t i = m == P.size() ? k : k * (P.size() - 1) / (m - 1);
    Ps.push_back(P[i]);
    Qs.push_back(Q[i]);
  }
  return relative_motions(Ps, Qs, PairMode::kAll);
}

Check conventions(const std::vector<Se3d>& P, const std::vector<Se3d>& Q, const SolveOptions& o) {
  Check c;
  c.name = "conventions";
  if (!o.verdict.check_conventions) {
    c.message = "not checked (the caller checked the conventions itself)";
    return c;
  }
  const TranslationConventionCheck t = check_pose_translation_conventions(P, Q);
  c.limit = kTranslationBetterFactor;
  if (!t.evaluated) {
    c.message = "inconclusive: a hypothesis could not be fitted";
    return c;
  }
  const double best = std::min(t.eye_inverted.translation, t.hand_inverted.translation);
  c.value = best > 0 ? t.as_is.translation / best : 1;
  c.ok = !t.mistake;
  c.message = (t.mistake ? "a log looks stored as the inverse transform: "
                         : "the logs as given "
                           "fit best: ") +
              t.summary + " (refused when an inverted log fits the translations " + fmt(c.limit) +
              " x better and the rotations no worse)";
  c.advice =
      "invert the eye log (--invert-eye; or the hand log, --invert-hand: the data cannot tell "
      "which one is inverted)";
  return c;
}

}  // namespace

Verdict solve_verdict(const std::vector<Se3d>& A, const std::vector<Se3d>& B,
                      const HandEyeSolution& s, const ResidualCovariance& noise,
                      const SolveOptions& options) {
  const double lever = std::max(s.X.translation().norm(), rms_hand_translation(A));
  return motion_checks(A, B, s, noise.sigma_rotation, lever, options);
}

Verdict solve_poses_verdict(const std::vector<Se3d>& P, const std::vector<Se3d>& Q,
                            const HandEyeSolution& s, const ResidualCovariance& noise,
                            const SolveOptions& options) {
  const MotionPairs m = verdict_pairs(P, Q);
  // The lever arm of calibrate: |t_X| or the RMS distance of the hand positions from their mean.
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  for (const Se3d& p : P) mean += p.translation();
  mean /= static_cast<double>(std::max<std::size_t>(P.size(), 1));
  double spread = 0;
  for (const Se3d& p : P) spread += (p.translation() - mean).squaredNorm();
  spread = std::sqrt(spread / static_cast<double>(std::max<std::size_t>(P.size(), 1)));
  const double lever = std::max(s.X.translation().norm(), spread);
  // A motion between two poses carries the noise of both: sqrt(2) x the per-pose noise.
  Verdict v = motion_checks(m.A, m.B, s, std::sqrt(2.0) * noise.sigma_rotation, lever, options);
  v.add(conventions(P, Q, options));
  return v;
}

namespace detail {

void attach_noise(const ResidualCovariance& c, HandEyeSolution* s) {
  s->diagnostics["estimated_sigma_rotation"] = c.sigma_rotation;
  s->diagnostics["estimated_sigma_translation"] = c.sigma_translation;
  s->diagnostics["covariance_model"] = c.pose_model ? 1.0 : 0.0;
  if (s->covariance) return;  // ml's own, in the sigmas the caller gave
  s->covariance = c.covariance;
  s->notes.push_back(
      std::string("covariance from the residual noise (docs/math.md 15), ") +
      (c.pose_model ? "pose model Q_k = W P_k X exp(eta_k), W marginalized (pairs of one pose "
                      "log share noise, so the motions are not taken as independent)"
                    : "motion model: the motions taken as independent") +
      (c.covariance ? "" : "; none: the information matrix is singular"));
}

Result<HandEyeSolution> judged(HandEyeSolution s, const SolveOptions& options) {
  if (s.verdict.ok() || options.force) return s;
  return s.verdict.refusal("X");
}

}  // namespace detail

namespace {

// The ratio (eye over hand) of the length units a mix-up would give, named.
std::string unit_name(double ratio) {
  struct Known {
    double ratio;
    const char* text;
  };
  static const Known known[] = {
      {1000, "eye in mm, hand in m?"},      {1e-3, "hand in mm, eye in m?"},
      {100, "eye in cm, hand in m?"},       {1e-2, "hand in cm, eye in m?"},
      {10, "eye in mm, hand in cm?"},       {0.1, "hand in mm, eye in cm?"},
      {39.37, "eye in inches, hand in m?"}, {1 / 39.37, "hand in inches, eye in m?"}};
  for (const Known& k : known) {
    if (std::abs(std::log(ratio / k.ratio)) < std::log(1.5)) return k.text;
  }
  return "different length units?";
}

}  // namespace

Check units_check(const std::vector<Se3d>& A, const std::vector<Se3d>& B, double max_ratio) {
  double sab = 0, saa = 0, sbb = 0;
  for (std::size_t k = 0; k < A.size() && k < B.size(); ++k) {
    const Eigen::Vector3d wa = A[k].so3().log(), wb = B[k].so3().log();
    if (wa.norm() < kMinSlideAngle || wb.norm() < kMinSlideAngle) continue;
    const double da = A[k].translation().dot(wa.normalized());
    const double db = B[k].translation().dot(wb.normalized());
    sab += da * db;
    saa += da * da;
    sbb += db * db;
  }
  Check c;
  c.name = "units";
  c.limit = max_ratio;
  const double corr = saa > 0 && sbb > 0 ? sab / std::sqrt(saa * sbb) : 0;
  if (!(std::abs(corr) >= kMinSlideCorrelation)) {
    c.value = 1;
    c.message =
        "inconclusive: the screw slides of the paired motions are too small to compare the "
        "logs' length units (correlation " +
        fmt(corr) + ")";
    return c;
  }
  const double ratio = sab / saa;  // eye slide per hand slide, least squares through 0
  c.value = ratio;
  c.ok = ratio >= 1 / c.limit && ratio <= c.limit;
  c.message = "the eye's screw slides are " + fmt(ratio) +
              " times the hand's (1 when both logs use one length unit; allowed " +
              fmt(1 / c.limit) + " to " + fmt(c.limit) + ")";
  c.advice = unit_name(ratio);
  return c;
}

}  // namespace axxb::solvers
