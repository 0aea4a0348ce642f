// examples/online_calibration.cc: X updated as motion pairs arrive one by one, with the gradient
// flow of Ackerman et al. (docs/math.md 13 (l); Ma and Chirikjian's review, Section 3.7;
// solvers::OnlineCalibrator). Each add(A_i, B_i) (A_i in the hand frame, B_i = X^-1 A_i X exp(eta)
// in the eye frame, 1 mrad / 1 mm noise) integrates the flow on the cost of the pairs so far;
// converge() finishes it. Park-Martin on all pairs is the reference.
//
// Prints the error of X after each batch of arrivals; exits 1 if the final X is off.
#include <cstdio>
#include <random>

#include "example_util.h"

int main() {
  using namespace axxb;
  std::mt19937_64 rng(5);
  const lie::Se3d X = examples::true_hand_eye();
  const std::vector<lie::Se3d> A = examples::hand_motions(40, rng);
  const std::vector<lie::Se3d> B = examples::eye_motions(A, X, 1e-3, rng);
  solvers::OnlineCalibrator online;  // starts at the identity
  std::printf("online_calibration: X = T_hand_eye from pairs arriving one at a time\n");
  std::printf("%6s %14s %14s\n", "pairs", "rot err (rad)", "trans err (rel)");
  for (std::size_t i = 0; i < A.size(); ++i) {
    const Result<lie::Se3d> x = online.add(A[i], B[i]);
    if (!x) {
      std::printf("add refused: %s\n", x.error().message.c_str());
      return 1;
    }
    if (i + 1 == 2 || i + 1 == 5 || (i + 1) % 10 == 0) {
      const examples::Errors e = examples::errors(X, *x);
      std::printf("%6zu %14.3e %14.3e\n", i + 1, e.rotation, e.translation);
    }
  }
  const Result<lie::Se3d> final_x = online.converge();
  const Result<solvers::HandEyeSolution> pm = solvers::solve(solvers::Method::kParkMartin, A, B);
  if (!final_x || !pm) {
    std::printf("refused: %s\n", (!final_x ? final_x.error().message : pm.error().message).c_str());
    return 1;
  }
  const examples::Errors e = examples::errors(X, *final_x);
  const examples::Errors e_pm = examples::errors(X, pm->X);
  std::printf("converged (pseudo-time %.3g): %.3e rad, %.3e; park-martin: %.3e rad, %.3e\n",
              online.time(), e.rotation, e.translation, e_pm.rotation, e_pm.translation);
  const bool ok = e.rotation < 1e-2 && e.translation < 5e-2;
  std::printf("%s\n", ok ? "OK" : "FAILED");
  return ok ? 0 : 1;
}
