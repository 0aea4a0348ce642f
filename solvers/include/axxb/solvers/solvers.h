// axxb/solvers/solvers.h: hand-eye solvers for AX = XB with known correspondence (docs/math.md
// 13; Ma and Chirikjian's review, Sections 3.1-3.7).
//
// Conventions (docs/conventions.md): A_i = P_i^-1 P_j is a hand motion (P = T_base_hand),
// B_i = Q_i^-1 Q_j the matching eye motion (Q = T_world_eye), X = T_hand_eye, and the pairs
// satisfy A_i X = X B_i, i.e. R_A R_X = R_X R_B (Eq. 3a) and R_A t_X + t_A = R_X t_B + t_X
// (Eq. 3b). Tangent vectors are (omega, v), rotation first; covariances are for right
// perturbations X exp(xi). Angles in radians, translations in the units of the input.
//
// Error channels: InvalidArgument (thrown) for caller bugs (A and B of different lengths, an
// unknown method name given to method_named, bad options); Result<HandEyeSolution> holding an Error
// for data that cannot be answered:
//  * kTooFewSamples: fewer than 2 motion pairs (X has 6 degrees of freedom, one pair fixes 4);
//  * kDegenerateMotion: the motions leave part of X unobservable. The shared check
//    (check_motions) looks at the rotation vectors alpha_i = log^v(R_A_i) through the
//    eigenvalues of S = (1/n) sum alpha_i alpha_i^T: all angles ~ 0 (pure translations: R_X is
//    then determined only by the translations and t_X not at all), a single dominant direction
//    (all rotation axes parallel: R_X about the common axis and t_X along it are unobservable),
//    or too little rotation overall. The message says which part of X is unobservable.
//  * kNotConverged / kSolverFailure from the iterative methods (Ceres, CVODE, CSDP);
//    kAmbiguous from heller-global when several rotations minimize its cost equally well.
//
// Methods (enum Method; methods() is the list a CLI prints): shiu-ahmad, park-martin,
// chou-kamel, horaud-dornaika, tsai-lenz, daniilidis, andreff, horaud-nonlinear, heller-global,
// zhao-linf, ml, gradient. Each is reached as solve(Method::k..., A, B) or through its own
// function below (park_martin(A, B), ...); a name from a user is parsed once, at the boundary
// (parse_method / method_named), so that the library never compares strings to dispatch.
// The global methods of Ma and Chirikjian's review, Sections 3.6.2-3.6.3: heller-global (Heller,
// Henrion and Pajdla 2014: the global minimizer of Eq. 35, no initial guess, from a Shor SDP
// relaxation solved by CSDP, with its certificate in the diagnostics: "rank_ratio",
// "sdp_relative_gap", "optimality_gap_bound", "relaxation_tight"; refused when the relaxation is
// not tight) and zhao-linf (Zhao 2011: the L-infinity optimum of Eq. 40 as a second-order cone
// program, CSDP; "delta", "duality_gap"). Both measure translations in units of the RMS motion
// translation ("length_scale"), print nothing, and are serialized across threads (CSDP is not
// re-entrant).
#pragma once

#include <map>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "axxb/lie/core.h"
#include "axxb/lie/robust_loss.h"
#include "axxb/lie/se3.h"
#include "axxb/lie/verdict.h"
#include "axxb/solvers/verdict_options.h"

