// examples/mean_and_covariance.cc: group mean and covariance on SE(3) (docs/math.md 2; Ma and
// Chirikjian's review, Eqs. 50-51, docs/math.md 2). Poses H_i = M exp(L n_i), n_i ~ N(0, I6), are
// drawn around a known mean M (T_world_body, rad and m) with covariance Sigma = L L^T in (omega, v)
// order; the estimate must recover both, up to the sampling error of n = 5000 draws.
//
// Prints the mean's error and the covariance's diagonal; exits 1 if either is off.
#include <cmath>
#include <cstdio>
#include <random>

#include "example_util.h"

int main() {
  using namespace axxb;
  std::mt19937_64 rng(3);
  const lie::Se3d M = lie::Se3d::exp((Vector6d() << 0.5, -0.2, 0.9, 1.0, 2.0, -0.5).finished());
  const Vector6d s = (Vector6d() << 0.05, 0.1, 0.2, 0.01, 0.02, 0.05).finished();
  const Matrix6d Sigma_true = s.cwiseProduct(s).asDiagonal();
  std::vector<lie::Se3d> H;
  for (int i = 0; i < 5000; ++i) {
    H.push_back(M * lie::Se3d::exp(s.cwiseProduct(stats::standard_normal_vector<6>(rng))));
  }
  const Result<stats::MeanResult> r = stats::mean_and_covariance(H);
  if (!r) {
    std::printf("refused: %s\n", r.error().message.c_str());
    return 1;
  }
  const examples::Errors e = examples::errors(M, r->mean);
  std::printf("mean_and_covariance: %zu poses, %d iterations, converged %s\n", H.size(),
              r->iterations, r->converged ? "yes" : "no");
  std::printf("mean: rotation error %.3e rad, translation error %.3e (relative)\n", e.rotation,
              e.translation);
  std::printf("%-8s %12s %12s\n", "", "Sigma_ii", "true");
  const char* names[6] = {"omega_x", "omega_y", "omega_z", "v_x", "v_y", "v_z"};
  double worst = 0;
  for (int i = 0; i < 6; ++i) {
    std::printf("%-8s %12.4e %12.4e\n", names[i], r->covariance(i, i), Sigma_true(i, i));
    worst = std::max(worst, std::abs(r->covariance(i, i) / Sigma_true(i, i) - 1));
  }
  // 5000 draws: the relative standard error of a variance is sqrt(2/n) = 2%; allow 5 sigma.
  const bool ok = e.rotation < 0.01 && worst < 0.1;
  std::printf("%s\n", ok ? "OK" : "FAILED");
  return ok ? 0 : 1;
}
