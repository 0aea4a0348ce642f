// batch_prediction: is the predicted rotation error of axxb::batch::solve_batch calibrated?
// Sweeps the rotation spread from clearly anisotropic to isotropic and prints, per cell and
// route ((c) eigenvectors, (d) mean axis), the RMS predicted error, the RMS observed error and
// their ratio, the RMS 95% bound the refusal is held to and how many trials the route's verdict
// refuses (docs/benchmarks.md, "Calibration of the predicted error"; docs/math.md 6).
//
// A second table holds the reported covariance of the refined answer (BatchOptions::refine, the
// route chosen by kAuto) to the same errors: its rotation sigma sqrt(tr C_ww) against the
// observed RMS, and the mean Mahalanobis d2 / 6 of the 6-dof error with the share inside the 95%
// ellipsoid (chi2_6(0.95) = 12.59).
//
// Usage: batch_prediction [--trials N] [--quick]
// Every trial is solved with force = true (a refused answer is still measured) and the route
// fixed by BatchOptions::method, so that each route's prediction is held to its own error.
#include <cmath>
#include <cstdio>
#include <cstring>
#include <string>
#include <vector>

#include "axxb/batch/batch.h"
#include "axxb/lie/metrics.h"
#include "batch/batch_data.h"

namespace {

using axxb::batch::BatchMethod;
using axxb::batch::BatchOptions;
using axxb::testing::BatchDataSpec;

struct Shape {
  const char* name;
  Eigen::Vector3d stds;  // rotation stds relative to k
};

struct Row {
  std::vector<double> predicted, bound, observed;
  int refused = 0;  // trials whose verdict (for this route) fails: the unforced solve refuses
  Eigen::Vector3d eigenvalues = Eigen::Vector3d::Zero();  // mean over trials
};

// The refined answer's covariance held to its error (right perturbation X exp(e)).
struct CovarianceRow {
  std::vector<double> sigma, observed, d2, d2_rot;
  int inside = 0, accepted = 0;
};

CovarianceRow run_refined(const BatchDataSpec& spec, int trials, std::uint64_t seed0) {
  constexpr double kChi2_6_95 = 12.592;
  CovarianceRow row;
  for (int t = 0; t < trials; ++t) {
    const auto d = axxb::testing::make_batch_data(spec, seed0 + static_cast<std::uint64_t>(t));
    BatchOptions o;
    o.force = true;
    o.refine = true;
    const auto r = axxb::batch::solve_batch(d.A, d.B, o);
    if (!r || !r->covariance) continue;
    const Eigen::Matrix<double, 6, 6>& C = *r->covariance;
    const Eigen::Matrix<double, 6, 1> e = (d.X.inverse() * r->X).log();
    row.sigma.push_back(std::sqrt(C.topLeftCorner<3, 3>().trace()));
    row.observed.push_back(e.head<3>().norm());
    row.d2.push_back(e.dot(C.ldlt().solve(e)));
    const Eigen::Vector3d w = e.head<3>();
    row.d2_rot.push_back(w.dot(C.topLeftCorner<3, 3>().ldlt().solve(w)));
    row.inside += row.d2.back() <= kChi2_6_95 ? 1 : 0;
    row.accepted += r->verdict.ok() ? 1 : 0;
  }
  return row;
}

Row run(const BatchDataSpec& spec, BatchMethod method, bool known_noise, int trials,
        std::uint64_t seed0) {
  Row row;
  for (int t = 0; t < trials; ++t) {
    const auto d = axxb::testing::make_batch_data(spec, seed0 + static_cast<std::uint64_t>(t));
    BatchOptions o;
    o.method = method;
    o.force = true;
    if (known_noise) o.noise_B = axxb::testing::noise_covariance(spec.noise_B);
    const auto r = axxb::batch::solve_batch(d.A, d.B, o);
    if (!r) continue;
    const auto& dg = r->diagnostics;
    row.predicted.push_back(method == BatchMethod::kEigen ? dg.predicted_error_c
                                                          : dg.predicted_error_d);
    row.bound.push_back(method == BatchMethod::kEigen ? dg.predicted_error_bound_c
                                                      : dg.predicted_error_bound_d);
    row.refused += r->verdict.ok() ? 0 : 1;
    row.observed.push_back(axxb::lie::rotation_error(d.X.so3(), r->X.so3()));
    row.eigenvalues += dg.eigenvalues_A / trials;
  }
  return row;
}

}  // namespace

