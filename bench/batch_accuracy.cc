// batch_accuracy: accuracy of axxb::batch::solve_batch on the docs/math.md 6 setup, printed as
// Markdown tables (docs/benchmarks.md, section "Batch method accuracy").
//
// Usage: batch_accuracy [--trials N] [--quick] [--wrong-candidate-trials N]
// Each cell: T seeded trials of the docs/math.md 6 data (random X, |t_X| = 0.5, mean motion
// exp(0.8 n, 0.3 u), rotation stds k (1, 2, 3), noise eta ~ N(0, diag(s^2 I, (0.1 s)^2 I)) on
// B, B shuffled). Errors: rotation |log(R_true^T R_est)| (rad), translation |dt| / |t_true|.
#include <algorithm>
#include <chrono>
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

struct Cell {
  std::vector<double> rot, tra;
  int wrong = 0;    // rotation error > 0.5 rad: a wrong candidate (those are ~pi away)
  int refused = 0;  // Error returned
  int used_d = 0;   // auto chose (d)
};

double median(std::vector<double> v) {
  if (v.empty()) return NAN;
  std::sort(v.begin(), v.end());
  const std::size_t m = v.size() / 2;
  return v.size() % 2 ? v[m] : 0.5 * (v[m - 1] + v[m]);
}

double rms_or_nan(const std::vector<double>& v) { return v.empty() ? NAN : axxb::lie::rms(v); }

Cell run_cell(const BatchDataSpec& spec, int trials, const BatchOptions& options,
              std::uint64_t seed0) {
  Cell c;
  for (int t = 0; t < trials; ++t) {
    const auto d = axxb::testing::make_batch_data(spec, seed0 + static_cast<std::uint64_t>(t));
    const auto r = axxb::batch::solve_batch(d.A, d.B, options);
    if (!r) {
      ++c.refused;
      continue;
    }
    const double er = axxb::lie::rotation_error(d.X.so3(), r->X.so3());
    const double et = axxb::lie::translation_error(d.X.translation(), r->X.translation());
    if (er > 0.5) ++c.wrong;
    if (r->diagnostics.method_used == BatchMethod::kMeanAxis) ++c.used_d;
    c.rot.push_back(er);
    c.tra.push_back(et);
  }
  return c;
}

}  // namespace

