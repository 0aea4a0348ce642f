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

}  // namespace axxb
