// The convention check (axxb/calibrate/conventions.h): closed-form fits of A X = X B under each
// storage hypothesis, scored against the noise level the angle invariants show.
#include "axxb/calibrate/conventions.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>

#include "axxb/calibrate/calibrate.h"
#include "axxb/solvers/solvers.h"
#include "axxb/stats/robust.h"

namespace axxb::calibrate {
namespace {

// Ratio of the medians of e_k (chi, 3 dof) and d_k (half-normal) for isotropic noise:
// 1.5382 / 0.6745 (header comment).
constexpr double kMedianRatio = 2.2805;
constexpr double kDeg = 180.0 / kPi;

// Paired motions of the logs as given and of each log inverted: for poses H0 (start) and H1
// (end) the motion is H0^-1 H1, and of the inverted log (H0^-1)^-1 H1^-1 = H0 H1^-1.
struct PairedMotions {
  std::vector<lie::Se3d> A, A_inv, B, B_inv;
  void add(const lie::Se3d& P0, const lie::Se3d& P1, const lie::Se3d& Q0, const lie::Se3d& Q1) {
    A.push_back(P0.inverse() * P1);
    A_inv.push_back(P0 * P1.inverse());
    B.push_back(Q0.inverse() * Q1);
    B_inv.push_back(Q0 * Q1.inverse());
  }
};

void fit(const std::vector<lie::Se3d>& A, const std::vector<lie::Se3d>& B, double expected,
         ConventionHypothesis* h) {
  h->evaluated = true;
  // One fit per hypothesis, wrong ones included: compared by their residuals, not judged.
  solvers::SolveOptions unjudged;
  unjudged.run_verdict = false;
  unjudged.compute_covariance = false;
  Result<solvers::HandEyeSolution> s = solvers::solve(solvers::Method::kParkMartin, A, B, unjudged);
  if (!s.ok()) {
    h->error = s.error();
    return;
  }
  const lie::Se3d X = s.value().X;
  const Eigen::Matrix3d& Rx = X.rotation();
  const Eigen::Vector3d& tx = X.translation();
  std::vector<double> e(A.size()), et(A.size());
  double sum2 = 0;
  for (std::size_t k = 0; k < A.size(); ++k) {
    const Eigen::Matrix3d& Ra = A[k].rotation();
    const Eigen::Matrix3d& Rb = B[k].rotation();
    e[k] = lie::So3d::unchecked(Rx.transpose() * Ra * Rx * Rb.transpose()).angle();
    et[k] = (Ra * tx + A[k].translation() - Rx * B[k].translation() - tx).norm();
    sum2 += e[k] * e[k];
  }
  h->X = X;
  h->rotation_median_deg = stats::median(e) * kDeg;
  h->rotation_rms_deg = std::sqrt(sum2 / static_cast<double>(A.size())) * kDeg;
  h->translation_median = stats::median(et);
  h->ratio = stats::median(e) / expected;
}

std::string fmt(double x) {
  std::ostringstream s;
  s.precision(3);
  s << x;
  return s.str();
}

void check_options(const ConventionOptions& o) {
  if (!(o.consistent_ratio > 0) || !std::isfinite(o.consistent_ratio) || !(o.better_factor >= 1) ||
      !std::isfinite(o.better_factor) || !(o.min_noise > 0) || !std::isfinite(o.min_noise)) {
    throw InvalidArgument(
        "ConventionOptions: consistent_ratio and min_noise must be positive and finite, "
        "better_factor >= 1");
  }
}

ConventionCheck decide(const PairedMotions& m, const ConventionOptions& o) {
  // No motions: every median reads 0 (no noise, no angle), so nothing is flagged.
  auto median = [](const std::vector<double>& v) { return v.empty() ? 0.0 : stats::median(v); };
  ConventionCheck c;
  c.motions = m.A.size();
  std::vector<double> d(m.A.size());
  for (std::size_t k = 0; k < m.A.size(); ++k) {
    d[k] = std::abs(m.A[k].so3().angle() - m.B[k].so3().angle());
  }
  std::vector<double> ta(m.A.size()), tb(m.A.size());
  for (std::size_t k = 0; k < m.A.size(); ++k) {
    ta[k] = m.A[k].so3().angle();
    tb[k] = m.B[k].so3().angle();
  }
  const double noise = median(d);
  const double angle = std::max(median(ta), median(tb));
  c.hand_angle_deg = median(ta) * kDeg;
  c.eye_angle_deg = median(tb) * kDeg;
  c.unrelated =
      m.A.size() >= 3 && angle >= o.min_unrelated_angle && noise > o.unrelated_fraction * angle;
  const double expected = kMedianRatio * std::max(noise, o.min_noise);
  c.noise_rotation_deg = noise * kDeg;
  c.expected_residual_deg = expected * kDeg;
  c.checked.resize(3);
  c.checked[1].invert_eye = true;
  c.checked[2].invert_hand = true;
  if (m.A.size() < 3) {
    c.summary = "convention check inconclusive: " + std::to_string(m.A.size()) +
                " paired motions (at least 3 needed)";
    return c;
  }
  if (c.unrelated) {
    c.summary =
        "the hand and eye motions cannot be related by any X: the hand rotates by a "
        "median " +
        fmt(c.hand_angle_deg) + " deg per motion and the eye by " + fmt(c.eye_angle_deg) +
        " deg, and the two angles differ by a median " + fmt(noise * kDeg) +
        " deg, while A X = X B keeps the rotation angle";
    return c;
  }
  ConventionHypothesis& as_is = c.checked[0];
  fit(m.A, m.B, expected, &as_is);
  if (!as_is.X) {
    c.degenerate = as_is.error && as_is.error->code == ErrorCode::kDegenerateMotion;
    c.summary = "convention check inconclusive: the fit of the logs as given was refused (" +
                describe(as_is.error) + ")";
    return c;
  }
  c.consistent = as_is.ratio <= o.consistent_ratio;
  if (c.consistent && !o.evaluate_all) {
    c.summary = "the logs as given fit A X = X B within the noise (median rotation residual " +
                fmt(as_is.rotation_median_deg) + " deg, " + fmt(as_is.ratio) + " x the " +
                fmt(c.expected_residual_deg) + " deg the invariant disagreement predicts)";
    return c;
  }
  ConventionHypothesis& eye = c.checked[1];
  ConventionHypothesis& hand = c.checked[2];
  fit(m.A, m.B_inv, expected, &eye);
  fit(m.A_inv, m.B, expected, &hand);
  const double inf = std::numeric_limits<double>::infinity();
  const double r_eye = eye.X ? eye.ratio : inf;
  const double r_hand = hand.X ? hand.ratio : inf;
  const double best = std::min(r_eye, r_hand);
  c.mistake = !c.consistent && best <= o.consistent_ratio && best * o.better_factor <= as_is.ratio;
  if (c.consistent) {
    c.summary = "the logs as given fit A X = X B within the noise (ratio " + fmt(as_is.ratio) +
                "; eye inverted " + fmt(r_eye) + ", hand inverted " + fmt(r_hand) + ")";
  } else if (c.mistake) {
    // The two single inversions are duals and fit alike; prefer the eye unless the hand fits
    // clearly better (header comment).
    c.invert_hand = r_hand * 2 < r_eye;
    c.invert_eye = !c.invert_hand;
    c.summary = "one log is stored inverted: median rotation residual " +
                fmt(as_is.rotation_median_deg) + " deg as given, " + fmt(eye.rotation_median_deg) +
                " deg with the eye log inverted, " + fmt(hand.rotation_median_deg) +
                " deg with the hand log inverted; the noise predicts " +
                fmt(c.expected_residual_deg) + " deg";
  } else {
    c.summary = "the logs as given fit A X = X B " + fmt(as_is.ratio) +
                " x worse than the noise predicts, but no inverted log fits better (eye "
                "inverted: ratio " +
                fmt(r_eye) + ", hand inverted: " + fmt(r_hand) +
                "): outliers, a wrong time offset or unmodelled noise, not a convention";
  }
  return c;
}

}  // namespace

const char* to_string(ConventionMode mode) {
  switch (mode) {
    case ConventionMode::kOff:
      return "off";
    case ConventionMode::kCheck:
      return "check";
    case ConventionMode::kAuto:
      return "auto";
  }
  return "check";
}

ConventionMode parse_convention_mode(const std::string& name) {
  if (name == "off") return ConventionMode::kOff;
  if (name == "check") return ConventionMode::kCheck;
  if (name == "auto") return ConventionMode::kAuto;
  throw InvalidArgument("--conventions must be off, check or auto, got '" + name + "'");
}

const char* hypothesis_name(bool invert_hand, bool invert_eye) {
  if (invert_hand && invert_eye) return "both inverted";
  if (invert_hand) return "hand inverted";
  if (invert_eye) return "eye inverted";
  return "as-is";
}

Error unrelated_error(const ConventionCheck& c) {
  if (!c.unrelated) throw InvalidArgument("unrelated_error: the motions are not unrelated");
  return Error{ErrorCode::kInconsistent,
               c.summary + " (" + std::to_string(c.motions) +
                   " paired motions): check that both logs come from the same rig and session, "
                   "that the time offset is right, and that both rotations are stored as "
                   "rotations (quaternions or rotation matrices, not angles in degrees); "
                   "--conventions off skips this check"};
}

invariants::PoseStream inverted(const invariants::PoseStream& stream) {
  invariants::PoseStream s = stream;
  for (lie::Se3d& H : s.pose) H = H.inverse();
  return s;
}

ConventionCheck check_stream_conventions(const invariants::PoseStream& hand,
                                         const invariants::PoseStream& eye, double tau,
                                         const ConventionOptions& o) {
  hand.validate();
  eye.validate();
  check_options(o);
  if (!(o.window > 0) || !std::isfinite(o.window) || !(o.step > 0) || !std::isfinite(o.step) ||
      !std::isfinite(tau) || !(o.max_gap >= 0) || !(o.gap_factor > 0)) {
    throw InvalidArgument(
        "check_stream_conventions: window and step must be positive and finite, tau finite, "
        "max_gap >= 0, gap_factor > 0");
  }
  const double gap_hand = invariants::gap_threshold(hand, o.max_gap, o.gap_factor);
  const double gap_eye = invariants::gap_threshold(eye, o.max_gap, o.gap_factor);
  // True when [a, b] (own clock) crosses a stamp interval longer than the gap limit.
  auto touches_gap = [](const invariants::PoseStream& st, double a, double b, double gap) {
    for (std::size_t k = invariants::segment_index(st, a); k + 1 < st.size() && st.t[k] <= b; ++k) {
      if (st.t[k + 1] - st.t[k] > gap) return true;
    }
    return false;
  };
  // Windows start and end on eye stamps (the eye log is the one with the larger noise and,
  // usually, the lower rate, so it is not interpolated; an interpolated eye pose between samples
  // 40 ms apart is off by ~0.1 deg on fast motion); the hand log is interpolated at the eye
  // stamps + tau. Starts are at least `step` apart.
  PairedMotions m;
  const std::size_t n = eye.size();
  double last = -std::numeric_limits<double>::infinity();
  std::size_t j = 0;
  for (std::size_t k = 0; k + 1 < n; ++k) {
    const double s = eye.t[k];
    if (s < last + o.step || s + tau < hand.front()) continue;
    if (j < k + 1) j = k + 1;
    while (j < n && eye.t[j] < s + o.window) ++j;
    if (j >= n || eye.t[j] + tau > hand.back()) break;
    if (touches_gap(eye, s, eye.t[j], gap_eye) ||
        touches_gap(hand, s + tau, eye.t[j] + tau, gap_hand)) {
      continue;
    }
    last = s;
    m.add(invariants::interpolate(hand, s + tau), invariants::interpolate(hand, eye.t[j] + tau),
          eye.pose[k], eye.pose[j]);
  }
  return decide(m, o);
}

ConventionCheck check_pose_conventions(const std::vector<lie::Se3d>& P,
                                       const std::vector<lie::Se3d>& Q,
                                       const ConventionOptions& o) {
  check_options(o);
  if (P.size() != Q.size() || P.size() < 2) {
    throw InvalidArgument("check_pose_conventions: " + std::to_string(P.size()) +
                          " hand poses and " + std::to_string(Q.size()) +
                          " eye poses (need the same number, at least 2)");
  }
  for (std::size_t i = 0; i < P.size(); ++i) {
    if (!P[i].matrix().allFinite() || !Q[i].matrix().allFinite()) {
      throw InvalidArgument("check_pose_conventions: pose " + std::to_string(i) + " is not finite");
    }
  }
  // Pairs (i, j) with 0 < j - i <= K: about n K - K^2 / 2 of them.
  const std::size_t n = P.size();
  std::size_t K = 1;
  while (K + 1 < n && (K + 1) * n - (K + 1) * (K + 2) / 2 <= o.max_motions) ++K;
  PairedMotions m;
  for (std::size_t i = 0; i < n; ++i) {
    for (std::size_t j = i + 1; j < n && j - i <= K; ++j) m.add(P[i], P[j], Q[i], Q[j]);
  }
  return decide(m, o);
}

Error convention_error(const ConventionCheck& c, bool hand_flag, bool eye_flag) {
  if (!c.mistake) throw InvalidArgument("convention_error: the check found no mistake");
  const std::string eye_fix =
      eye_flag ? "drop --invert-eye if the eye log stores T_world_eye after all"
               : "use --invert-eye if the eye log stores T_eye_world (e.g. camera poses from "
                 "solvePnP)";
  const std::string hand_fix = hand_flag ? "drop --invert-hand if the hand log stores T_base_hand"
                                         : "use --invert-hand if the hand log stores T_hand_base";
  return Error{ErrorCode::kInconsistent,
               c.summary + " (" + std::to_string(c.motions) + " paired motions): " + eye_fix +
                   ", or " + hand_fix +
                   "; the residuals cannot tell which of the two logs is inverted (both fit "
                   "alike, the X of one is the W^-1 of the other); --conventions auto inverts "
                   "the eye log, --conventions off skips this check"};
}

}  // namespace axxb::calibrate
