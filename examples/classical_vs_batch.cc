// examples/classical_vs_batch.cc: the classical paired solver (Park-Martin, Ma and Chirikjian's
// review, Section 3.2) against the Batch method (docs/math.md 2-4; Ma and Chirikjian's review,
// Section 3.8) on the same motions. Park-Martin needs the correspondence A_i <-> B_i; Batch gets
// the eye set shuffled. With exact pairs both recover X to rounding; with noise Park-Martin uses
// the pairing and is more accurate, Batch pays for not knowing it.
//
// Prints both errors per noise level; exits 1 if either is off.
#include <algorithm>
#include <cstdio>
#include <random>

#include "example_util.h"

int main() {
  using namespace axxb;
  std::mt19937_64 rng(7);
  const lie::Se3d X = examples::true_hand_eye();
  std::printf("classical_vs_batch: X = T_hand_eye, 500 motion pairs, rotation error (rad)\n");
  std::printf("%-10s %14s %14s\n", "noise", "park-martin", "batch");
  bool ok = true;
  for (const double sigma : {0.0, 1e-3, 5e-3}) {
    const std::vector<lie::Se3d> A = examples::hand_motions(500, rng);
    const std::vector<lie::Se3d> B = examples::eye_motions(A, X, sigma, rng);
    const Result<solvers::HandEyeSolution> pm = solvers::solve(solvers::Method::kParkMartin, A, B);
    std::vector<lie::Se3d> B_shuffled = B;
    std::shuffle(B_shuffled.begin(), B_shuffled.end(), rng);
    const Result<batch::BatchSolution> bt = batch::solve_batch(A, B_shuffled);
    if (!pm || !bt) {
      std::printf("%-10g refused: %s\n", sigma,
                  (!pm ? pm.error().message : bt.error().message).c_str());
      ok = false;
      continue;
    }
    const examples::Errors e_pm = examples::errors(X, pm->X);
    const examples::Errors e_bt = examples::errors(X, bt->X);
    std::printf("%-10g %14.3e %14.3e\n", sigma, e_pm.rotation, e_bt.rotation);
    const double bound = sigma == 0 ? 1e-8 : 20 * sigma;
    ok = ok && e_pm.rotation < bound && e_bt.rotation < bound;
  }
  std::printf("%s\n", ok ? "OK" : "FAILED");
  return ok ? 0 : 1;
}