namespace axxb::solvers {

/// The hand-eye methods with known correspondence, in the order of Ma and Chirikjian's review
/// (docs/math.md 13 (a)-(l)); the per-method functions below document each one's equations.
enum class Method {
  kShiuAhmad,        ///< "shiu-ahmad": Section 3.1, Eqs. 5-9
  kParkMartin,       ///< "park-martin": Section 3.2, Eqs. 10-12
  kChouKamel,        ///< "chou-kamel": Section 3.3.1, Eqs. 13-17
  kHoraudDornaika,   ///< "horaud-dornaika": Section 3.3.2, Eqs. 18-20
  kTsaiLenz,         ///< "tsai-lenz": ref. [1] of the review
  kDaniilidis,       ///< "daniilidis": Section 3.4, Eqs. 21-28
  kAndreff,          ///< "andreff": Section 3.5, Eqs. 29-33
  kHoraudNonlinear,  ///< "horaud-nonlinear": Section 3.6.1, Eq. 34 (Ceres)
  kHellerGlobal,     ///< "heller-global": Section 3.6.2, Eqs. 35-36 (CSDP)
  kZhaoLinf,         ///< "zhao-linf": Section 3.6.3, Eqs. 39-40 (CSDP)
  kMl,               ///< "ml": maximum likelihood on SE(3), cf. Eq. 4 (Ceres)
  kGradient,         ///< "gradient": Section 3.7, Eqs. 42-46 (CVODE)
};

/// The method's name as the CLI, the Python bindings, HandEyeSolution::method and methods()
/// spell it (e.g. "park-martin"); the names parse_method accepts.
const char* to_string(Method method);

/// The method named exactly (lower case, as to_string gives it); nullopt for any other name, so
/// that each caller can word its own error (as axxb::parse_robust_loss).
std::optional<Method> parse_method(std::string_view name);

/// parse_method for a name a user gave: throws InvalidArgument "unknown hand-eye method
/// '<name>'; known methods: <the names of methods()>" for an unknown name (the message of
/// `axxb solve --method` and axxb.solve).
Method method_named(std::string_view name);

/// The answer of a solver: X = T_hand_eye, with what the method measured on the way.
struct HandEyeSolution {
  lie::Se3d X;         ///< T_hand_eye: A_i X = X B_i
  std::string method;  ///< the method's name, to_string(Method)
  /// Named numbers: e.g. "rotation_residual_rms" (rad), "translation_residual_rms" (input
  /// units), singular values, eigen-gaps, iteration counts, observability ranks. Stable keys,
  /// documented by each method.
  std::map<std::string, double> diagnostics;
  std::vector<std::string> notes;  ///< human-readable remarks (skipped pairs, choices made)
  /// Covariance of xi in X_true = X exp(xi), (omega, v) order. solve() and solve_poses() give
  /// every method one: ml's own (ceres::Covariance) when the caller gave both sigmas, else the
  /// residual-noise covariance of axxb/solvers/verdict.h (docs/math.md 15) at the answer, in
  /// the noise the residuals show ("estimated_sigma_rotation", "estimated_sigma_translation",
  /// "covariance_model": 0 motion model, 1 pose model). Empty when the information matrix is
  /// singular, and from the per-method functions (park_martin() etc.), which give none.
  std::optional<Matrix6d> covariance;
  /// The checks solve() / solve_poses() held the answer to (axxb/solvers/verdict.h). A returned
  /// answer has verdict.ok() unless SolveOptions::force; empty from the per-method functions
  /// and with SolveOptions::run_verdict false.
  Verdict verdict;
};

/// Degeneracy thresholds: the shared check every method runs first (check_motions) and the
/// translation least squares of Eq. 12 (docs/math.md 13).
struct DegeneracyOptions {
  /// Rotations below this angle (rad) carry no usable rotation axis: axis-based methods skip
  /// them for the rotation estimate (they still enter the translation equations), and when
  /// every motion is below it the data are refused as pure translations.
  double min_rotation_angle = 1e-6;
  /// Expected rotation noise (rad, per motion). The degeneracy check requires the spread of
  /// rotation vectors across directions, sqrt(lambda_2(S)) (see check_motions), to exceed
  /// max(min_rotation_angle, 3 rotation_noise) and 1e-6 sqrt(lambda_1(S)).
  double rotation_noise = 0;
  /// Translation least squares: refuse when the smallest eigenvalue of
  /// sum (I - R_A)^T (I - R_A) is below this fraction of the largest.
  double translation_rank_tolerance = 1e-10;

  /// The first bad field ("min_rotation_angle and rotation_noise must be >= 0"), or nullopt.
  [[nodiscard]] std::optional<std::string> validate() const;
};

/// The iterative methods refined from a closed-form seed (horaud-nonlinear, ml: Ceres).
struct IterativeOptions {
  /// Ceres' iteration limit (ceres::Solver::Options::max_num_iterations).
  int max_iterations = 100;
  /// Initial estimate: the method whose answer seeds the refinement; a closed-form method
  /// (neither kMl nor kHoraudNonlinear: InvalidArgument).
  Method seed_method = Method::kParkMartin;

  /// The first bad field ("seed_method must be a closed-form method, not 'ml'"), or nullopt.
  [[nodiscard]] std::optional<std::string> validate() const;
};

/// ml's noise model and loss (docs/math.md 13 (k)).
struct MlOptions {
  /// Noise model: B_i = X^-1 A_i X exp(eta_i), eta_i ~ N(0, diag(sigma_r^2 I3, sigma_t^2 I3))
  /// (all noise referred to the eye side). The residual log^v(B_i^-1 X^-1 A_i X) is whitened
  /// by these; the returned covariance is in the same units. 0 (the default): not given, so
  /// estimated from the residuals (RMS per component with the degrees-of-freedom correction
  /// n_res / (n_res - p), p = 6, or 12 for the pose model with W): first at the seed, then again
  /// at the answer, re-solving once when the ratio sigma_t / sigma_r moved by more than
  /// kSigmaRatioResolve; reported as "estimated_sigma_rotation" / "estimated_sigma_translation".
  /// A fixed default would be wrong in any other unit or noise level (1e-3 gave a whitened RMS
  /// of 6.05 on data/usda_ds1, a covariance 36 x too small).
  double sigma_rotation = 0;     ///< rad; 0 = estimate
  double sigma_translation = 0;  ///< input units; 0 = estimate
  /// Robust loss on the squared whitened residual norm (axxb/lie/robust_loss.h).
  RobustLoss loss = RobustLoss::kNone;
  /// Scale of the robust loss in whitened units (residual norm at which it departs from L2).
  double loss_scale = 3.0;

