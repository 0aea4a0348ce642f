// axxb/solvers/units.h: units chosen from the data for the two methods whose answer depends on
// the length unit of the poses (header only; used by `axxb solve --hand --eye` and the Python
// module's cv2 front end; docs/coming_from_opencv.md, "Units").
//
// Most methods are equivariant: scaling every translation by s scales t_X by s and leaves R_X
// unchanged (rotation first, then a translation least squares). Two are not:
//  * daniilidis stacks rotation equations (unit-free) and dual-part equations (lengths) in one
//    SVD, so the unit weights one against the other. On data/usda_ds1 the same poses give X
//    0.5 deg / 51 mm from the reference in metres and 27 deg / 2.3 m in millimetres (cv2's
//    DANIILIDIS does the same: 27 deg in mm).
//  * ml whitens by sigma_rotation (rad) and sigma_translation (length units); it estimates
//    them from its own residuals unless given (solvers.h), so it needs nothing from here.
// daniilidis gets the weighting of the noise the data show: a unit-equivariant first fit
// (park-martin on the same pairs) gives the per-pose residuals of Q_k = W P_k X, whose RMS per
// axis are sigma_r (rad) and sigma_t (length); daniilidis solves in the length unit
// sigma_t / sigma_r (one unit of translation noise weighs as one radian of rotation noise), and
// X's translation (and covariance) is scaled back. Exact data (residuals at
// rounding level) keep the defaults: there is no noise to weigh.
#pragma once

#include <cmath>
#include <string>
#include <vector>

#include "axxb/lie/se3.h"
#include "axxb/solvers/solvers.h"

namespace axxb::solvers {

/// Per-axis RMS of the pose residuals of Q_k = W P_k X (W: chordal mean of Q_k X^-1 P_k^-1).
struct PoseNoise {
  double rotation = 0;     ///< rad
  double translation = 0;  ///< input length units
};

/// Residuals below these carry no noise level (exact data up to rounding): keep the defaults.
inline constexpr double kMinNoiseRotation = 1e-12;  ///< rad
/// Relative to the RMS pose translation (the data's own length scale).
inline constexpr double kMinNoiseTranslationRelative = 1e-12;

/// The per-axis RMS residuals of the poses under X. Precondition: P.size() == Q.size() > 0.
inline PoseNoise pose_noise(const std::vector<lie::Se3d>& P, const std::vector<lie::Se3d>& Q,
                            const lie::Se3d& X) {
  Eigen::Matrix3d sum_R = Eigen::Matrix3d::Zero();
  Eigen::Vector3d sum_t = Eigen::Vector3d::Zero();
  for (std::size_t k = 0; k < P.size(); ++k) {
    const lie::Se3d Wk = Q[k] * X.inverse() * P[k].inverse();
    sum_R += Wk.rotation();
    sum_t += Wk.translation();
  }
  const double n = static_cast<double>(P.size());
  const lie::Se3d W(lie::So3d::project(sum_R), sum_t / n);
  double rr = 0, tt = 0;
  for (std::size_t k = 0; k < P.size(); ++k) {
    const lie::Se3d D = (W * P[k] * X).inverse() * Q[k];
    rr += D.so3().log().squaredNorm();
    tt += D.translation().squaredNorm();
  }
  return {std::sqrt(rr / (3 * n)), std::sqrt(tt / (3 * n))};
}

/// What solve_poses_in_data_units did: the length unit it solved in (1: the input's) and notes.
struct DataUnits {
  double length_scale = 1;  ///< translations were divided by this for the solve
  PoseNoise noise;
};

/// The noise of a first park-martin fit on the pairs of `mode`, or nothing (exact data, or a
/// refused fit: the method's own run then reports the problem).
inline bool data_noise(const std::vector<lie::Se3d>& P, const std::vector<lie::Se3d>& Q,
                       PairMode mode, const SolveOptions& options, PoseNoise* out) {
  SolveOptions unjudged = options;  // a first fit for the noise level, judged by the real one
  unjudged.run_verdict = false;
  unjudged.compute_covariance = false;
  const Result<HandEyeSolution> seed = solve_poses(Method::kParkMartin, P, Q, mode, unjudged);
  if (!seed.ok()) return false;
  *out = pose_noise(P, Q, seed->X);
  double scale = 0;
  for (const lie::Se3d& H : P) scale += H.translation().squaredNorm();
  scale = std::sqrt(scale / static_cast<double>(P.size()));
  return out->rotation > kMinNoiseRotation &&
         out->translation > kMinNoiseTranslationRelative * scale;
}

/// solve_poses(method, P, Q, mode, options) with the weighting of the data's noise for ml and
/// daniilidis (see the file comment); other methods run unchanged. sigmas_given: the caller set
/// options.ml.sigma_rotation / sigma_translation itself (ml keeps them). Adds the diagnostics
/// "length_scale", "noise_rotation", "noise_translation" and a note when it changed anything.
/// Throws and returns as solve_poses.
[[nodiscard]] inline Result<HandEyeSolution> solve_poses_in_data_units(
    Method method, const std::vector<lie::Se3d>& P, const std::vector<lie::Se3d>& Q, PairMode mode,
    SolveOptions options, bool sigmas_given, DataUnits* units = nullptr) {
  DataUnits u;
  // ml estimates its sigmas from its own residuals (SolveOptions::ml.sigma_rotation = 0 means
  // "not given"), so only daniilidis needs the first fit here; sigmas_given is kept for callers.
  (void)sigmas_given;
  if (method == Method::kDaniilidis && P.size() == Q.size() && !P.empty() &&
      data_noise(P, Q, mode, options, &u.noise)) {
    u.length_scale = u.noise.translation / u.noise.rotation;
  }
  std::vector<lie::Se3d> Ps = P, Qs = Q;
  if (u.length_scale != 1) {
    for (lie::Se3d& H : Ps) H = lie::Se3d(H.so3(), H.translation() / u.length_scale);
    for (lie::Se3d& H : Qs) H = lie::Se3d(H.so3(), H.translation() / u.length_scale);
  }
  Result<HandEyeSolution> r = solve_poses(method, Ps, Qs, mode, options);
  if (!r.ok()) return r;
  HandEyeSolution s = std::move(r).value();
  if (u.length_scale != 1) {
    s.X = lie::Se3d(s.X.so3(), s.X.translation() * u.length_scale);
    for (const char* key : {"translation_residual_rms", "estimated_sigma_translation"}) {
      auto it = s.diagnostics.find(key);  // back in the input's units
      if (it != s.diagnostics.end()) it->second *= u.length_scale;
    }
    if (s.covariance) {  // xi = (omega, v): v in the solve's length unit
      s.covariance->bottomRows<3>() *= u.length_scale;
      s.covariance->rightCols<3>() *= u.length_scale;
    }
    s.notes.push_back(
        "solved in the length unit sigma_t / sigma_r = " + std::to_string(u.length_scale) +
        " input units (the data's noise ratio; daniilidis weighs rotation against "
        "translation by the unit)");
  }
  if (u.length_scale != 1) {
    s.diagnostics["length_scale"] = u.length_scale;
    s.diagnostics["noise_rotation"] = u.noise.rotation;
    s.diagnostics["noise_translation"] = u.noise.translation;
  }
  if (units != nullptr) *units = u;
  return s;
}

}  // namespace axxb::solvers
