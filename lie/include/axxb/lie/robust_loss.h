// axxb/lie/robust_loss.h: the robust loss of the Ceres-based estimators (solvers' ml,
// calibrate's refinement), one name for it in every module, the CLI and the Python bindings.
//
// Why here: solvers and calibrate each had an identical enum of their own, and calibrate's
// public options cannot name a solvers type (solvers is a private dependency of calibrate). The
// lowest module both see is lie, whose other cross-module vocabulary (Error, Check, Verdict)
// lives in namespace axxb too. The Ceres objects themselves are built in one internal place,
// never in public headers.
//
// Formula. Each loss rho acts on the squared norm s = |r|^2 of one whitened residual block r
// (unit variance per component, so r and the scale a are unit-free), with b = a^2:
//   kNone    rho(s) = s                                   (least squares)
//   kHuber   rho(s) = s for s <= b, 2 sqrt(b s) - b beyond (cost grows like |r|: outliers keep a
//                                                          bounded influence)
//   kCauchy  rho(s) = b log(1 + s / b)                     (cost grows like log |r|: gross
//                                                          outliers lose almost all influence)
// These are Ceres' HuberLoss(a) and CauchyLoss(a); both equal s to first order for s << b, so
// a is the residual norm at which the loss departs from least squares.
#pragma once

#include <cmath>
#include <optional>
#include <string_view>

namespace axxb {

enum class RobustLoss { kNone, kHuber, kCauchy };

/// "none", "huber" or "cauchy" (the names parse_robust_loss accepts).
inline const char* to_string(RobustLoss loss) {
  switch (loss) {
    case RobustLoss::kNone:
      return "none";
    case RobustLoss::kHuber:
      return "huber";
    case RobustLoss::kCauchy:
      return "cauchy";
  }
  return "unknown";
}

/// The loss named "none", "huber" or "cauchy" (exact, lower case); nullopt for any other name,
/// so that each caller can name its own option in the error it reports.
inline std::optional<RobustLoss> parse_robust_loss(std::string_view name) {
  if (name == "none") return RobustLoss::kNone;
  if (name == "huber") return RobustLoss::kHuber;
  if (name == "cauchy") return RobustLoss::kCauchy;
  return std::nullopt;
}

/// rho(s) and its derivative rho'(s) = d rho / d s (docs/math.md 9 (f)).
struct LossValue {
  double rho;    ///< rho(s)
  double d_rho;  ///< rho'(s): the weight of the residual block in a reweighted Gauss-Newton step
};

/// The loss of the file comment at the squared norm s >= 0 of a whitened residual block, with
/// scale a > 0 (b = a^2):
///   kNone    rho = s,                  rho' = 1
///   kHuber   rho = s,                  rho' = 1            for s <= b
///            rho = 2 sqrt(b s) - b,    rho' = sqrt(b / s)  beyond
///   kCauchy  rho = b log(1 + s / b),   rho' = 1 / (1 + s / b)
/// The same family and scale convention as Ceres' HuberLoss(a) / CauchyLoss(a), whose Evaluate
/// gives these rho[0], rho[1] to rounding (tests/lie/robust_loss_test.cc): what axxb's own
/// Levenberg-Marquardt (calibrate's least squares) minimizes is what the Ceres solvers do.
/// Precondition: s >= 0 and, for a robust loss, a > 0 (not checked: this runs per residual).
inline LossValue evaluate_loss(RobustLoss loss, double a, double s) {
  if (loss == RobustLoss::kHuber) {
    if (s <= a * a) return {s, 1.0};
    const double r = std::sqrt(s);
    return {2 * a * r - a * a, a / r};
  }
  if (loss == RobustLoss::kCauchy) {
    const double c = 1 / (a * a);
    return {a * a * std::log1p(s * c), 1 / (1 + s * c)};  // log1p: exact for s << b
  }
  return {s, 1.0};
}

}  // namespace axxb