  /// The first bad field ("sigma_rotation and sigma_translation must be finite and >= 0 (0:
  /// estimate)", "loss_scale must be positive"), or nullopt.
  [[nodiscard]] std::optional<std::string> validate() const;
};

/// horaud-nonlinear (Eq. 34): weights of the translation and rotation-axis terms. The
/// translation term is divided by the mean |t_A|^2 so that the default 1:1 is unit-free.
struct HoraudNonlinearOptions {
  double lambda_translation = 1.0;
  double lambda_rotation = 1.0;

  /// The first bad field ("the lambdas must be >= 0 and not both 0"), or nullopt.
  [[nodiscard]] std::optional<std::string> validate() const;
};

/// gradient (docs/math.md 13 (l); Ma and Chirikjian's review, Section 3.7).
struct GradientOptions {
  /// alpha of the flow dX/dt = -X hat(alpha grad C(X)) (1 / pseudo-time).
  double rate = 1.0;
  /// Pseudo-time integrated after each arriving pair (OnlineCalibrator::add).
  double horizon = 1.0;
  /// converge() stops when, over one integration segment, X moved less than this (rad and
  /// input units) and |grad C| is below it.
  double tolerance = 1e-12;
  /// converge() gives up (kNotConverged) after this much pseudo-time.
  double max_time = 1e7;
  /// Start of the flow; identity when empty. The flow converges to the X nearest in its basin:
  /// give a rough guess when X's rotation is large.
  std::optional<lie::Se3d> initial_guess;

  /// The first bad field (rate, horizon and max_time must be positive), or nullopt.
  [[nodiscard]] std::optional<std::string> validate() const;
};

/// andreff's observability analysis (docs/math.md 13 (g)).
struct AndreffOptions {
  /// Threshold, relative to their largest possible value 2, on the singular values of the
  /// stacked systems (Eqs. 30-31, divided by sqrt(n)) below which a direction counts as
  /// unobservable. Not below ~1e-7: the singular values come from 9x9 normal equations, whose
  /// rounding floor is sqrt(machine epsilon) ~ 1.5e-8.
  double observability_tolerance = 1e-6;
};

/// Options of solve() and the per-method functions, one nested struct per family of methods
/// (as ceres::Solver::Options). Defaults suit exact and mildly noisy data in metres.
struct SolveOptions {
  DegeneracyOptions degeneracy;             ///< every method
  IterativeOptions iterative;               ///< horaud-nonlinear, ml
  MlOptions ml;                             ///< ml
  HoraudNonlinearOptions horaud_nonlinear;  ///< horaud-nonlinear
  GradientOptions gradient;                 ///< gradient
  AndreffOptions andreff;                   ///< andreff (and observability())

  // --- What solve() / solve_poses() add to the method's answer ---
  /// Estimate the covariance of X (ml: ceres::Covariance with given sigmas; every method: the
  /// residual-noise covariance, which the identifiability checks of the verdict need).
  bool compute_covariance = true;
  /// Return the answer although a check failed (verdict.ok() false) instead of
  /// Error{kNotDetermined, ...} (axxb/solvers/verdict.h, docs/trust.md).
  bool force = false;
  /// false: no verdict at all (HandEyeSolution::verdict empty, nothing refused). Only for
  /// callers that judge the answer themselves and never hand it to a user as is: seeds of the
  /// iterative methods, the fits of the convention hypotheses (one of which is wrong by
  /// design), calibrate's initial estimate (calibrate has its own verdict).
  bool run_verdict = true;
  SolveVerdictOptions verdict;  ///< the limits of the verdict's checks

