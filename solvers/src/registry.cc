// The method table behind `axxb methods`, the names of Method and the dispatch of solve().

#include <stdexcept>

#include "common.h"

namespace axxb::solvers {

namespace {

/// How a method's refusal of check_motions' error reads (default: "<name>: <error>").
using Refusal = Error (*)(const Error&, const std::vector<lie::Se3d>&,
                          const std::vector<lie::Se3d>&, const SolveOptions&);

/// A method: its row of `axxb methods`, its body, and what run_method does before it.
struct Entry {
  MethodInfo info;
  detail::MethodBody body;
  /// The method's own option checks (throw InvalidArgument), run before the degeneracy check.
  void (*check_options)(const SolveOptions&) = nullptr;
  Refusal refusal = nullptr;
  /// The body runs the degeneracy check itself, fused into its own loop (park-martin).
  bool checks_motions_itself = false;
};

const std::vector<Entry>& entries() {
  static const std::vector<Entry> table = {
      {{Method::kShiuAhmad, "shiu-ahmad",
        "two-motion closed form via the one-parameter rotation families",
        "Shiu and Ahmad 1989, IEEE Trans. Robotics and Automation 5(1)", "3.1, Eqs. 5-9"},
       &detail::shiu_ahmad_body},
      {{Method::kParkMartin, "park-martin",
        "rotation from the polar factor of sum beta alpha^T, then least squares t",
        "Park and Martin 1994, IEEE Trans. Robotics and Automation 10(5)", "3.2, Eqs. 10-12"},
       &detail::park_martin_body,
       nullptr,
       nullptr,
       true},
      {{Method::kChouKamel, "chou-kamel",
        "quaternion null spaces (SVD per pair), t from the lines of Eq. 17",
        "Chou and Kamel 1991, Int. J. Robotics Research 10(3)", "3.3.1, Eqs. 13-17"},
       &detail::chou_kamel_body},
      {{Method::kHoraudDornaika, "horaud-dornaika",
        "unit quaternion as the smallest eigenvector of sum Q_i^T Q_i",
        "Horaud and Dornaika 1995, Int. J. Robotics Research 14(3)", "3.3.2, Eqs. 18-20"},
       &detail::horaud_dornaika_body},
      {{Method::kTsaiLenz, "tsai-lenz",
        "modified Rodrigues parameters, linear least squares (OpenCV's default)",
        "Tsai and Lenz 1989, IEEE Trans. Robotics and Automation 5(3)", "ref. [1]"},
       &detail::tsai_lenz_body},
      {{Method::kDaniilidis, "daniilidis",
        "dual quaternions: 2-d null space of the stacked S_i, sign-aligned pairs",
        "Daniilidis 1999, Int. J. Robotics Research 18(3)", "3.4, Eqs. 21-28"},
       &detail::daniilidis_body},
      {{Method::kAndreff, "andreff",
        "Kronecker null space of I9 - R_B (x) R_A, with observability analysis",
        "Andreff, Horaud and Espiau 2001, Int. J. Robotics Research 20(3)", "3.5, Eqs. 29-33"},
       &detail::andreff_body,
       nullptr,
       &detail::andreff_refusal},
      {{Method::kHoraudNonlinear, "horaud-nonlinear",
        "simultaneous rotation and translation least squares (Ceres)",
        "Horaud and Dornaika 1995, Int. J. Robotics Research 14(3)", "3.6.1, Eq. 34"},
       &detail::horaud_nonlinear_body,
       &detail::check_horaud_nonlinear_options},
      {{Method::kHellerGlobal, "heller-global",
        "global L2 optimum, no initial guess: Shor SDP relaxation (CSDP) with certificate",
        "Heller, Henrion and Pajdla 2014, ICRA (hand-eye by global polynomial optimization)",
        "3.6.2, Eqs. 35-36"},
       &detail::heller_global_body},
      {{Method::kZhaoLinf, "zhao-linf",
        "L-infinity (minimax) Kronecker system as a second-order cone program (CSDP)",
        "Zhao 2011, ICRA (hand-eye calibration using convex optimization)", "3.6.3, Eqs. 39-40"},
       &detail::zhao_linf_body},
      {{Method::kMl, "ml", "maximum likelihood on SE(3) with robust loss and covariance (Ceres)",
        "axxb (residual log(B^-1 X^-1 A X), right perturbations); cf. review Eq. 4", "3.6, Eq. 4"},
       &detail::ml_body,
       &detail::check_ml_options},
      {{Method::kGradient, "gradient",
        "online gradient flow on SE(3), integrated with CVODE, pair by pair",
        "Ackerman, Cheng, Boctor and Chirikjian 2014, ICRA, pp. 4900-4905", "3.7, Eqs. 42-46"},
       &detail::gradient_body},
  };
  return table;
}

/// The table's row of method: every Method has one, in enum order (checked once, so that a
/// method added to the enum but not to the table fails the first call, not a lookup).
const Entry& entry(Method method) {
  static const bool ordered = [] {
    for (std::size_t i = 0; i < entries().size(); ++i) {
      if (static_cast<std::size_t>(entries()[i].info.method) != i) return false;
    }
    return true;
  }();
  if (!ordered) throw std::logic_error("solvers registry: table not in Method order");
  return entries().at(static_cast<std::size_t>(method));
}

}  // namespace

const std::vector<MethodInfo>& methods() {
  static const std::vector<MethodInfo> list = [] {
    std::vector<MethodInfo> out;
    for (const Entry& e : entries()) out.push_back(e.info);
    return out;
  }();
  return list;
}

const char* to_string(Method method) { return entry(method).info.name.c_str(); }

std::optional<Method> parse_method(std::string_view name) {
  for (const Entry& e : entries()) {
    if (e.info.name == name) return e.info.method;
  }
  return std::nullopt;
}

Method method_named(std::string_view name) {
  if (const std::optional<Method> m = parse_method(name)) return *m;
  std::string names;
  for (const Entry& e : entries()) names += (names.empty() ? "" : ", ") + e.info.name;
  throw InvalidArgument("unknown hand-eye method '" + std::string(name) +
                        "'; known methods: " + names);
}

namespace detail {

Result<HandEyeSolution> run_method(Method method, const std::vector<lie::Se3d>& A,
                                   const std::vector<lie::Se3d>& B, const SolveOptions& options) {
  const Entry& e = entry(method);
  require_same_size(A, B, e.info.name.c_str());
  if (e.check_options != nullptr) e.check_options(options);
  if (!e.checks_motions_itself) {
    Result<MotionCheck> check = check_motions(A, B, options);
    if (!check) {
      return e.refusal != nullptr ? e.refusal(check.error(), A, B, options)
                                  : with_context(check.error(), e.info.name);
    }
  }
  return e.body(A, B, options);
}

Result<HandEyeSolution> solve_method(Method method, const std::vector<lie::Se3d>& A,
                                     const std::vector<lie::Se3d>& B, const SolveOptions& options) {
  require_same_size(A, B, "solve");
  return run_method(method, A, B, options);
}

}  // namespace detail

// The per-method functions of solvers.h: the same preamble as solve(), no covariance, no verdict.
#define AXXB_METHOD_FUNCTION(fn, method)                                                       \
  Result<HandEyeSolution> fn(const std::vector<lie::Se3d>& A, const std::vector<lie::Se3d>& B, \
                             const SolveOptions& options) {                                    \
    return detail::run_method(method, A, B, options);                                          \
  }
AXXB_METHOD_FUNCTION(shiu_ahmad, Method::kShiuAhmad)
AXXB_METHOD_FUNCTION(park_martin, Method::kParkMartin)
AXXB_METHOD_FUNCTION(chou_kamel, Method::kChouKamel)
AXXB_METHOD_FUNCTION(horaud_dornaika, Method::kHoraudDornaika)
AXXB_METHOD_FUNCTION(tsai_lenz, Method::kTsaiLenz)
AXXB_METHOD_FUNCTION(daniilidis, Method::kDaniilidis)
AXXB_METHOD_FUNCTION(andreff, Method::kAndreff)
AXXB_METHOD_FUNCTION(horaud_nonlinear, Method::kHoraudNonlinear)
AXXB_METHOD_FUNCTION(heller_global, Method::kHellerGlobal)
AXXB_METHOD_FUNCTION(zhao_linf, Method::kZhaoLinf)
AXXB_METHOD_FUNCTION(ml, Method::kMl)
AXXB_METHOD_FUNCTION(gradient, Method::kGradient)
#undef AXXB_METHOD_FUNCTION

Result<HandEyeSolution> solve(Method method, const std::vector<lie::Se3d>& A,
                              const std::vector<lie::Se3d>& B, const SolveOptions& options) {
  Result<HandEyeSolution> r = detail::solve_method(method, A, B, options);
  if (!r.ok() || (!options.run_verdict && !options.compute_covariance)) return r;
  HandEyeSolution s = std::move(r).value();
  // The motion model: these motions are all solve() knows (solve_poses uses the pose model).
  // Sigmas always estimated: they are the noise floor of the verdict's checks (ml keeps the
  // covariance of the sigmas a caller gave it).
  const ResidualCovariance noise = motion_residual_covariance(A, B, s.X);
  detail::attach_noise(noise, &s);
  if (!options.run_verdict) return s;
  s.verdict = solve_verdict(A, B, s, noise, options);
  return detail::judged(std::move(s), options);
}

}  // namespace axxb::solvers
