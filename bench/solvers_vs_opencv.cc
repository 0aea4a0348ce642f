// solvers_vs_opencv: every axxb solver with correspondence (axxb::solvers) against OpenCV 4.6's
// cv::calibrateHandEye on the same poses, with the Cramer-Rao bound of the noise model, printed as
// Markdown tables (docs/benchmarks.md, section "Solvers with correspondence vs OpenCV").
//
// Usage: solvers_vs_opencv [--quick] [--trials T] [--trials-100 T] [--trials-1000 T] [--sizes LIST]
// [--noise LIST] [--data DIR]
//   --quick        few trials (5, 2 at N = 1000) for a fast look
//   --trials T     trials per cell for N < 100 (default 50)
//   --trials-100 T trials per cell for 100 <= N < 1000 (default 50)
//   --noise LIST   comma-separated noise levels s: s_r = s rad, s_t = s m (default
//                  0,0.002,0.005,0.01,0.02)
//   --trials-1000  trials per cell for N = 1000 (default 3: on 499500 pairs one trial costs about
//                  2 minutes of CPU, mostly OpenCV's Andreff, Park, Horaud and Daniilidis and
//                  axxb's ml; the noise-free cell is skipped at N = 1000, exactness being shown at
//                  N = 10 and 100)
//   --sizes LIST   comma-separated N values to run (default 10,100,1000)
//   --data DIR     the usda_ds1 folder (default: the source tree's data/usda_ds1)
//   --seed S       seed of the first cell's first trial (default 1000; cell k starts at
//                  S + 100000 k, trial t of it uses start + t), to replay one cell
//
// Simulated data (one trial):
//   X = T_hand_eye: rotation uniform on SO(3), translation uniform direction, |t_X| uniform in
//   [0.1, 0.5] m. W = T_world_base: rotation uniform, translation uniform in [-1, 1]^3 m.
//   Hand poses P_i = T_base_hand = (exp(w_i) R_0, c + d_i), i = 1..N, with w_i uniform in the
//   ball of radius 0.5 rad (so any two poses differ by up to ~1 rad, about every axis), d_i
//   uniform in [-0.3, 0.3]^3 m, R_0 uniform, c = (0.5, 0, 0.5) m: a robot viewing a target from
//   varied stations.
//   Noise model (eye pose noise, hand exact): Q_i = W P_i X exp(eta_i), eta_i ~ N(0, Sigma),
//   Sigma = diag(s_r^2 I3, s_t^2 I3), i.i.d. over i, right perturbation (eye frame), with
//   (s_r, s_t) in {0, (0.002 rad, 2 mm), (0.005, 5 mm), (0.01, 10 mm), (0.02, 20 mm)}.
//
// OpenCV conventions (cv::calibrateHandEye): gripper2base = P_i = T_base_hand, target2cam =
// T_cam_target = Q_i^-1 (world = target), and the output cam2gripper = T_hand_eye = X. The
// program checks this on noise-free data before the study: every OpenCV method and every axxb
// method must recover X to 1e-9 (it prints the errors and stops if one fails).
//
// Which motions OpenCV uses: calibration_handeye.cpp (OpenCV 4.x, read through the search tool)
// forms ALL n(n-1)/2 pairs i < j, with Hgij = Hg[j]^-1 Hg[i] and Hcij = Hc[j] Hc[i]^-1, i.e. the
// motions A_ji = P_j^-1 P_i, B_ji = Q_j^-1 Q_i (the inverses of axxb's A_ij, B_ij, the same
// equations). So the axxb methods get the same input as OpenCV, the absolute poses, through
// solve_poses(method_named(method), P, Q, PairMode::kAll): the same n(n-1)/2 pairs (formed inside
// the timed call, except by park-martin, which never forms them). For N = 1000 that is 499500
// motions; OpenCV's Andreff then builds and SVD-solves a 5994000 x 12 system and Daniilidis a
// 2997000 x 8 one.
//
// ml from poses is the maximum-likelihood estimate of exactly the noise model above (X and the
// nuisance W, solvers/src/poses.cc), given sigma_rotation = s_r and sigma_translation = s_t.
// "ml (motion model)" is solve("ml") on the n(n-1)/2 motions (run for N <= 100 only), whose
// model (B_i = X^-1 A_i X exp(eta_i), eta_i i.i.d.) does not match pose noise: B_ij = Q_i^-1 Q_j
// has noise -Ad(B_ij^-1) eta_i + eta_j and motions sharing a pose are correlated. Its RMS / CRB
// shows what that mismatch costs. Nothing is tuned to the goals.
//
// Cramer-Rao bound: absolute-pose formulation with W as nuisance. Parameters X exp(xi) and
// W exp(omega); residual r_i = log^v((W P_i X)^-1 Q_i) = eta_i at the truth; first order
// r_i ~ eta_i - xi - Ad((P_i X)^-1) omega. Fisher information (12x12) F = sum_i J_i^T Sigma^-1
// J_i with J_i = -[I6, Ad_i], Ad_i = Ad((P_i X)^-1). The bound on cov(xi) is the inverse of the
// Schur complement C = (F_XX - F_XW F_WW^-1 F_WX)^-1 (6x6). Since R_est = R_X exp(xi_omega) and
// t_est = t_X + R_X xi_v to first order, E|rot err|^2 >= tr C_omega and E|t err|^2 >= tr C_v; the
// bound on the RMS over trials is sqrt(mean_trials tr C_omega) (rad) and
// sqrt(mean_trials tr C_v / |t_X|^2) (relative). Motions formed from the poses carry no more
// information than the poses, so this bounds every method here (unbiased, first order).
//
// Errors: rotation |log(R_true^T R_est)| (rad, Ma and Chirikjian's review, Eq. 70), translation
// |t_true - t_est| / |t_true| (Eq. 71). Time per call: std::chrono::steady_clock around the solver
// call (both from the same absolute poses, each forming its own pairs; "ml (motion model)" gets the
// motions formed beforehand), repeated r times per trial (r = 20 for N = 10, 1 for N >= 100),
// median over trials of time / r. The park-martin speed table re-times axxb (median of 7 calls)
// from the poses and, for reference, with the motions given.
#include <Eigen/Dense>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <functional>
#include <map>
#include <opencv2/calib3d.hpp>
#include <opencv2/core.hpp>
#include <random>
#include <string>
#include <vector>