  /// The first bad field of any family, prefixed with the family ("ml.sigma_rotation and
  /// sigma_translation must be ..."), or nullopt. The methods check the families they read
  /// (InvalidArgument), each in its own words; this is the whole set for a caller's own use.
  [[nodiscard]] std::optional<std::string> validate() const;
};

/// One row of `axxb methods`.
struct MethodInfo {
  Method method;            ///< the method itself
  std::string name;         ///< to_string(method), e.g. "park-martin"
  std::string description;  ///< one line
  std::string paper;        ///< the original paper
  std::string
      section;  ///< section and equations of Ma and Chirikjian's review, e.g. "3.2, Eqs. 10-12"
};

/// Every Method, in the order of the review. Each is implemented and tested.
const std::vector<MethodInfo>& methods();

/// Runs the method, then (unless options.run_verdict is false)
/// gives the answer the residual-noise covariance (motion model: the motions are taken as
/// independent, which motions formed from overlapping poses are not: use solve_poses for pose
/// logs) and the verdict of solve_verdict() (axxb/solvers/verdict.h). Returns the method's own
/// errors, or Error{kNotDetermined, "X is not determined by the data: <failed checks with
/// advice>"} when a check fails and options.force is false. Throws InvalidArgument for
/// A.size() != B.size() or bad options.
[[nodiscard]] Result<HandEyeSolution> solve(Method method, const std::vector<lie::Se3d>& A,
                                            const std::vector<lie::Se3d>& B,
                                            const SolveOptions& options = {});

/// How relative motions are formed from absolute pose logs.
enum class PairMode {
  kConsecutive,  ///< (i, i+1) for i = 0..n-2
  kAll,          ///< every (i, j) with i < j: n(n-1)/2 pairs (correlated noise; use with care)
};

/// Relative motions A_k = P_i^-1 P_j (hand) and B_k = Q_i^-1 Q_j (eye) from absolute poses
/// P_i = T_base_hand and Q_i = T_world_eye taken at the same instants, so that A_k X = X B_k.
/// Throws InvalidArgument when P.size() != Q.size().
struct MotionPairs {
  std::vector<lie::Se3d> A, B;
};
MotionPairs relative_motions(const std::vector<lie::Se3d>& P, const std::vector<lie::Se3d>& Q,
                             PairMode mode = PairMode::kConsecutive);

/// Solves from absolute poses P_i = T_base_hand and Q_i = T_world_eye taken at the same
/// instants: the motions of mode (relative_motions) go to solve(method, ...), except
///  * Method::kParkMartin with PairMode::kAll, computed without forming the n(n-1)/2 motions (the
///    rotation sums in O(n^2) from per-pose quaternions, the translation normal equations of
///    Eq. 12 in O(n) by prefix sums); equal to the motion path to rounding;
///  * Method::kMl, which maximizes the likelihood of the poses themselves: Q_i = W P_i X
///  exp(eta_i),
///    eta_i ~ N(0, diag(sigma_rotation^2 I3, sigma_translation^2 I3)), over X and the nuisance
///    W = T_world_base (Ceres), seeded by iterative.seed_method on the motions of mode; the
///    covariance is that of X with W marginalized. This is the exact model of pose noise, which the
///    motion model of solve(Method::kMl) (independent noise per motion) only approximates.
/// Diagnostics "rotation_residual_rms" / "translation_residual_rms" are over the pairs of mode;
/// ml adds "pose_rotation_residual_rms" (rad) and "pose_translation_residual_rms".
/// The covariance is always that of the pose model (W estimated at X and marginalized;
/// "covariance_model" = 1): the n(n-1)/2 pairs of PairMode::kAll, and even consecutive pairs,
/// share pose noise, so a motion-model covariance would pretend they are independent. The
/// verdict is solve_poses_verdict() (the motion checks plus the conventions check).
/// Throws and returns as solve().
[[nodiscard]] Result<HandEyeSolution> solve_poses(Method method, const std::vector<lie::Se3d>& P,
                                                  const std::vector<lie::Se3d>& Q,
                                                  PairMode mode = PairMode::kConsecutive,
                                                  const SolveOptions& options = {});

/// What the shared degeneracy check saw. S = (1/n) sum_i alpha_i alpha_i^T with
/// alpha_i = log^v(R_A_i) (hand frame); lambda_1 >= lambda_2 >= lambda_3 its eigenvalues.
struct MotionCheck {
  Eigen::Vector3d rms_angle_along;  ///< sqrt(lambda_k): RMS rotation angle along each direction
  Eigen::Vector3d dominant_axis;    ///< eigenvector of lambda_1 (the common axis when parallel)
  double max_angle = 0;             ///< max_i |alpha_i| (rad)
  int rotating_motions = 0;         ///< motions with angle >= min_rotation_angle
};

/// The one degeneracy check every method runs first (see the file comment):
///  * n < 2: kTooFewSamples;
///  * max angle < degeneracy.min_rotation_angle: kDegenerateMotion, pure translations;
///  * sqrt(lambda_1) below the threshold: kDegenerateMotion, too little rotation;
///  * sqrt(lambda_2) below max(threshold, 1e-6 sqrt(lambda_1)): kDegenerateMotion, parallel
///    axes (R_X about the common axis and t_X along it unobservable);
/// threshold = max(degeneracy.min_rotation_angle, 3 degeneracy.rotation_noise). Throws
/// InvalidArgument when
/// A.size() != B.size().
[[nodiscard]] Result<MotionCheck> check_motions(const std::vector<lie::Se3d>& A,
                                                const std::vector<lie::Se3d>& B,
                                                const SolveOptions& options = {});

/// Translation of X given R_X: least squares of the stacked Eq. 12 / Eq. 31,
/// (I - R_A_i) t_X = t_A_i - R_X t_B_i, through its 3x3 normal equations. Returns
/// kDegenerateMotion when sum (I - R_A)^T (I - R_A) is rank deficient (parallel axes: t_X
/// along the axis is unobservable).
[[nodiscard]] Result<Eigen::Vector3d> translation_least_squares(const std::vector<lie::Se3d>& A,
                                                                const std::vector<lie::Se3d>& B,
                                                                const Eigen::Matrix3d& R_X,
                                                                const SolveOptions& options = {});

// --- One function per method. Each runs the preamble solve() runs (the same refusals): A and
// B paired one to one, the method's own option checks, then check_motions; and fills diagnostics
// "rotation_residual_rms" = sqrt(mean |log^v(R_A R_X R_B^T R_X^T)|^2) (rad) and
// "translation_residual_rms" = sqrt(mean |R_A t_X + t_A - R_X t_B - t_X|^2). ---

/// Shiu and Ahmad 1989 (docs/math.md 13 (a); Ma and Chirikjian's review, Section 3.1, Eqs. 5-9).
/// For each pair, R_X = Rot(n_A, beta) R_p with R_p the rotation taking n_B to n_A (Eq. 5), linear
/// in (cos beta, sin beta). Equating the families gives linear equations (Eq. 8: the paper's 9x4
/// system for two motions). For any number of motions axxb solves them jointly with a common R_bar
/// = R_X (no reference motion), min sum_i w_i |R_i(c_i, s_i) - R_bar|_F^2, w_i = 2 (1 - cos
/// theta_i), eliminating (c_i, s_i) exactly (9x9 normal equations, O(n)); for two motions this is
/// the least squares of Eq. 8. R_X = SO(3) projection of R_bar; t_X from Eq. 9. Minimal case: 2
/// motions, non-parallel axes.
[[nodiscard]] Result<HandEyeSolution> shiu_ahmad(const std::vector<lie::Se3d>& A,
                                                 const std::vector<lie::Se3d>& B,
                                                 const SolveOptions& options = {});

/// Park and Martin 1994 (docs/math.md 13 (b); Ma and Chirikjian's review, Section 3.2, Eqs. 10-12):
/// M = sum_i beta_i alpha_i^T, alpha = log^v R_A, beta = log^v R_B; R_X = (M^T M)^-1/2 M^T (Eq.
/// 11), computed as the SVD polar factor of M^T (equal when M is non-singular with det > 0; also
/// defined for 2 motions, where M has rank 2, which makes Eq. 10's two-pair closed form a special
/// case); t_X from Eq. 12. O(n), no heap allocation per motion.
[[nodiscard]] Result<HandEyeSolution> park_martin(const std::vector<lie::Se3d>& A,
                                                  const std::vector<lie::Se3d>& B,
                                                  const SolveOptions& options = {});

/// Chou and Kamel 1991 (docs/math.md 13 (c); Ma and Chirikjian's review, Section 3.3.1, Eqs.
/// 13-17). Per pair, q_A q_X = q_X q_B is E q_X = 0 with E = sin(theta/2) E_0 (Eq. 15); the null
/// space of E_0 is spanned by V_2 (two right singular vectors, Eq. 16). q_X is the unit vector
/// closest to every span(V_2,i): the smallest eigenvector of sum_i (I - V_2,i V_2,i^T) (for two
/// pairs: the intersection of the two planes, the paper's solution). t_X: per pair Eq. 17's line of
/// solutions t = t_p,i + z n_A,i with t_p,i = (1/2)(I - n n^T + cot(theta/2) hat(n)) (t_A - R_X
/// t_B) (the pseudo-inverse of I - R_A); t_X is the point closest to all lines.
[[nodiscard]] Result<HandEyeSolution> chou_kamel(const std::vector<lie::Se3d>& A,
                                                 const std::vector<lie::Se3d>& B,
                                                 const SolveOptions& options = {});

/// Horaud and Dornaika 1995, linear form (docs/math.md 13 (d); Ma and Chirikjian's review,
/// Section 3.3.2, Eqs. 18-20): q_X is the unit eigenvector of the smallest eigenvalue of K = sum_i
/// Q_i^T Q_i, Q_i = L(n_A,i) - R(n_B,i) (quaternion multiplication matrices of the pure axis
/// quaternions, so Q_i q = n_A q - q n_B); t_X from Eq. 12.
[[nodiscard]] Result<HandEyeSolution> horaud_dornaika(const std::vector<lie::Se3d>& A,
                                                      const std::vector<lie::Se3d>& B,
                                                      const SolveOptions& options = {});

/// Tsai and Lenz 1989 (ref. [1] of Ma and Chirikjian's review, OpenCV's default). Modified
/// Rodrigues vectors P = 2 sin(theta/2) n; hat(P_A + P_B) g = P_B - P_A in least squares for the
/// Cayley vector g = tan(theta_X/2) n_X, R_X = ((1 - g.g) I + 2 g g^T + 2 hat(g)) / (1 + g.g); t_X
/// from Eq. 12. The Cayley vector degrades as theta_X -> pi, so when the first solve gives theta_X
/// > 90 deg the system is solved again in an eye frame rotated by that estimate (X' = X S near the
/// identity; diagnostic "frame_conditioned" = 1); see tsai_lenz.cc.
[[nodiscard]] Result<HandEyeSolution> tsai_lenz(const std::vector<lie::Se3d>& A,
                                                const std::vector<lie::Se3d>& B,
                                                const SolveOptions& options = {});

/// Daniilidis 1999 (docs/math.md 13 (f); Ma and Chirikjian's review, Section 3.4, Eqs. 21-28). Each
/// pair's unit dual quaternions a, b (signs aligned so that the real scalar parts agree, w >= 0,
/// which keeps Eq. 26 valid for rotations beyond 120 deg) gives S_i (6x8, Eq. 26); T stacks them
/// (Eq. 27); (q; q') = l1 v7 + l2 v8 (Eq. 28) with l1, l2 from the paper's quadratic: q^T q' = 0
/// fixes l1/l2 (two roots), the root maximizing |q| is taken, and |q| = 1 fixes the scale.
/// Diagnostics "singular_value_6", "singular_value_7" (the gap that makes the null space
/// 2-dimensional).
[[nodiscard]] Result<HandEyeSolution> daniilidis(const std::vector<lie::Se3d>& A,
                                                 const std::vector<lie::Se3d>& B,
                                                 const SolveOptions& options = {});

/// Which parts of X a set of motions determines, from the singular values of the stacked
/// Kronecker systems of Andreff et al. 2001 (docs/math.md 13 (g); Ma and Chirikjian's review,
/// Section 3.5, Eqs. 30-31).
struct Observability {
  /// Singular values of the stacked 9n x 9 matrix of Eq. 30, ascending, divided by sqrt(n).
  Eigen::Matrix<double, 9, 1> rotation_singular_values;
  /// Dimension of its null space (1: R_X determined; 3: one rotation axis, R_X free about it;
  /// 9: pure translations, the rotation equations say nothing).
  int rotation_nullity = 0;
  /// Rotational degrees of freedom of X left free by the rotation equations (0, 1 or 3).
  int rotation_free_dof = 0;
  /// For pure translations: rank of the translations t_B (>= 2 determines R_X from
  /// t_A = R_X t_B, Andreff's "three independent translations").
  int translation_direction_rank = 0;
  /// Singular values of the stacked 3n x 3 matrix (I - R_A_i) of Eq. 31, ascending, / sqrt(n).
  Eigen::Vector3d translation_singular_values;
  /// Rank of that matrix: how many directions of t_X the motions determine.
  int translation_rank = 0;
  /// Unit directions (hand frame) along which t_X is not determined.
  std::vector<Eigen::Vector3d> translation_free_directions;
  /// Unit axis (hand frame) about which R_X is not determined (when rotation_free_dof == 1).
  std::optional<Eigen::Vector3d> rotation_free_axis;
  /// A sentence per finding, e.g. "t_X along (0, 0, 1) (hand frame) is not determined".
  std::vector<std::string> summary;
};

/// Observability analysis of Andreff et al. (docs/math.md 13 (g); Ma and Chirikjian's review,
/// Section 3.5 and 4.1): never fails (works on degenerate data, which is its purpose). A direction
/// counts as determined when its singular value exceeds andreff.observability_tolerance times the
/// largest possible (2 for Eq. 30, 2 for Eq. 31) and sqrt of the noise floor 3
/// degeneracy.rotation_noise. Throws InvalidArgument on an empty set or A.size() != B.size().
Observability observability(const std::vector<lie::Se3d>& A, const std::vector<lie::Se3d>& B,
                            const SolveOptions& options = {});

/// Andreff, Horaud and Espiau 2001 (docs/math.md 13 (g); Ma and Chirikjian's review, Section 3.5,
/// Eqs. 29-33). vec(R_X) (column stacking) is the null vector of the stacked I9 - R_B (x) R_A (Eq.
/// 30, smallest eigenvector of the 9x9 normal matrix); its 3x3 reshape is orthogonalized (Eq. 32,
/// SVD polar factor) and its sign fixed so that det = +1 (Eq. 33); t_X from Eq. 31. Diagnostics
/// include the observability analysis
/// ("observability.rotation_nullity", "observability.translation_rank", ...); on degenerate
/// data the Error message carries the analysis's summary.
[[nodiscard]] Result<HandEyeSolution> andreff(const std::vector<lie::Se3d>& A,
                                              const std::vector<lie::Se3d>& B,
                                              const SolveOptions& options = {});

/// Horaud and Dornaika 1995, simultaneous form (docs/math.md 13 (h); Ma and Chirikjian's review,
/// Section 3.6.1, Eq. 34), with Ceres: minimizes lambda_t / L^2 sum |R_X t_B - (R_A - I) t_X -
/// t_A|^2 + lambda_r sum |n_A - R_X n_B|^2 (L^2 = mean |t_A|^2) over (q_X, t_X), starting from
/// iterative.seed_method. The unit-norm penalty lambda_3 (1 - q^T q)^2 of Eq. 34 is replaced by
/// ceres::EigenQuaternionManifold, its lambda_3 -> infinity limit (|q| = 1 exactly). Returns
/// kNotConverged / kSolverFailure.
[[nodiscard]] Result<HandEyeSolution> horaud_nonlinear(const std::vector<lie::Se3d>& A,
                                                       const std::vector<lie::Se3d>& B,
                                                       const SolveOptions& options = {});

// --- The global methods (Ma and Chirikjian's review, Sections 3.6.2-3.6.3): no initial guess.
// Both measure translations in units of the RMS motion translation L (diagnostic
// "length_scale") and solve with CSDP, serialized across threads (CSDP is not re-entrant). ---

/// Heller, Henrion and Pajdla 2014 (docs/math.md 13 (i); Ma and Chirikjian's review, Section 3.6.2,
/// Eqs. 35-36): the global minimizer of (1/n) sum_i |R_A R_X - R_X R_B|_F^2 + |R_A t_X + t_A - R_X
/// t_B - t_X|^2 / L^2 over SE(3) (Eq. 35's |A X - X B|_F^2 with translations in units of L),
/// without initial guess: t_X eliminated in closed form, then the order-1 (Shor) SDP relaxation in
/// Y ~ (vec R, 1)(vec R, 1)^T with R^T R = I, R R^T = I and right-handedness, solved by CSDP; R_X
/// from Y's leading eigenvector (SO(3) projection, then Newton on the same cost), t_X from Eq. 12.
/// Diagnostics: "cost", "sdp_primal_objective", "sdp_dual_objective" (a lower bound on the global
/// minimum), "sdp_relative_gap", "eigenvalue_1", "eigenvalue_2", "rank_ratio" (lambda_2 /
/// lambda_1), "relaxation_tight" (rank_ratio <= 1e-5; always 1 in a returned solution),
/// "optimality_gap_bound" (cost - lower bound), "length_scale", "newton_iterations",
/// "newton_rotation_change" (rad). Relaxation not tight: refused, kAmbiguous when the rounded X
/// attains the lower bound (several global minimizers), kSolverFailure otherwise.
[[nodiscard]] Result<HandEyeSolution> heller_global(const std::vector<lie::Se3d>& A,
                                                    const std::vector<lie::Se3d>& B,
                                                    const SolveOptions& options = {});

/// Zhao 2011 (docs/math.md 13 (j); Ma and Chirikjian's review, Section 3.6.3, Eq. 40): min delta
/// s.t. |C_i x - d_i| <= delta, x = (vec R_X, t_X), with C_i, d_i of Eq. 29 (lie::kronecker_system,
/// translations / L), as an SOCP (one 13x13 arrow LMI per pair) solved by CSDP; R_X = SO(3)
/// projection of vec R (Eq. 32), then t_X re-solved by the same L-infinity criterion for that R_X.
/// The scale of vec R is fixed only by the translation rows: refused (kDegenerateMotion) when the
/// SOCP shrinks |vec R| / sqrt(3) below 0.5. Diagnostics: "delta" (optimum of Eq. 40, a lower bound
/// on the max residual of any X), "delta_final" (max residual at the returned X), "duality_gap",
/// "translation_duality_gap", "primal_objective", "dual_objective", "rotation_scale",
/// "length_scale".
[[nodiscard]] Result<HandEyeSolution> zhao_linf(const std::vector<lie::Se3d>& A,
                                                const std::vector<lie::Se3d>& B,
                                                const SolveOptions& options = {});

/// Maximum-likelihood X on SE(3) with Ceres: minimizes sum_i rho(|W r_i|^2) with
/// r_i = log^v(B_i^-1 X^-1 A_i X) (in (omega, v)), W = diag(1/sigma_r I3, 1/sigma_t I3), over
/// X with the right-perturbation manifold X exp(xi), seeded by iterative.seed_method. Covariance of
/// xi from ceres::Covariance (valid when the sigmas are the true noise and loss is kNone).
/// Diagnostics "initial_cost", "final_cost", "iterations", "whitened_rms" (~1 when the sigmas
/// fit). Returns kNotConverged / kSolverFailure.
[[nodiscard]] Result<HandEyeSolution> ml(const std::vector<lie::Se3d>& A,
                                         const std::vector<lie::Se3d>& B,
                                         const SolveOptions& options = {});

/// Ackerman et al.'s online gradient descent on SE(3) (docs/math.md 13 (l); Ma and Chirikjian's
/// review, Section 3.7, Eqs. 42-46) as a gradient flow integrated with SUNDIALS CVODE. Cost C(X) =
/// (1/n) sum_i |A_i X - X B_i|_F^2 (4x4 Frobenius; the review's Eq. 46 writes the unsquared norm,
/// which is not differentiable at the solution, so the squared form of the paper's implementation
/// is used). Its right Lie gradient (Eq. 43) is grad_omega = 4 vee(skew(G_3x3)), grad_v = 2 G_(0:3,
/// 3) with G = (1/n) sum_i [(A_i X)^T D_i - X^T D_i B_i^T], D_i = A_i X - X B_i. The flow dX/dt =
/// -X hat(alpha grad C(X)) (Eq. 45, the continuous limit of the update Eq. 44) is integrated in the
/// chart X = X_0 exp(xi), dxi/dt = J_r^-1(xi) (-alpha grad C), with X_0 re-anchored after every
/// segment. C is a quadratic form in vec(X), so the pairs are kept as one 16x16 matrix and each
/// add() costs O(1) memory and time. Pairs are used one at a time in order: after pair k arrives
/// the flow runs for gradient.horizon over pairs 1..k (the online behaviour). Not convex: the
/// result is the minimum in the basin of the start. Measured from the identity: exact (<= 1e-15)
/// for 30 of 30 random X (angles up to 2.95 rad) with 12 motions spanning 0.01-3 rad; wrong minima
/// for minimal 2-motion sets and for sets whose every rotation exceeds 120 deg, so give
/// initial_guess there (e.g. a closed-form answer). Rotations of ~1e-3 rad make the flow slow
/// (curvature ~ theta^2): converge() may then report kNotConverged.
class OnlineCalibrator {
 public:
  /// Starts at options.initial_guess (identity when empty). Throws InvalidArgument for a
  /// non-positive gradient.rate, gradient.horizon or gradient.max_time.
  explicit OnlineCalibrator(const SolveOptions& options = {});

