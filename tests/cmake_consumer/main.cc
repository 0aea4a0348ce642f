// tests/cmake_consumer/main.cc: solves a small exact AX = XB through the installed package
// (only <axxb/axxb.h>), with Park-Martin on the pairs and the Batch method on the shuffled set,
// and checks both answers against the truth. Exit 0 when both recover X to 1e-8.
#include <axxb/axxb.h>

#include <algorithm>
#include <cstdio>
#include <random>
#include <vector>

int main() {
  using namespace axxb;
  const lie::Se3d X = lie::Se3d::exp((Vector6d() << 0.4, -0.9, 1.3, 0.05, -0.12, 0.08).finished());
  std::mt19937_64 rng(1);
  const Vector6d mu = (Vector6d() << 0.3, 0.2, -0.1, 0.1, 0.0, 0.05).finished();
  const Vector6d s = (Vector6d() << 0.25, 0.45, 0.7, 0.1, 0.2, 0.3).finished();
  std::vector<lie::Se3d> A, B;
  for (int i = 0; i < 100; ++i) {
    A.push_back(lie::Se3d::exp(mu + s.cwiseProduct(stats::standard_normal_vector<6>(rng))));
    B.push_back(X.inverse() * A.back() * X);  // exact: A_i X = X B_i
  }
  const Result<solvers::HandEyeSolution> pm = solvers::solve(solvers::Method::kParkMartin, A, B);
  std::shuffle(B.begin(), B.end(), rng);
  const Result<batch::BatchSolution> bt = batch::solve_batch(A, B);
  if (!pm || !bt) {
    std::fprintf(stderr, "consumer: refused: %s\n",
                 (!pm ? pm.error().message : bt.error().message).c_str());
    return 1;
  }
  const double e_pm = lie::rotation_error(X.so3(), pm->X.so3());
  const double e_bt = lie::rotation_error(X.so3(), bt->X.so3());
  const double t_pm = lie::translation_error(X.translation(), pm->X.translation());
  const double t_bt = lie::translation_error(X.translation(), bt->X.translation());
  std::printf("consumer: park-martin %.2e rad %.2e rel, batch %.2e rad %.2e rel\n", e_pm, t_pm,
              e_bt, t_bt);
  return std::max({e_pm, e_bt, t_pm, t_bt}) < 1e-8 ? 0 : 1;
}