int main(int argc, char** argv) {
  int trials = 30;
  int wrong_trials = 1000;
  bool quick = false;
  for (int i = 1; i < argc; ++i) {
    if (!std::strcmp(argv[i], "--trials") && i + 1 < argc) {
      trials = std::atoi(argv[++i]);
    } else if (!std::strcmp(argv[i], "--wrong-candidate-trials") && i + 1 < argc) {
      wrong_trials = std::atoi(argv[++i]);
    } else if (!std::strcmp(argv[i], "--quick")) {
      quick = true;
    } else {
      std::fprintf(stderr,
                   "usage: batch_accuracy [--trials N] [--wrong-candidate-trials N] [--quick]\n");
      return 2;
    }
  }
  const auto t0 = std::chrono::steady_clock::now();
  const std::vector<std::size_t> ns =
      quick ? std::vector<std::size_t>{100, 1000} : std::vector<std::size_t>{100, 1000, 10000};
  const double noises[] = {0.001, 0.01, 0.05};
  const double ks[] = {0.05, 0.15, 0.3};
  const char* kname[] = {"small", "medium", "large"};

  std::printf("### Method (c), noise on B only (%d trials per cell)\n\n", trials);
  std::printf(
      "Rotation error (rad) and translation error (relative): RMS / median over the answered "
      "trials; "
      "law = 1.1 s / (k sqrt n) (docs/math.md 6); wrong = rotation error > 0.5 rad.\n\n");
  std::printf(
      "| n | s | dispersion | rot RMS | rot median | law | RMS/law | tran RMS | tran median | "
      "wrong | refused |\n|---|---|---|---|---|---|---|---|---|---|---|\n");
  BatchOptions eigen;
  eigen.method = BatchMethod::kEigen;
  for (std::size_t n : ns) {
    for (double s : noises) {
      for (int ki = 0; ki < 3; ++ki) {
        BatchDataSpec spec;
        spec.n = n;
        spec.k = ks[ki];
        spec.noise_B = s;
        const Cell c = run_cell(spec, trials, eigen, 1000 * n + 17);
        const double law = 1.1 * s / (ks[ki] * std::sqrt(static_cast<double>(n)));
        std::printf("| %zu | %g | %s | %.2e | %.2e | %.2e | %.2f | %.2e | %.2e | %d | %d |\n", n, s,
                    kname[ki], rms_or_nan(c.rot), median(c.rot), law, rms_or_nan(c.rot) / law,
                    rms_or_nan(c.tra), median(c.tra), c.wrong, c.refused);
      }
    }
  }

  std::printf("\n### Method (c) vs (d) vs auto, n = 1000, s = 0.01 (%d trials)\n\n", trials);
  std::printf(
      "| spectrum | dispersion | (c) rot RMS | (d) rot RMS | auto rot RMS | auto + refine rot RMS "
      "| "
      "auto + refine tran RMS | auto chose (d) | auto refused |\n"
      "|---|---|---|---|---|---|---|---|---|\n");
  const Eigen::Vector3d shapes[] = {{1, 2, 3}, {1, 1.1, 3}, {1, 1, 3}};
  const char* sname[] = {"(1, 2, 3)", "(1, 1.1, 3)", "(1, 1, 3)"};
  for (int si = 0; si < 3; ++si) {
    for (int ki = 0; ki < 2; ++ki) {
      BatchDataSpec spec;
      spec.n = 1000;
      spec.k = ks[ki];
      spec.stds_shape = shapes[si];
      spec.noise_B = 0.01;
      BatchOptions oc, od, oa;
      oc.method = BatchMethod::kEigen;
      oc.force = true;
      od.method = BatchMethod::kMeanAxis;
      od.force = true;
      const Cell cc = run_cell(spec, trials, oc, 777);
      const Cell cd = run_cell(spec, trials, od, 777);
      const Cell ca = run_cell(spec, trials, oa, 777);
      BatchOptions orf;
      orf.refine = true;
      const Cell cr = run_cell(spec, trials, orf, 777);
      std::printf("| %s | %s | %.2e | %.2e | %.2e | %.2e | %.2e | %d/%d | %d |\n", sname[si],
                  kname[ki], rms_or_nan(cc.rot), rms_or_nan(cd.rot), rms_or_nan(ca.rot),
                  rms_or_nan(cr.rot), rms_or_nan(cr.tra), ca.used_d, trials - ca.refused,
                  ca.refused);
    }
  }

  std::printf(
      "\n### Translation with noise on both sides, n = 10000, s = 0.05, small dispersion\n\n");
  std::printf("| noise covariances | tran RMS | tran median | rot RMS |\n|---|---|---|---|\n");
  {
    BatchDataSpec spec;
    spec.n = quick ? 2000 : 10000;
    spec.k = 0.05;
    spec.noise_A = 0.05;
    spec.noise_B = 0.05;
    BatchOptions plain, given;
    plain.method = given.method = BatchMethod::kEigen;
    given.noise_A = axxb::testing::noise_covariance(0.05);
    given.noise_B = axxb::testing::noise_covariance(0.05);
    const Cell cp = run_cell(spec, trials, plain, 99);
    const Cell cg = run_cell(spec, trials, given, 99);
    std::printf("| not given | %.2e | %.2e | %.2e |\n", rms_or_nan(cp.tra), median(cp.tra),
                rms_or_nan(cp.rot));
    std::printf("| given (subtracted) | %.2e | %.2e | %.2e |\n", rms_or_nan(cg.tra), median(cg.tra),
                rms_or_nan(cg.rot));
  }

  std::printf("\n### Scaling law at larger n, method (c), s = 0.01 (%d trials)\n\n", trials);
  std::printf("| n | dispersion | rot RMS | law | RMS/law | wrong |\n|---|---|---|---|---|---|\n");
  for (std::size_t n :
       quick ? std::vector<std::size_t>{10000} : std::vector<std::size_t>{1000, 10000, 100000}) {
    for (int ki = 0; ki < 2; ++ki) {
      BatchDataSpec spec;
      spec.n = n;
      spec.k = ks[ki];
      spec.noise_B = 0.01;
      const Cell c = run_cell(spec, trials, eigen, 31 * n + 5);
      const double law = 1.1 * 0.01 / (ks[ki] * std::sqrt(static_cast<double>(n)));
      std::printf("| %zu | %s | %.2e | %.2e | %.2f | %d |\n", n, kname[ki], rms_or_nan(c.rot), law,
                  rms_or_nan(c.rot) / law, c.wrong);
    }
  }

  std::printf(
      "\n### Wide data (stds 0.6/1.2/1.8 rad), n = 10000, s = 0.001: smooth angle weights "
      "(%d trials)\n\n",
      trials);
  std::printf("| weights | rot RMS | rot median | tran RMS | refused |\n|---|---|---|---|---|\n");
  for (bool smooth : {false, true}) {
    BatchDataSpec spec;
    spec.n = quick ? 2000 : 10000;
    spec.k = 0.6;
    spec.noise_B = 0.001;
    BatchOptions o;
    o.mean.smooth_weights = smooth;
    o.mean.max_iterations = 300;
    const Cell c = run_cell(spec, trials, o, 4242);
    std::printf("| %s | %.2e | %.2e | %.2e | %d |\n", smooth ? "smooth (0.6 pi, 0.85 pi)" : "none",
                rms_or_nan(c.rot), median(c.rot), rms_or_nan(c.tra), c.refused);
  }

  std::printf("\n### Wrong-candidate count, n = 1000, %d seeded trials per cell, auto method\n\n",
              wrong_trials);
  std::printf("| s | dispersion | wrong | refused | rot RMS |\n|---|---|---|---|---|\n");
  for (double s : {0.01, 0.05}) {
    for (int ki = 0; ki < 3; ++ki) {
      BatchDataSpec spec;
      spec.n = 1000;
      spec.k = ks[ki];
      spec.noise_B = s;
      const Cell c = run_cell(spec, wrong_trials, BatchOptions{}, 5000);
      std::printf("| %g | %s | %d | %d | %.2e |\n", s, kname[ki], c.wrong, c.refused,
                  rms_or_nan(c.rot));
    }
  }
  const double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  std::printf("\n(%.1f s)\n", secs);
  return 0;
}