#include "axxb/io/pose_io.h"
#include "axxb/lie/metrics.h"
#include "axxb/lie/se3.h"
#include "axxb/solvers/solvers.h"
#include "bench_util.h"

namespace {

using axxb::lie::Se3d;
using axxb::lie::So3d;
using Clock = std::chrono::steady_clock;
using Matrix6d = Eigen::Matrix<double, 6, 6>;
using Vector6d = Eigen::Matrix<double, 6, 1>;

// ---------------------------------------------------------------- random data
struct Rng {
  std::mt19937_64 g;
  explicit Rng(std::uint64_t seed) : g(seed) {}
  double normal() { return std::normal_distribution<double>(0.0, 1.0)(g); }
  double uniform(double lo, double hi) { return std::uniform_real_distribution<double>(lo, hi)(g); }
  Eigen::Vector3d unit() {
    Eigen::Vector3d v(normal(), normal(), normal());
    return v.normalized();
  }
  So3d rotation() {  // uniform on SO(3): normalized Gaussian quaternion
    Eigen::Quaterniond q(normal(), normal(), normal(), normal());
    return So3d::from_quaternion(q.normalized());
  }
  Eigen::Vector3d in_ball(double r) {  // uniform in the ball of radius r
    return unit() * r * std::cbrt(uniform(0.0, 1.0));
  }
};

struct Trial {
  Se3d X, W;
  std::vector<Se3d> P, Q;  // P_i = T_base_hand, Q_i = T_world_eye
};

Trial make_trial(int n, double s_r, double s_t, std::uint64_t seed) {
  Rng rng(seed);
  Trial d;
  d.X = Se3d(rng.rotation(), rng.unit() * rng.uniform(0.1, 0.5));
  d.W = Se3d(rng.rotation(),
             Eigen::Vector3d(rng.uniform(-1, 1), rng.uniform(-1, 1), rng.uniform(-1, 1)));
  const So3d R0 = rng.rotation();
  const Eigen::Vector3d c(0.5, 0.0, 0.5);
  for (int i = 0; i < n; ++i) {
    const Se3d P(So3d::exp(rng.in_ball(0.5)) * R0,
                 c + Eigen::Vector3d(rng.uniform(-0.3, 0.3), rng.uniform(-0.3, 0.3),
                                     rng.uniform(-0.3, 0.3)));
    Vector6d eta;
    for (int k = 0; k < 3; ++k) eta(k) = s_r * rng.normal();
    for (int k = 3; k < 6; ++k) eta(k) = s_t * rng.normal();
    d.P.push_back(P);
    d.Q.push_back(d.W * P * d.X * Se3d::exp(eta));
  }
  return d;
}

// Cramer-Rao bound of the pose noise model (file comment): returns (tr C_omega, tr C_v).
std::pair<double, double> crb_traces(const Trial& d, double s_r, double s_t) {
  Vector6d w;
  w << Eigen::Vector3d::Constant(1 / (s_r * s_r)), Eigen::Vector3d::Constant(1 / (s_t * s_t));
  const Matrix6d Si = w.asDiagonal();  // Sigma^-1
  Matrix6d Fxx = Matrix6d::Zero(), Fxw = Matrix6d::Zero(), Fww = Matrix6d::Zero();
  for (const Se3d& P : d.P) {
    const Matrix6d Ad = axxb::lie::adjoint((P * d.X).inverse());
    Fxx += Si;
    Fxw += Si * Ad;
    Fww += Ad.transpose() * Si * Ad;
  }
  const Matrix6d S = Fxx - Fxw * Fww.ldlt().solve(Fxw.transpose());
  const Matrix6d C = S.inverse();
  return {C.topLeftCorner<3, 3>().trace(), C.bottomRightCorner<3, 3>().trace()};
}

// ---------------------------------------------------------------- OpenCV
// CvPoses, to_cv_poses (gripper2base = P_i, target2cam = Q_i^-1) and cv_solve (cam2gripper = X,
// rotation projected onto SO(3)) live in bench_util.h, shared with streams_accuracy.
using axxb::bench::cv_solve;
using axxb::bench::CvPoses;
using axxb::bench::to_cv_poses;

// ---------------------------------------------------------------- methods
struct Method {
  std::string name;  // table row
  bool opencv = false;
  bool motion_model = false;  // axxb ml on the materialized motions
  int max_n = 1000000;        // not run above this N (cost)
  bool closed_form = false;   // for the "within 2x" goal
  std::string axxb_name;
  cv::HandEyeCalibrationMethod cv_method = cv::CALIB_HAND_EYE_TSAI;
};

std::vector<Method> all_methods() {
  std::vector<Method> m;
  auto ax = [&](const char* n, bool closed) {
    Method x;
    x.name = n;
    x.axxb_name = n;
    x.closed_form = closed;
    m.push_back(x);
  };
  auto cvm = [&](const char* n, cv::HandEyeCalibrationMethod c) {
    Method x;
    x.name = n;
    x.opencv = true;
    x.cv_method = c;
    m.push_back(x);
  };
  ax("tsai-lenz", true);
  cvm("opencv TSAI", cv::CALIB_HAND_EYE_TSAI);
  ax("park-martin", true);
  cvm("opencv PARK", cv::CALIB_HAND_EYE_PARK);
  ax("horaud-dornaika", true);
  cvm("opencv HORAUD", cv::CALIB_HAND_EYE_HORAUD);
  ax("andreff", true);
  cvm("opencv ANDREFF", cv::CALIB_HAND_EYE_ANDREFF);
  ax("daniilidis", true);
  cvm("opencv DANIILIDIS", cv::CALIB_HAND_EYE_DANIILIDIS);
  ax("chou-kamel", true);
  ax("shiu-ahmad", true);
  ax("horaud-nonlinear", false);
  ax("heller-global", false);
  ax("zhao-linf", false);
  m.back().max_n = 10;  // one 13x13 cone per pair: ~3 s per call on 4950 pairs
  ax("ml", false);
  Method c;
  c.name = "ml (motion model)";
  c.axxb_name = "ml";
  c.motion_model = true;
  c.max_n = 100;
  m.push_back(c);
  return m;
}

struct Inputs {
  std::vector<Se3d> P, Q;
  axxb::solvers::MotionPairs all;  // only for the motion-model ml (N <= 100)
  CvPoses cv;
};

// Runs one method; returns X (NaN translation when the method answered with an Error).
Se3d run(const Method& m, const Inputs& in, const axxb::solvers::SolveOptions& opt,
         std::string* error = nullptr) {
  if (m.opencv) return cv_solve(in.cv, m.cv_method);
  if (m.motion_model && in.all.A.empty()) return Se3d(So3d(), Eigen::Vector3d::Constant(NAN));
  // The same input as OpenCV's: the absolute poses, all n(n-1)/2 pairs.
  const auto r = m.motion_model ? axxb::solvers::solve(m.axxb_name, in.all.A, in.all.B, opt)
                                : axxb::solvers::solve_poses(m.axxb_name, in.P, in.Q,
                                                             axxb::solvers::PairMode::kAll, opt);
  if (!r) {
    if (error) *error = r.error().message;
    return Se3d(So3d(), Eigen::Vector3d::Constant(NAN));
  }
  return r->X;
}

using axxb::bench::median;
using axxb::bench::rms;

struct Errors {
  double rot, tra;
};
Errors errors(const Se3d& truth, const Se3d& est) {
  if (!est.translation().allFinite()) return {NAN, NAN};
  return {axxb::lie::rotation_error(truth.so3(), est.so3()),
          axxb::lie::translation_error(truth.translation(), est.translation())};
}

struct MethodCell {
  std::vector<double> rot, tra, us;
  int failed = 0;
};

axxb::solvers::SolveOptions options_for(double s_r, double s_t) {
  axxb::solvers::SolveOptions o;
  if (s_r > 0) {
    o.ml.sigma_rotation = s_r;
    o.ml.sigma_translation = s_t;
  }
  o.compute_covariance = false;  // accuracy and speed of the estimate only
  return o;
}

Inputs make_inputs(const Trial& d) {
  Inputs in;
  in.P = d.P;
  in.Q = d.Q;
  if (d.P.size() <= 100) {
    in.all = axxb::solvers::relative_motions(d.P, d.Q, axxb::solvers::PairMode::kAll);
  }
  in.cv = to_cv_poses(d.P, d.Q);
  return in;
}

// ---------------------------------------------------------------- convention check
bool check_conventions() {
  const Trial d = make_trial(10, 0, 0, 12345);
  const Inputs in = make_inputs(d);
  const auto opt = options_for(0, 0);
  std::printf("### Convention check (N = 10, noise-free, all pairs)\n\n");
  std::printf("| method | rotation error (rad) | translation error (relative) |\n|---|---|---|\n");
  bool ok = true;
  for (const Method& m : all_methods()) {
    std::string err;
    const Errors e = errors(d.X, run(m, in, opt, &err));
    std::printf("| %s | %.2e | %.2e |\n", m.name.c_str(), e.rot, e.tra);
    // The SDP / SOCP methods are exact to their interior-point tolerance (required: <= 1e-6;
    // the closed forms: <= 1e-9).
    const double tol = m.name == "heller-global" || m.name == "zhao-linf" ? 1e-6 : 1e-9;
    if (!(e.rot <= tol && e.tra <= tol)) {
      ok = false;
      std::fprintf(stderr, "convention check failed for %s %s\n", m.name.c_str(), err.c_str());
    }
  }
  std::printf("\n");
  return ok;
}

// ---------------------------------------------------------------- study
struct CellResult {
  int n = 0, trials = 0;
  double s_r = 0, s_t = 0;
  std::vector<MethodCell> m;
  double crb_rot = NAN, crb_tra = NAN;
};

CellResult run_cell(int n, double s_r, double s_t, int trials, std::uint64_t seed0) {
  const std::vector<Method> methods = all_methods();
  CellResult c;
  c.n = n;
  c.s_r = s_r;
  c.s_t = s_t;
  c.trials = trials;
  c.m.resize(methods.size());
  const int reps = n <= 10 ? 20 : 1;
  const auto opt = options_for(s_r, s_t);
  double crb_r = 0, crb_t = 0;
  for (int t = 0; t < trials; ++t) {
    const Trial d = make_trial(n, s_r, s_t, seed0 + static_cast<std::uint64_t>(t));
    const Inputs in = make_inputs(d);
    if (s_r > 0) {
      const auto [tr_r, tr_t] = crb_traces(d, s_r, s_t);
      crb_r += tr_r;
      crb_t += tr_t / d.X.translation().squaredNorm();
    }
    for (std::size_t k = 0; k < methods.size(); ++k) {
      if (n > methods[k].max_n) continue;  // not run (cost)
      Se3d X;
      const auto t0 = Clock::now();
      for (int r = 0; r < reps; ++r) X = run(methods[k], in, opt);
      const auto t1 = Clock::now();
      c.m[k].us.push_back(std::chrono::duration<double, std::micro>(t1 - t0).count() / reps);
      const Errors e = errors(d.X, X);
      if (!std::isfinite(e.rot) || !std::isfinite(e.tra)) {
        ++c.m[k].failed;
        continue;
      }
      c.m[k].rot.push_back(e.rot);
      c.m[k].tra.push_back(e.tra);
    }
  }
  if (s_r > 0) {
    c.crb_rot = std::sqrt(crb_r / trials);
    c.crb_tra = std::sqrt(crb_t / trials);
  }
  return c;
}

void print_cell(const CellResult& c) {
  const std::vector<Method> methods = all_methods();
  std::printf("#### N = %d poses (%d pairs), noise %.3g rad / %.3g mm, %d trials\n\n", c.n,
              c.n * (c.n - 1) / 2, c.s_r, 1000 * c.s_t, c.trials);
  if (c.s_r > 0) {
    std::printf("Cramer-Rao bound on the RMS: rotation %.3e rad, translation %.3e (relative).\n\n",
                c.crb_rot, c.crb_tra);
  }
  std::printf(
      "| method | rot RMS (rad) | rot median | tran RMS (rel.) | tran median | rot RMS / CRB | "
      "tran RMS / CRB | time / call (us) | failed |\n|---|---|---|---|---|---|---|---|---|\n");
  for (std::size_t k = 0; k < methods.size(); ++k) {
    const MethodCell& m = c.m[k];
    if (m.us.empty()) {
      std::printf("| %s | not run (N > %d) | | | | | | | |\n", methods[k].name.c_str(),
                  methods[k].max_n);
      continue;
    }
    char rr[32] = "-", tr[32] = "-";
    if (c.s_r > 0) {
      std::snprintf(rr, sizeof rr, "%.3f", rms(m.rot) / c.crb_rot);
      std::snprintf(tr, sizeof tr, "%.3f", rms(m.tra) / c.crb_tra);
    }
    std::printf("| %s | %.3e | %.3e | %.3e | %.3e | %s | %s | %.4g | %d |\n",
                methods[k].name.c_str(), rms(m.rot), median(m.rot), rms(m.tra), median(m.tra), rr,
                tr, median(m.us), m.failed);
  }
  std::printf("\n");
}

// One summary line per cell for the goals.
void print_goals(const std::vector<CellResult>& cells) {
  const std::vector<Method> methods = all_methods();
  auto index = [&](const std::string& name) {
    for (std::size_t k = 0; k < methods.size(); ++k)
      if (methods[k].name == name) return k;
    std::abort();
  };
  std::printf("### Goals per cell\n\n");
  std::printf(
      "Best OpenCV = the OpenCV method with the lowest rotation RMS over the cell's trials "
      "(translation: lowest translation RMS). 'worst closed-form / best OpenCV' is the largest "
      "ratio of an axxb closed-form method's RMS to that best OpenCV RMS (goal <= 2).\n\n");
  std::printf(
      "| N | noise (rad / mm) | ml rot RMS / CRB | ml tran RMS / CRB | ml (motion model) rot / "
      "CRB | ml (motion model) tran / CRB | best OpenCV (rot) | ml rot / best OpenCV rot | best "
      "OpenCV "
      "(tran) | ml tran / best OpenCV tran | worst closed-form rot / best OpenCV | worst "
      "closed-form tran / best OpenCV |\n|---|---|---|---|---|---|---|---|---|---|---|---|\n");
  const std::size_t ml = index("ml"), mlc = index("ml (motion model)");
  for (const CellResult& c : cells) {
    if (c.s_r == 0) continue;
    std::size_t best_r = 0, best_t = 0;
    double br = INFINITY, bt = INFINITY;
    for (std::size_t k = 0; k < methods.size(); ++k) {
      if (!methods[k].opencv) continue;
      const double r = rms(c.m[k].rot), t = rms(c.m[k].tra);
      if (c.m[k].failed == 0 && r < br) br = r, best_r = k;
      if (c.m[k].failed == 0 && t < bt) bt = t, best_t = k;
    }
    double worst_r = 0, worst_t = 0;
    std::string wr, wt;
    for (std::size_t k = 0; k < methods.size(); ++k) {
      if (!methods[k].closed_form) continue;
      const double r = c.m[k].failed ? INFINITY : rms(c.m[k].rot) / br;
      const double t = c.m[k].failed ? INFINITY : rms(c.m[k].tra) / bt;
      if (r > worst_r) worst_r = r, wr = methods[k].name;
      if (t > worst_t) worst_t = t, wt = methods[k].name;
    }
    std::printf(
        "| %d | %.3g / %.3g | %.3f | %.3f | %.3f | %.3f | %s | %.3f | %s | %.3f | %.2f (%s) | "
        "%.2f (%s) |\n",
        c.n, c.s_r, 1000 * c.s_t, rms(c.m[ml].rot) / c.crb_rot, rms(c.m[ml].tra) / c.crb_tra,
        rms(c.m[mlc].rot) / c.crb_rot, rms(c.m[mlc].tra) / c.crb_tra, methods[best_r].name.c_str(),
        rms(c.m[ml].rot) / br, methods[best_t].name.c_str(), rms(c.m[ml].tra) / bt, worst_r,
        wr.c_str(), worst_t, wt.c_str());
  }
  std::printf("\n### Speed: park-martin vs OpenCV PARK (median time per call, us)\n\n");
  std::printf(
      "Both from the same N absolute poses, all n(n-1)/2 pairs. axxb: solve_poses (pairs never "
      "formed), and for reference solve() on motions formed beforehand (formation not timed).\n\n");
  std::printf(
      "| N | pairs | axxb park-martin from poses | axxb park-martin, motions given | opencv PARK | "
      "ratio (from poses) |\n|---|---|---|---|---|---|\n");
  const std::size_t cvp = index("opencv PARK");
  // OpenCV PARK: median over every call of that N (all cells). axxb: re-timed here, median of
  // 7 calls on one noisy trial (single calls under machine load are unreliable).
  std::map<int, std::vector<double>> cv_times;
  for (const CellResult& c : cells)
    for (double t : c.m[cvp].us) cv_times[c.n].push_back(t);
  for (const auto& [n, cv_us] : cv_times) {
    const Trial d = make_trial(n, 0.005, 0.005, 999);
    const auto all = axxb::solvers::relative_motions(d.P, d.Q, axxb::solvers::PairMode::kAll);
    auto time_us = [](int reps, const std::function<void()>& f) {
      std::vector<double> t;
      for (int k = 0; k < 7; ++k) {
        const auto t0 = Clock::now();
        for (int r = 0; r < reps; ++r) f();
        t.push_back(std::chrono::duration<double, std::micro>(Clock::now() - t0).count() / reps);
      }
      return median(t);
    };
    const int reps = n <= 10 ? 200 : (n <= 100 ? 5 : 1);
    const double from_poses = time_us(reps, [&] {
      if (!axxb::solvers::solve_poses(Method::kParkMartin, d.P, d.Q, axxb::solvers::PairMode::kAll))
        std::abort();
    });
    const double given = time_us(reps, [&] {
      if (!axxb::solvers::park_martin(all.A, all.B)) std::abort();
    });
    const double o = median(cv_us);
    std::printf("| %d | %d | %.4g | %.4g | %.4g | 1/%.0f |\n", n, n * (n - 1) / 2, from_poses,
                given, o, o / from_poses);
  }
  std::printf("\n");
}

// ---------------------------------------------------------------- real data
void real_data(const std::string& dir) {
  std::printf("### Real data: usda_ds1 (88 poses, all 3828 pairs)\n\n");
  axxb::io::PoseLog hand, eye;
  try {
    hand = axxb::io::read_pose_file(dir + "/hand.tum");
    eye = axxb::io::read_pose_file(dir + "/eye.tum");
  } catch (const std::exception& e) {
    std::printf("could not read %s: %s\n\n", dir.c_str(), e.what());
    return;
  }
  // Reference: the line "X_hand_eye tx ty tz qx qy qz qw" of reference_tabb_rwhe.txt.
  Se3d X_ref;
  bool have_ref = false;
  if (FILE* f = std::fopen((dir + "/reference_tabb_rwhe.txt").c_str(), "r")) {
    char line[512];
    while (std::fgets(line, sizeof line, f)) {
      double v[7];
      if (std::sscanf(line, "X_hand_eye %lf %lf %lf %lf %lf %lf %lf", &v[0], &v[1], &v[2], &v[3],
                      &v[4], &v[5], &v[6]) == 7) {
        X_ref = Se3d(So3d::from_quaternion(Eigen::Quaterniond(v[6], v[3], v[4], v[5]).normalized()),
                     Eigen::Vector3d(v[0], v[1], v[2]));
        have_ref = true;
      }
    }
    std::fclose(f);
  }
  if (!have_ref) {
    std::printf("no reference in %s\n\n", dir.c_str());
    return;
  }
  Inputs in;
  in.P = hand.poses;
  in.Q = eye.poses;
  in.all = axxb::solvers::relative_motions(hand.poses, eye.poses, axxb::solvers::PairMode::kAll);
  in.cv = to_cv_poses(hand.poses, eye.poses);
  // README: residuals about 0.577 deg (0.010 rad) and 19 mm per pair.
  axxb::solvers::SolveOptions opt = options_for(0.01, 0.019);
  std::printf(
      "Reference: Tabb's X (reference_tabb_rwhe.txt, X_hand_eye = Z^-1). README: a correct "
      "Park-Martin on all pairs is 0.545 deg / 27.9 mm from it. ml with sigma_rotation = "
      "0.01 rad, sigma_translation = 0.019 m.\n\n");
  std::printf("| method | rotation from reference (deg) | translation from reference (mm) |\n");
  std::printf("|---|---|---|\n");
  for (const Method& m : all_methods()) {
    if (!m.opencv && m.name != "park-martin" && m.name != "daniilidis" && m.name != "andreff" &&
        m.axxb_name != "ml" && m.name != "tsai-lenz" && m.name != "horaud-dornaika")
      continue;
    std::string err;
    const Se3d X = run(m, in, opt, &err);
    if (!X.translation().allFinite()) {
      std::printf("| %s | failed: %s | |\n", m.name.c_str(), err.c_str());
      continue;
    }
    std::printf("| %s | %.3f | %.1f |\n", m.name.c_str(),
                axxb::lie::rotation_error(X_ref.so3(), X.so3()) * 180 / M_PI,
                1000 * (X_ref.translation() - X.translation()).norm());
  }
  std::printf("\n");
}

}  // namespace

