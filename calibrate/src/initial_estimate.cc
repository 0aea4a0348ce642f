// Step 2 of calibrate(): the initial X, from the Batch method on unordered windowed motion sets
// and from Park-Martin on the motion pairs of the alignment's correspondence (pipeline.h).
#include <algorithm>
#include <cmath>

#include "axxb/solvers/solvers.h"
#include "pipeline.h"

namespace axxb::calibrate {

const char* to_string(InitialRoute route) {
  return route == InitialRoute::kBatch ? "batch" : "correspondence";
}

std::string describe(const std::optional<Error>& error) {
  return error ? std::string(to_string(error->code)) + ": " + error->message : std::string();
}

namespace detail {
namespace {

// Gates of the motion sets, in robust sigmas (1.4826 MAD): 5 for the paired gate, where a true
// pair's invariants agree to the noise; 6 for the per-set gate, which must keep the motion
// spread's own tail (it compares a motion with its set, not with its partner). The absolute
// floor keeps exact data (MAD 0) from dropping motions that differ by rounding.
constexpr double kPairGateSigmas = 5.0;
constexpr double kSetGateSigmas = 6.0;
constexpr double kGateFloor = 1e-12;

// Motion-consistency gate for the correspondence route: a true pair has equal rotation angles
// (docs/math.md 7), so pairs whose angles disagree by more than kPairGateSigmas robust sigmas
// (outliers in either log) are dropped before Park-Martin.
void gate_pairs(std::vector<Se3d>* A, std::vector<Se3d>* B) {
  const std::size_t n = A->size();
  std::vector<double> dth(n);
  for (std::size_t i = 0; i < n; ++i) {
    dth[i] = std::abs((*A)[i].so3().angle() - (*B)[i].so3().angle());
  }
  const double s = stats::mad_sigma_about_zero(dth);
  std::vector<Se3d> A2, B2;
  for (std::size_t i = 0; i < n; ++i) {
    if (dth[i] <= kPairGateSigmas * s + kGateFloor) {
      A2.push_back((*A)[i]);
      B2.push_back((*B)[i]);
    }
  }
  *A = std::move(A2);
  *B = std::move(B2);
}

// Per-set gate for the Batch sets (no pairing is available): drop motions whose angle or
// translation norm lies more than kSetGateSigmas robust sigmas above the set's median. The same
// rule on both sets keeps them comparable; random outlier poses make large spurious motions.
std::vector<Se3d> gate_set(const std::vector<Se3d>& M) {
  std::vector<double> a(M.size()), t(M.size());
  for (std::size_t i = 0; i < M.size(); ++i) {
    a[i] = M[i].so3().angle();
    t[i] = M[i].translation().norm();
  }
  const double ma = stats::median(a), mt = stats::median(t);
  const double sa = stats::mad_sigma(a), st = stats::mad_sigma(t);
  std::vector<Se3d> out;
  for (std::size_t i = 0; i < M.size(); ++i) {
    if (a[i] <= ma + kSetGateSigmas * sa + kGateFloor &&
        t[i] <= mt + kSetGateSigmas * st + kGateFloor) {
      out.push_back(M[i]);
    }
  }
  return out;
}

// 2a. Batch on the unordered motion sets of the time span both logs cover at tau0.
BatchStage batch_stage(const PoseStream& hand, const PoseStream& eye, double tau0,
                       const CalibrateOptions& o) {
  BatchStage bs;
  bs.attempted = true;
  const double lo = std::max(hand.front(), eye.front() + tau0);
  const double hi = std::min(hand.back(), eye.back() + tau0);
  const std::vector<Se3d> A =
      gate_set(windowed_motions(hand, o.window, o.motion_step, lo, hi, o.max_gap, o.gap_factor));
  const std::vector<Se3d> B = gate_set(
      windowed_motions(eye, o.window, o.motion_step, lo - tau0, hi - tau0, 0, o.gap_factor));
  bs.n_A = A.size();
  bs.n_B = B.size();
  if (A.empty() || B.empty()) {
    bs.error = Error{ErrorCode::kTooFewSamples, "no windowed motions in the shared time span"};
    return bs;
  }
  batch::BatchOptions bo = o.batch;
  bo.force = false;
  Result<batch::BatchSolution> b = batch::solve_batch(A, B, bo);
  if (!b.ok()) {
    bs.error = b.error();
    return bs;
  }
  bs.X = b->X;
  bs.diagnostics = b->diagnostics;
  return bs;
}

// Pairs further apart than this many windows span an eye gap: their motion is much longer than
// the window, unlike the other pairs.
constexpr double kMaxPairSpanWindows = 2.0;

// 2b. Park-Martin on eye pairs about one window apart and the hand poses at tau0.
CorrespondenceStage correspondence_stage(const PoseStream& eye, const Correspondences& c,
                                         const CalibrateOptions& o) {
  CorrespondenceStage cs;
  std::vector<Se3d> PA, PB;
  std::size_t j = 0;
  for (std::size_t i = 0; i < c.eye_index.size(); ++i) {
    const double si = eye.t[c.eye_index[i]];
    if (j < i + 1) j = i + 1;
    while (j < c.eye_index.size() && eye.t[c.eye_index[j]] < si + o.window) ++j;
    if (j >= c.eye_index.size()) break;
    if (eye.t[c.eye_index[j]] - si > kMaxPairSpanWindows * o.window) continue;
    PA.push_back(c.hand_pose[i].inverse() * c.hand_pose[j]);
    PB.push_back(eye.pose[c.eye_index[i]].inverse() * eye.pose[c.eye_index[j]]);
  }
  if (PA.size() >= 2) gate_pairs(&PA, &PB);
  cs.pairs = PA.size();
  if (PA.size() < 2) {
    cs.error =
        Error{ErrorCode::kTooFewSamples, "fewer than 2 motion pairs from the correspondences"};
    return cs;
  }
  // The seed of the refinement, judged by calibrate's own verdict (not solve's).
  solvers::SolveOptions seed;
  seed.run_verdict = false;
  seed.compute_covariance = false;
  Result<solvers::HandEyeSolution> pm = solvers::solve(solvers::Method::kParkMartin, PA, PB, seed);
  if (!pm.ok()) {
    cs.error = pm.error();
    return cs;
  }
  cs.X = pm->X;
  return cs;
}

// Medians of the absolute residual angle (deg) and translation of X at tau0 with W averaged.
std::pair<double, double> residual_medians(const PoseStream& eye, const Correspondences& c,
                                           const Se3d& X) {
  const Se3d W = average_world(eye, c, X);
  std::vector<double> a(c.eye_index.size()), t(c.eye_index.size());
  for (std::size_t i = 0; i < a.size(); ++i) {
    const Se3d E = eye.pose[c.eye_index[i]].inverse() * W * c.hand_pose[i] * X;
    a[i] = E.so3().angle();
    t[i] = E.translation().norm();
  }
  return {stats::median(a) * kRadToDeg, stats::median(t)};
}

// Keeps a normalization by a zero median finite (both routes exact).
constexpr double kTinyMedian = 1e-300;

}  // namespace

InitialEstimate initial_estimate(const PoseStream& hand, const PoseStream& eye, double tau0,
                                 const Correspondences& c, const CalibrateOptions& o) {
  InitialEstimate e;
  e.batch = batch_stage(hand, eye, tau0, o);
  e.correspondence = correspondence_stage(eye, c, o);
  BatchStage& bs = e.batch;
  CorrespondenceStage& cs = e.correspondence;
  if (c.eye_index.empty()) return e;
  if (bs.ok())
    std::tie(bs.median_rotation_deg, bs.median_translation) = residual_medians(eye, c, *bs.X);
  if (cs.ok()) {
    std::tie(cs.median_rotation_deg, cs.median_translation) = residual_medians(eye, c, *cs.X);
  }
  e.route = bs.ok() ? InitialRoute::kBatch : InitialRoute::kCorrespondence;
  if (bs.ok() && cs.ok()) {
    // The seed with the smaller absolute residual (medians, robust to outliers), each median
    // normalized by the smaller of the two.
    const double r0 =
        std::max(std::min(bs.median_rotation_deg, cs.median_rotation_deg), kTinyMedian);
    const double t0 = std::max(std::min(bs.median_translation, cs.median_translation), kTinyMedian);
    const double jb = bs.median_rotation_deg / r0 + bs.median_translation / t0;
    const double jc = cs.median_rotation_deg / r0 + cs.median_translation / t0;
    if (jc < jb) e.route = InitialRoute::kCorrespondence;
  }
  return e;
}

}  // namespace detail
}  // namespace axxb::calibrate