int main(int argc, char** argv) {
  int trials = 60;
  bool quick = false;
  for (int i = 1; i < argc; ++i) {
    if (!std::strcmp(argv[i], "--trials") && i + 1 < argc) {
      trials = std::atoi(argv[++i]);
    } else if (!std::strcmp(argv[i], "--quick")) {
      quick = true;
    } else {
      std::fprintf(stderr, "usage: batch_prediction [--trials N] [--quick]\n");
      return 2;
    }
  }
  if (quick) trials = 10;
  // From clearly anisotropic to isotropic; k = 0.195 gives the eigenvalues ~0.038 rad^2 of
  // the nearly isotropic case of docs/math.md 6 (eigenvalues ~0.038 rad^2, n = 3000).
  const std::vector<Shape> shapes = {{"(1, 2, 3)", {1, 2, 3}},
                                     {"(1, 1.5, 2)", {1, 1.5, 2}},
                                     {"(1, 1.2, 1.4)", {1, 1.2, 1.4}},
                                     {"(1, 1.1, 1.2)", {1, 1.1, 1.2}},
                                     {"(1, 1.03, 1.06)", {1, 1.03, 1.06}},
                                     {"(1, 1, 1)", {1, 1, 1}}};
  // drop: fraction of B removed at random (motions of A without a partner in B). 0.01 is the
  // default BatchOptions::unmatched_fraction; 0 (exactly the same motions) shows how
  // conservative the assumption is there.
  struct Setting {
    std::size_t n;
    double s;
    double k;
    double drop;
  };
  const std::vector<Setting> settings = {{3000, 0.01, 0.195, 0.01},
                                         {1000, 0.003, 0.1, 0.01},
                                         {3000, 0.01, 0.195, 0.1},
                                         {3000, 0.01, 0.195, 0}};
  std::printf(
      "| stds / k | k | eigenvalues (rad^2) | n | s | B dropped | route | predicted RMS | "
      "observed RMS | observed / predicted | 95%% bound RMS | refused |\n"
      "|---|---|---|---|---|---|---|---|---|---|---|---|\n");
  std::uint64_t seed = 5000;
  std::string refined_table =
      "| stds / k | n | s | B dropped | reported rotation sigma RMS | observed RMS | observed / "
      "reported | rotation: mean d2 / 3 | mean d2 / 6 | inside 95% | verdict ok "
      "|\n|---|---|---|---|---|---|---|---|---|---|---|\n";
  for (const Setting& st : settings) {
    for (const Shape& sh : shapes) {
      BatchDataSpec spec;
      spec.n = st.n;
      spec.k = st.k;
      spec.stds_shape = sh.stds;
      spec.noise_B = st.s;
      spec.drop_B = st.drop;
      for (BatchMethod m : {BatchMethod::kEigen, BatchMethod::kMeanAxis}) {
        const Row r = run(spec, m, false, trials, seed);
        const double p = axxb::lie::rms(r.predicted), e = axxb::lie::rms(r.observed);
        std::printf(
            "| %s | %.3g | (%.4f, %.4f, %.4f) | %zu | %.3g | %.2f | %s | %.3e | %.3e | %.2f | "
            "%.3e | %d/%zu |\n",
            sh.name, st.k, r.eigenvalues(0), r.eigenvalues(1), r.eigenvalues(2), st.n, st.s,
            st.drop, m == BatchMethod::kEigen ? "(c)" : "(d)", p, e, e / p, axxb::lie::rms(r.bound),
            r.refused, r.observed.size());
        std::fflush(stdout);
      }
      const CovarianceRow c = run_refined(spec, trials, seed);
      double mean_d2 = 0, mean_d2_rot = 0;
      for (double x : c.d2) mean_d2 += x / (6.0 * static_cast<double>(c.d2.size()));
      for (double x : c.d2_rot) mean_d2_rot += x / (3.0 * static_cast<double>(c.d2.size()));
      const double sig = axxb::lie::rms(c.sigma), obs = axxb::lie::rms(c.observed);
      char line[256];
      std::snprintf(
          line, sizeof line,
          "| %s | %zu | %.3g | %.2f | %.3e | %.3e | %.2f | %.2f | %.2f | %.0f %% | %d/%zu |\n",
          sh.name, st.n, st.s, st.drop, sig, obs, obs / sig, mean_d2_rot, mean_d2,
          100.0 * c.inside / static_cast<double>(c.d2.size()), c.accepted, c.d2.size());
      refined_table += line;
      seed += 1000;
    }
  }
  std::printf("\nRefined answer (kAuto route, refine = true), its reported covariance:\n\n%s",
              refined_table.c_str());
  return 0;
}
