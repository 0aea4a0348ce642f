// examples/shuffled_sets.cc: hand-eye calibration WITHOUT correspondence (the Batch method,
// Ma and Chirikjian's review, Section 3.8, docs/math.md 4). The hand motions A_i (hand frame) and
// eye motions B_j (eye frame) come as two unordered sets: the eye set is shuffled, so no B_j is
// known to pair with any A_i. The Batch method uses only the group means and covariances of the two
// sets.
//
// Prints the error of X = T_hand_eye on exact and on noisy sets; exits 1 if it is off.
#include <algorithm>
#include <cstdio>
#include <random>

#include "example_util.h"

int main() {
  using namespace axxb;
  std::mt19937_64 rng(42);
  const lie::Se3d X = examples::true_hand_eye();
  std::printf("shuffled_sets: X = T_hand_eye from unordered motion sets (Batch method)\n");
  std::printf("%-10s %6s %14s %14s %10s\n", "noise", "n", "rot err (rad)", "trans err (rel)",
              "method");
  bool ok = true;
  for (const double sigma : {0.0, 1e-3, 1e-2}) {
    const std::vector<lie::Se3d> A = examples::hand_motions(1000, rng);  // hand frame
    std::vector<lie::Se3d> B = examples::eye_motions(A, X, sigma, rng);  // eye frame
    std::shuffle(B.begin(), B.end(), rng);  // the correspondence is lost
    const Result<batch::BatchSolution> r = batch::solve_batch(A, B);
    if (!r) {
      std::printf("%-10g refused: %s: %s\n", sigma, to_string(r.error().code),
                  r.error().message.c_str());
      ok = false;
      continue;
    }
    const examples::Errors e = examples::errors(X, r->X);
    std::printf("%-10g %6zu %14.3e %14.3e %10s\n", sigma, A.size(), e.rotation, e.translation,
                batch::to_string(r->diagnostics.method_used));
    // Exact sets must give X to rounding; noisy ones to well within the noise level's effect.
    const double bound = sigma == 0 ? 1e-8 : 20 * sigma;
    ok = ok && e.rotation < bound && e.translation < 10 * bound;
  }
  std::printf("%s\n", ok ? "OK" : "FAILED");
  return ok ? 0 : 1;
}
