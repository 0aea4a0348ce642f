// `axxb solve`: X = T_hand_eye from motions, with correspondence (review 3.1-3.6, one method per
// --method) or without it (--unordered: the Batch method, review 3.8 / docs/math.md 4).
//
// Inputs, one of:
//   --a A --b B      relative motions A_i (hand, T_h1_h2) and B_i (eye, T_c1_c2), one per line;
//                    row i of A pairs with row i of B, unless --unordered (then the sets are
//                    unordered and their sizes may differ);
//   --hand P --eye Q absolute poses P_i = T_base_hand and Q_i = T_world_eye taken at the same
//                    instants (row i with row i); motions are formed by --pairs (for
//                    consecutive and all through solvers::solve_poses, where ml fits the pose
//                    model Q_i = W P_i X exp(eta_i) and W is estimated as well). With
//                    --unordered, each log gives its own consecutive motions and no pairing is
//                    used.
#include <memory>

#include "axxb/batch/batch.h"
#include "axxb/invariants/selection.h"
#include "axxb/io/setup.h"
#include "axxb/lie/robust_loss.h"
#include "axxb/report/json_values.h"
#include "axxb/solvers/solvers.h"
#include "axxb/solvers/units.h"
#include "axxb/stats/mean.h"
#include "commands.h"
#include "common.h"
#include "conventions_cli.h"
#include "option_limits.h"
#include "progress.h"