int main(int argc, char** argv) {
  int trials = 50, trials_100 = 50, trials_1000 = 3;
  std::uint64_t seed = 1000;  // of the first cell; each further cell adds 100000
  std::vector<double> noise_levels = {0, 0.002, 0.005, 0.01, 0.02};
  std::vector<int> ns = {10, 100, 1000};
  std::string data = AXXB_SOURCE_DIR "/data/usda_ds1";
  for (int i = 1; i < argc; ++i) {
    if (!std::strcmp(argv[i], "--quick")) {
      trials = 5;
      trials_100 = 5;
      trials_1000 = 1;
    } else if (!std::strcmp(argv[i], "--trials") && i + 1 < argc) {
      trials = std::atoi(argv[++i]);
    } else if (!std::strcmp(argv[i], "--trials-100") && i + 1 < argc) {
      trials_100 = std::atoi(argv[++i]);
    } else if (!std::strcmp(argv[i], "--noise") && i + 1 < argc) {
      noise_levels.clear();
      for (const char* p = argv[++i]; *p;) {
        char* end = nullptr;
        noise_levels.push_back(std::strtod(p, &end));
        if (end == p || noise_levels.back() < 0) {
          std::fprintf(stderr, "solvers_vs_opencv: bad --noise\n");
          return 2;
        }
        p = *end == ',' ? end + 1 : end;
      }
    } else if (!std::strcmp(argv[i], "--trials-1000") && i + 1 < argc) {
      trials_1000 = std::atoi(argv[++i]);
    } else if (!std::strcmp(argv[i], "--sizes") && i + 1 < argc) {
      ns.clear();
      for (const char* p = argv[++i]; *p;) {
        char* end = nullptr;
        ns.push_back(static_cast<int>(std::strtol(p, &end, 10)));
        if (end == p || ns.back() < 3) {
          std::fprintf(stderr, "solvers_vs_opencv: bad --sizes\n");
          return 2;
        }
        p = *end == ',' ? end + 1 : end;
      }
    } else if (!std::strcmp(argv[i], "--seed") && i + 1 < argc) {
      seed = std::strtoull(argv[++i], nullptr, 10);
    } else if (!std::strcmp(argv[i], "--data") && i + 1 < argc) {
      data = argv[++i];
    } else {
      std::fprintf(
          stderr,
          "usage: solvers_vs_opencv [--quick] [--trials T] [--trials-100 T] [--trials-1000 T] "
          "[--sizes LIST] [--noise LIST] [--seed S] [--data DIR]\n");
      return 2;
    }
  }
  cv::setNumThreads(1);  // single-threaded like axxb's solvers
  std::printf("## solvers_vs_opencv (OpenCV %s)\n\n", CV_VERSION);
  if (!check_conventions()) return 1;
  real_data(data);
  std::vector<CellResult> cells;
  std::printf("### Simulated data\n\n");
  for (int n : ns) {
    for (const double s : noise_levels) {
      const double s_r = s, s_t = s;  // s rad and s m (s = 0.005: 5 mrad / 5 mm)
      if (n >= 1000 && s_r == 0) continue;
      const auto t0 = Clock::now();
      cells.push_back(
          run_cell(n, s_r, s_t, n >= 1000 ? trials_1000 : (n >= 100 ? trials_100 : trials), seed));
      seed += 100000;
      print_cell(cells.back());
      std::fprintf(stderr, "cell N=%d s=%g done in %.1f s\n", n, s_r,
                   std::chrono::duration<double>(Clock::now() - t0).count());
      std::fflush(stdout);
    }
  }
  print_goals(cells);
  return 0;
}