  /// Appends the pair (A, B), then integrates the flow for gradient.horizon with the cost of
  /// all pairs so far. Returns the new X, or kSolverFailure when CVODE fails.
  [[nodiscard]] Result<lie::Se3d> add(const lie::Se3d& A, const lie::Se3d& B);

  /// Integrates with the current pairs in segments of doubling length until the convergence
  /// test of SolveOptions::gradient.tolerance holds. kNotConverged after gradient.max_time,
  /// kTooFewSamples with no pairs, kSolverFailure when CVODE fails.
  [[nodiscard]] Result<lie::Se3d> converge();

  const lie::Se3d& X() const { return X_; }
  /// Number of pairs received.
  std::size_t size() const { return n_; }
  /// Pseudo-time integrated so far.
  double time() const { return time_; }
  /// |grad C(X)| at the current X (0 with no pairs).
  double gradient_norm() const;
  /// C(X) at the current X (0 with no pairs).
  double cost() const;

 private:
  Result<double> integrate(double duration);  // returns |log(X_before^-1 X_after)|

  SolveOptions options_;
  lie::Se3d X_;
  /// C(X) = vec(X)^T Q vec(X) / n: the pairs enter only through this 16x16 matrix.
  Eigen::Matrix<double, 16, 16> Q_;
  std::size_t n_ = 0;
  double time_ = 0;
};

/// The gradient method in batch form: check_motions, then OnlineCalibrator::add for every pair
/// in order, then converge(). Diagnostics "pseudo_time", "gradient_norm", "cost".
[[nodiscard]] Result<HandEyeSolution> gradient(const std::vector<lie::Se3d>& A,
                                               const std::vector<lie::Se3d>& B,
                                               const SolveOptions& options = {});

}  // namespace axxb::solvers