namespace axxb::cli {
namespace {

struct SolveCliOptions {
  PoseInput a, b, hand, eye;
  std::string method;
  std::string pairs = "auto";
  std::string out;
  bool unordered = false;
  bool force = false;
  bool refine = false;
  bool smooth_weights = false;
  std::vector<double> noise_a, noise_b;  // (sigma_rot rad, sigma_trans length)
  std::vector<double> sigma;             // ml noise model (sigma_rot, sigma_trans)
  double hand_scale = 1, eye_scale = 1;  // --hand-scale / --eye-scale: length unit conversion
  std::string loss = "none";
  std::size_t vq_clusters = 12;
  std::string conventions = "check";  // --conventions off|check|auto (--hand/--eye pairs)
  std::string setup = "eye-in-hand";  // --setup (axxb/io/setup.h); --hand/--eye only
};

// --pairs auto (the default): every pair (i < j), the most information the poses hold (on
// data/usda_ds1 consecutive pairs land 1.3 deg / 62 mm from the reference, all pairs within
// 0.6 deg / 28 mm), as long as the cost allows:
//  * methods that form the motions: at most kAutoMaxMotions of them (~300 bytes each: 6 MB,
//    and the slowest closed-form method, andreff, takes well under a second on them);
//  * park-martin and ml never form them (solvers::solve_poses: O(n) memory, O(n^2) time in
//    quaternion products): all pairs up to kAutoMaxPosePairs (n ~ 5000 poses, ~0.1 s).
// Beyond the limit: windowed pairs (i, j), 0 < j - i <= K, K the largest window that keeps at
// most kAutoMaxMotions motions (at least consecutive pairs).
constexpr double kAutoMaxMotions = 2e4;
constexpr double kAutoMaxPosePairs = 1.25e7;

double all_pair_count(std::size_t n) {
  return 0.5 * static_cast<double>(n) * (static_cast<double>(n) - 1);
}

// The --pairs mode --pairs auto stands for on n poses: "all" or "window".
std::string resolve_auto_pairs(std::size_t n, const std::string& method) {
  const std::optional<solvers::Method> m = solvers::parse_method(method);
  const bool pose_path = m == solvers::Method::kParkMartin || m == solvers::Method::kMl;
  return all_pair_count(n) <= (pose_path ? kAutoMaxPosePairs : kAutoMaxMotions) ? "all" : "window";
}

// Window K of --pairs auto beyond its limit: the largest K with sum_{d=1..K} (n - d) motions at
// most kAutoMaxMotions, and at least 1.
std::size_t auto_window(std::size_t n) {
  std::size_t K = 1, count = n - 1;
  while (K + 1 < n && static_cast<double>(count + (n - K - 1)) <= kAutoMaxMotions) {
    ++K;
    count += n - K;
  }
  return K;
}

Matrix6d isotropic_noise(const std::vector<double>& s) {
  Vector6d d;
  d << s[0] * s[0], s[0] * s[0], s[0] * s[0], s[1] * s[1], s[1] * s[1], s[1] * s[1];
  return d.asDiagonal();
}

// Motions from paired absolute logs. "selected" keeps the pairs (i < j) whose hand motion has a
// well-conditioned angle (review 4.1: away from 0 and pi; the solvers' own degeneracy check then
// enforces non-parallel axes globally); "vq" applies Schmidt et al.'s vector quantization to them.
solvers::MotionPairs motions_from_logs(const std::vector<lie::Se3d>& P,
                                       const std::vector<lie::Se3d>& Q, const SolveCliOptions& o) {
  if (o.pairs == "consecutive")
    return solvers::relative_motions(P, Q, solvers::PairMode::kConsecutive);
  if (o.pairs == "window") {
    solvers::MotionPairs w;
    const std::size_t K = auto_window(P.size());
    for (std::size_t i = 0; i < P.size(); ++i) {
      for (std::size_t j = i + 1; j < P.size() && j - i <= K; ++j) {
        w.A.push_back(P[i].inverse() * P[j]);
        w.B.push_back(Q[i].inverse() * Q[j]);
      }
    }
    return w;
  }
  solvers::MotionPairs all = solvers::relative_motions(P, Q, solvers::PairMode::kAll);
  if (o.pairs == "all") return all;
  solvers::MotionPairs kept;
  for (std::size_t k = 0; k < all.A.size(); ++k) {
    if (invariants::well_conditioned(all.A[k])) {
      kept.A.push_back(all.A[k]);
      kept.B.push_back(all.B[k]);
    }
  }
  if (o.pairs == "selected") return kept;
  invariants::VectorQuantizationOptions vq;
  vq.clusters = o.vq_clusters;
  const std::vector<std::size_t> idx =
      unwrap(invariants::select_vector_quantization(kept.A, vq), "--pairs vq");
  solvers::MotionPairs sel;
  for (std::size_t k : idx) {
    sel.A.push_back(kept.A[k]);
    sel.B.push_back(kept.B[k]);
  }
  return sel;
}

Json batch_diagnostics_json(const batch::BatchDiagnostics& d) {
  Json j;
  j["algorithm"] = batch::to_string(d.method_used);
  j["translation_frame"] = batch::to_string(d.translation_frame_used);
  j["n_A"] = d.n_A;
  j["n_B"] = d.n_B;
  j["mean_iterations_A"] = d.mean_iterations_A;
  j["mean_iterations_B"] = d.mean_iterations_B;
  j["eigenvalues_A"] = vector_json(d.eigenvalues_A);
  j["eigenvalues_B"] = vector_json(d.eigenvalues_B);
  j["relative_gaps_A"] = vector_json(d.relative_gaps_A);
  j["relative_gaps_B"] = vector_json(d.relative_gaps_B);
  j["mean_angle_A"] = d.mean_angle_A;
  j["mean_angle_B"] = d.mean_angle_B;
  j["pitch_A"] = d.pitch_A;
  j["pitch_B"] = d.pitch_B;
  j["length_scale"] = d.length_scale;
  j["candidate_margin"] = d.candidate_margin;
  Json costs = Json::array();
  for (const batch::BatchCandidate& c : d.candidates) costs.push_back(c.cost);
  j["candidate_costs"] = costs;
  j["predicted_rotation_error_c"] = d.predicted_error_c;
  j["predicted_rotation_error_d"] = d.predicted_error_d;
  j["predicted_rotation_error_bound_c"] = d.predicted_error_bound_c;
  j["predicted_rotation_error_bound_d"] = d.predicted_error_bound_d;
  j["anisotropy_c"] = d.anisotropy_c;
  j["anisotropy_d"] = d.anisotropy_d;
  j["mean_noise_variance"] = d.mean_noise_variance;
  j["mean_noise_variance_bound"] = d.mean_noise_variance_bound;
  j["sampling_variance"] = d.sampling_variance;
  if (d.cross_check_angle >= 0) j["cross_check_angle"] = d.cross_check_angle;
  j["mean_residual_rotation"] = d.mean_residual_rotation;
  j["mean_residual_translation"] = d.mean_residual_translation;
  j["covariance_residual"] = d.covariance_residual;
  j["forced"] = d.forced;
  if (d.forced) j["forced_reason"] = d.forced_reason;
  j["refined"] = d.refined;
  Json w = Json::array();
  for (const std::string& s : d.warnings) w.push_back(s);
  j["warnings"] = w;
  return j;
}

// Options that apply to one input mode only, refused (exit 2) in the others rather than ignored;
// and the two-number options, whose first number is an angle.
void check_option_use(const SolveCliOptions& o, const CLI::App* sub, bool motions) {
  auto given = [sub](const char* name) { return sub->get_option(name)->count() > 0; };
  if (given("--pairs") && (motions || o.unordered)) {
    throw InvalidArgument(motions ? "--pairs applies to --hand/--eye; --a/--b are paired by row"
                                  : "--pairs applies to paired logs; --unordered uses none");
  }
  if (given("--setup") && (motions)) {
    throw InvalidArgument("--setup applies to --hand/--eye; --a/--b are motions already");
  }
  if (given("--vq-clusters") && o.pairs != "vq") {
    throw InvalidArgument("--vq-clusters applies only with --pairs vq");
  }
  using Named = std::pair<const char*, const std::vector<double>*>;
  const Named two_numbers[] = {
      {"--noise-a", &o.noise_a}, {"--noise-b", &o.noise_b}, {"--sigma", &o.sigma}};
  for (const auto& [name, v] : two_numbers) {
    if (v->empty()) continue;
    const std::string what = name;
    if (what == "--sigma") {
      require_positive_up_to((*v)[0], limits::kMaxRotationSigma, what + " sigma_rot");
      require_positive_up_to((*v)[1], limits::kMaxTranslationSigma, what + " sigma_trans");
    } else {
      require_in_range((*v)[0], 0, limits::kMaxRotationSigma, what + " sigma_rot");
      require_in_range((*v)[1], 0, limits::kMaxTranslationSigma, what + " sigma_trans");
    }
  }
}

// Refuses (exit 2) paired logs whose --pairs mode would form more than limits::kMaxMotionPairs
// motions (park-martin on all pairs never forms them: solvers::solve_poses).
void check_pair_count(std::size_t n, const SolveCliOptions& o, const std::string& method) {
  const std::optional<solvers::Method> m = solvers::parse_method(method);
  if (o.pairs == "consecutive" || o.pairs == "window" ||
      (o.pairs == "all" && (m == solvers::Method::kParkMartin || m == solvers::Method::kMl)))
    return;
  const double pairs = 0.5 * static_cast<double>(n) * (static_cast<double>(n) - 1);
  if (pairs > limits::kMaxMotionPairs) {
    throw InvalidArgument("--pairs " + o.pairs + " on " + std::to_string(n) + " poses forms " +
                          std::to_string(static_cast<long long>(pairs)) + " motions (at most " +
                          std::to_string(static_cast<long long>(limits::kMaxMotionPairs)) +
                          "); use --pairs consecutive or fewer poses");
  }
}

// The result with "W" = T_world_base, the group mean of Q_k X^-1 P_k^-1 over the paired poses
// (the constant on the other side of Q = W P X). Omitted, with a warning, when the W_k are too
// spread for a unique mean (then X does not fit the poses anyway).
Json with_target(Json j, const std::vector<lie::Se3d>& P, const std::vector<lie::Se3d>& Q) {
  const lie::Se3d Xi = pose_from_json(j["X"]).inverse();
  std::vector<lie::Se3d> Ws;
  for (std::size_t k = 0; k < P.size(); ++k) Ws.push_back(Q[k] * Xi * P[k].inverse());
  Result<stats::MeanResult> W = stats::mean_and_covariance(Ws);
  if (W.ok()) {
    j["W"] = pose_json(W->mean);
  } else {
    warn("W = T_world_base not reported: " + W.error().message);
  }
  return j;
}

// --hand-scale / --eye-scale: every translation of the log times s (a length unit conversion,
// which the units check of the verdict offers when the logs' screw slides disagree).
void scale_translations(std::vector<lie::Se3d>* H, double s) {
  if (s == 1) return;
  for (lie::Se3d& h : *H) h = lie::Se3d(h.so3(), s * h.translation());
}

// The solver's answer as JSON, its verdict included. A failed verdict reached here only with
// --force (the library refused otherwise): each failed check is printed as a warning.
Json solution_json(const solvers::HandEyeSolution& s, std::size_t n_pairs) {
  for (const Check& k : s.verdict.checks) {
    if (!k.ok)
      warn((k.warning ? "" : "--force: ") + k.name + ": " + k.message + " (" + k.advice + ")");
  }
  Json j;
  j["X"] = pose_json(s.X);
  j["method"] = s.method;
  j["n_pairs"] = n_pairs;
  if (s.covariance) j["covariance"] = matrix_json(*s.covariance);
  Json d;
  for (const auto& [key, value] : s.diagnostics) d[key] = value;
  Json notes = Json::array();
  for (const std::string& n : s.notes) notes.push_back(n);
  d["notes"] = notes;
  j["diagnostics"] = d;
  j["verdict"] = report::verdict_json(s.verdict);
  return j;
}

// The input mode (--a/--b motions or --hand/--eye logs, exactly one of them, complete) and the
// method, which --unordered and batch must agree on. Returns the method; *motions: --a/--b.
std::string check_input_mode(const SolveCliOptions& o, const CLI::App* sub, bool* motions) {
  check_files(
      {{"--a", o.a.path}, {"--b", o.b.path}, {"--hand", o.hand.path}, {"--eye", o.eye.path}},
      {{"--out", o.out}});
  *motions = !o.a.path.empty() || !o.b.path.empty();
  const bool logs = !o.hand.path.empty() || !o.eye.path.empty();
  if (*motions == logs || (*motions && (o.a.path.empty() || o.b.path.empty())) ||
      (logs && (o.hand.path.empty() || o.eye.path.empty()))) {
    throw InvalidArgument(
        "give either --a and --b (relative motions) or --hand and --eye (absolute poses)");
  }
  check_option_use(o, sub, *motions);
  const std::string method = !o.method.empty() ? o.method : (o.unordered ? "batch" : "park-martin");
  if (o.unordered != (method == "batch")) {
    throw InvalidArgument(
        o.unordered ? "--unordered sets have no correspondence: only --method batch applies"
                    : "--method batch solves unordered sets: add --unordered");
  }
  // Only ml's residuals are whitened, which the loss's scale (in sigmas) needs; refused rather
  // than ignored by the other methods.
  if (sub->get_option("--loss")->count() > 0 && method != "ml") {
    throw InvalidArgument("--loss applies to --method ml (whitened residuals); " + method +
                          " has no robust loss");
  }
  return method;
}

// What the solver gets. Paired absolute poses with --pairs consecutive|all go to
// solvers::solve_poses as Pc, Qc (ml then uses the pose model, park-martin on all pairs never
// forms them); other inputs to solve() or solve_batch() as motions A, B.
struct SolveInputs {
  std::vector<lie::Se3d> A, B;
  std::vector<lie::Se3d> Pc, Qc;
  bool from_poses = false;
  std::size_t n_pairs = 0;
  std::string pairs;  // --pairs auto resolved on the paired logs
  Json conventions;   // the convention check of paired absolute poses (conventions_cli.h)
};

// --a/--b: the motions as given, row i with row i unless --unordered.
void read_motion_files(const SolveCliOptions& o, SolveInputs* in) {
  in->A = read_poses(o.a).poses;
  in->B = read_poses(o.b).poses;
  scale_translations(&in->A, o.hand_scale);
  scale_translations(&in->B, o.eye_scale);
  if (!o.unordered && in->A.size() != in->B.size()) {
    throw InvalidArgument(
        o.a.path + " has " + std::to_string(in->A.size()) + " motions but " + o.b.path + " has " +
        std::to_string(in->B.size()) +
        " (row i pairs with row i; use --unordered for sets without correspondence)");
  }
}

// --hand/--eye: each log's consecutive motions with --unordered; otherwise the paired poses,
// their conventions checked, and the motions of the resolved --pairs mode (or the poses
// themselves for solve_poses).
void read_pose_logs(const SolveCliOptions& o, io::Setup setup, const std::string& method,
                    SolveInputs* in) {
  io::PoseLog P = read_poses(o.hand, 2);
  io::PoseLog Q = read_poses(o.eye, 2);
  scale_translations(&P.poses, o.hand_scale);
  scale_translations(&Q.poses, o.eye_scale);
  io::hand_log_for_solver(setup, &P.poses);  // eye-to-hand: T_gripper_base (io/setup.h)
  if (o.unordered) {
    for (std::size_t i = 0; i + 1 < P.poses.size(); ++i)
      in->A.push_back(P.poses[i].inverse() * P.poses[i + 1]);
    for (std::size_t i = 0; i + 1 < Q.poses.size(); ++i)
      in->B.push_back(Q.poses[i].inverse() * Q.poses[i + 1]);
    return;
  }
  if (P.poses.size() != Q.poses.size()) {
    throw InvalidArgument(o.hand.path + " has " + std::to_string(P.poses.size()) + " poses but " +
                          o.eye.path + " has " + std::to_string(Q.poses.size()) +
                          " (row i pairs with row i; for unsynchronized logs use axxb calibrate)");
  }
  in->pairs = o.pairs == "auto" ? resolve_auto_pairs(P.poses.size(), method) : o.pairs;
  SolveCliOptions resolved = o;
  resolved.pairs = in->pairs;
  check_pair_count(P.poses.size(), resolved, method);
  in->Pc = P.poses;
  in->Qc = Q.poses;
  in->conventions =
      check_paired_poses(&in->Pc, &in->Qc, o.conventions, o.hand.invert, o.eye.invert);
  // ml keeps its pose model in a window too (seeded from consecutive pairs).
  const std::string& pairs = in->pairs;
  in->from_poses = method != "batch" && (pairs == "consecutive" || pairs == "all" ||
                                         (pairs == "window" && method == "ml"));
  if (in->from_poses) {
    const std::size_t n = in->Pc.size();
    in->n_pairs = pairs == "all" ? n * (n - 1) / 2 : n - 1;
  } else {
    solvers::MotionPairs m = motions_from_logs(in->Pc, in->Qc, resolved);
    in->A = std::move(m.A);
    in->B = std::move(m.B);
  }
}

// --unordered: the Batch method on the two sets, its warnings on stderr.
Json solve_unordered(const SolveCliOptions& o, const SolveInputs& in, Progress* progress) {
  batch::BatchOptions bo;
  bo.force = o.force;
  bo.refine = o.refine;
  bo.mean.smooth_weights = o.smooth_weights;
  if (!o.noise_a.empty()) bo.noise_A = isotropic_noise(o.noise_a);
  if (!o.noise_b.empty()) bo.noise_B = isotropic_noise(o.noise_b);
  const batch::BatchSolution s = unwrap(batch::solve_batch(in.A, in.B, bo), "batch");
  progress->finish();
  if (s.diagnostics.forced)
    warn("--force: returning the best candidate although " + s.diagnostics.forced_reason);
  for (const std::string& w : s.diagnostics.warnings) warn(w);
  for (const Check& k : s.verdict.checks) {
    if (k.warning && !k.ok) warn(k.name + ": " + k.message + " (" + k.advice + ")");
  }
  Json j;
  j["X"] = pose_json(s.X);
  j["method"] = "batch";
  // The checks of the answer (docs/trust.md, "Batch"); ok false only under --force.
  j["verdict"] = report::verdict_json(s.verdict);
  j["n_A"] = in.A.size();
  j["n_B"] = in.B.size();
  if (s.covariance) j["covariance"] = matrix_json(*s.covariance);
  j["diagnostics"] = batch_diagnostics_json(s.diagnostics);
  return j;
}

// With correspondence: solvers::solve on the motions, or solve_poses on the paired poses.
Json solve_paired(const SolveCliOptions& o, const SolveInputs& in, const std::string& method,
                  Progress* progress) {
  solvers::SolveOptions so;
  if (!o.sigma.empty()) {
    so.ml.sigma_rotation = o.sigma[0];
    so.ml.sigma_translation = o.sigma[1];
  }
  so.force = o.force;
  // --conventions off: the caller vouches for the conventions; otherwise the library checks
  // them again on the logs as solved (after --conventions auto's inversion, if any).
  so.verdict.check_conventions = o.conventions != "off";
  so.ml.loss = *parse_robust_loss(o.loss);  // one of the --loss choices (setup_solve checks)
  const solvers::PairMode mode =
      in.pairs == "all" ? solvers::PairMode::kAll : solvers::PairMode::kConsecutive;
  // The name parsed here, after the inputs were read (an unknown name: exit 2, the message of
  // solvers::method_named).
  const solvers::Method m = solvers::method_named(method);
  const solvers::HandEyeSolution s =
      unwrap(in.from_poses
                 ? solvers::solve_poses_in_data_units(m, in.Pc, in.Qc, mode, so, !o.sigma.empty())
                 : solvers::solve(m, in.A, in.B, so),
             method);
  progress->finish();
  return solution_json(s, in.n_pairs);
}

int run_solve(const SolveCliOptions& o, const CLI::App* sub) {
  bool motions = false;
  const std::string method = check_input_mode(o, sub, &motions);
  const io::Setup setup = io::parse_setup(o.setup);
  SolveInputs in;
  in.pairs = o.pairs;
  if (motions) {
    read_motion_files(o, &in);
  } else {
    read_pose_logs(o, setup, method, &in);
  }

  Progress progress("solve", is_terminal(2) && !quiet(), std::cerr);  // cli/progress.h
  if (!in.from_poses) in.n_pairs = in.A.size();
  progress.update(method + " on " + std::to_string(in.n_pairs) + " motions", -1);
  Json j = method == "batch" ? solve_unordered(o, in, &progress)
                             : solve_paired(o, in, method, &progress);
  if (j.contains("covariance"))
    j["covariance_order"] = "omega_x omega_y omega_z v_x v_y v_z (right perturbation X exp(xi))";
  if (!in.conventions.is_null()) j["conventions"] = in.conventions;
  if (!in.Pc.empty()) {
    j["pairs"] = in.pairs;
    j = with_setup(with_target(j, in.Pc, in.Qc), setup);
  }
  write_json_output(j, o.out);
  return kExitOk;
}

void setup_solve(CLI::App& app) {
  CLI::App* sub = app.add_subcommand(
      "solve",
      "Solve AX = XB for X = T_hand_eye from relative motions (--a/--b) or paired absolute "
      "poses (--hand/--eye); --unordered --method batch needs no correspondence");
  auto o = std::make_shared<SolveCliOptions>();
  sub->add_option("--a", o->a.path, "Hand motions A_i = T_h1_h2, one per line (any pose format)");
  sub->add_option("--b", o->b.path, "Eye motions B_i = T_c1_c2, one per line");
  sub->add_option("--hand", o->hand.path,
                  "Absolute hand poses P_i = T_base_hand (row i with eye row i)");
  sub->add_option("--eye", o->eye.path, "Absolute eye poses Q_i = T_world_eye");
  add_pose_format_options(sub, &o->a, "a", "--a");
  add_pose_format_options(sub, &o->b, "b", "--b");
  add_pose_format_options(sub, &o->hand, "hand", "--hand");
  add_pose_format_options(sub, &o->eye, "eye", "--eye");
  sub->add_option("--method", o->method,
                  "Solver (see `axxb methods`); default park-martin, or batch with --unordered")
      ->check(CLI::Validator(
          [](std::string& name) -> std::string {
            return name.empty() ? "must name a solver (see `axxb methods`), got ''" : "";
          },
          "NAME"));
  sub->add_option("--pairs", o->pairs,
                  "With --hand/--eye: auto (default: all pairs up to 20000 motions, or 1.25e7 "
                  "for park-martin and ml, which never form them; beyond, pairs (i, j) with "
                  "j - i <= K, the largest K within 20000), consecutive (i, i+1), all (i < j), "
                  "selected (all pairs with "
                  "hand rotation angle in [0.2, pi - 0.2] rad, review 4.1), or vq (selected, then "
                  "Schmidt et al.'s vector quantization of the axes)")
      ->check(CLI::IsMember({"auto", "consecutive", "all", "selected", "vq"}));
  sub->add_option("--vq-clusters", o->vq_clusters, "Clusters (motions kept) for --pairs vq")
      ->check(count_in(1, static_cast<unsigned long long>(limits::kMaxClusters)));
  sub->add_flag("--unordered", o->unordered,
                "The two sets have no correspondence (sizes may differ): Batch method");
  sub->add_flag("--force", o->force,
                "Print the answer even when a verdict check fails (\"verdict\": {\"ok\": "
                "false}, exit 0; docs/trust.md); batch: return the best candidate even when the "
                "data are degenerate or ambiguous (flagged in diagnostics.forced)");
  sub->add_option("--hand-scale", o->hand_scale,
                  "Multiply every hand translation by this (length unit conversion, e.g. 0.001 "
                  "for a hand log in mm when the eye log is in m)")
      ->check(in_range(1 / limits::kMaxUnitScale, limits::kMaxUnitScale));
  sub->add_option("--eye-scale", o->eye_scale,
                  "Multiply every eye translation by this (e.g. 0.001 for an eye log in mm)")
      ->check(in_range(1 / limits::kMaxUnitScale, limits::kMaxUnitScale));
  sub->add_flag("--refine", o->refine, "Batch: refine X with Ceres and report its covariance");
  sub->add_flag("--smooth-weights", o->smooth_weights,
                "Batch: smooth angle weights in the group means, for widely spread motions");
  sub->add_option("--noise-a", o->noise_a,
                  "Batch: known isotropic noise of the A motions: sigma_rot (rad) sigma_trans")
      ->expected(2);
  sub->add_option("--noise-b", o->noise_b, "Batch: known isotropic noise of the B motions")
      ->expected(2);
  sub->add_option(
         "--sigma", o->sigma,
         "ml: noise model of the B motions: sigma_rot (rad) sigma_trans (default: estimated "
         "from the residuals)")
      ->expected(2);
  sub->add_option("--loss", o->loss, "ml's robust loss on the whitened residuals")
      ->check(CLI::IsMember({"none", "huber", "cauchy"}));
  add_out_option(sub, &o->out);
  add_conventions_option(sub, &o->conventions);
  add_setup_option(sub, &o->setup);
  on_run(sub, [o, sub] { return run_solve(*o, sub); });
}

}  // namespace

AXXB_CLI_COMMAND(solve, 30, setup_solve)

}  // namespace axxb::cli
