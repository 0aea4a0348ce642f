// examples/unsynchronized_streams.cc: two pose logs on their own clocks, without correspondence.
// axxb::sim simulates a hand log P(t) = T_base_hand at 100 Hz and an eye log Q = T_world_eye =
// W P(s + tau) X at 30 Hz whose stamps s are offset by tau (an eye pose stamped s was taken at
// hand time s + tau), with 1 mrad / 1 mm noise. Then:
//  1. invariants::estimate_time_offset finds tau from invariant signals of both streams, which
//     need neither X nor W (docs/math.md 7 (ii));
//  2. (when the calibrate module is built) calibrate::calibrate runs the whole pipeline and
//     returns X = T_hand_eye, W = T_world_base and the refined tau.
//
// Prints the truth, the estimates and their errors; exits 1 if they are off.
#include <cmath>
#include <cstdio>

#include "axxb/axxb.h"
#ifdef AXXB_EXAMPLES_HAVE_CALIBRATE
#include "axxb/calibrate/calibrate.h"
#endif

int main() {
  using namespace axxb;
  sim::SimulationOptions so;
  so.seed = 11;
  so.hand.duration = 20;  // s
  so.eye.duration = 20;
  so.time_offset = 0.1234;  // s
  const Result<sim::SimulationResult> simulated = sim::simulate(so);
  if (!simulated) {
    std::printf("simulation failed: %s\n", simulated.error().message.c_str());
    return 1;
  }
  const sim::SimulationResult& s = *simulated;
  invariants::PoseStream hand{s.hand.stamps, s.hand.poses};  // hand clock
  invariants::PoseStream eye{s.eye.stamps, s.eye.poses};     // eye clock
  std::printf("unsynchronized_streams: hand %zu poses at %.0f Hz, eye %zu poses at %.0f Hz\n",
              hand.size(), so.hand.rate_hz, eye.size(), so.eye.rate_hz);
  std::printf("truth: tau = %.4f s\n", so.time_offset);

  bool ok = true;
  const Result<invariants::TimeAlignment> aligned = invariants::estimate_time_offset(hand, eye);
  if (!aligned) {
    std::printf("alignment refused: %s\n", aligned.error().message.c_str());
    return 1;
  }
  std::printf(
      "1. time alignment (%s signal, ZNCC peak %.3f): tau = %.4f s, error %.2e s\n",
      aligned->signal == invariants::InvariantSignal::kRotation ? "rotation" : "translation",
      aligned->peak, aligned->offset, std::abs(aligned->offset - so.time_offset));
  ok = ok && std::abs(aligned->offset - so.time_offset) < 5e-3;

#ifdef AXXB_EXAMPLES_HAVE_CALIBRATE
  const Result<calibrate::Calibration> cal = calibrate::calibrate(hand, eye);
  if (!cal) {
    std::printf("calibrate refused: %s\n", cal.error().message.c_str());
    return 1;
  }
  const double rot = lie::rotation_error(s.X.so3(), cal->X.so3());
  const double trans = lie::translation_error(s.X.translation(), cal->X.translation());
  std::printf(
      "2. calibrate (initial X from %s): X rotation error %.2e rad, translation error "
      "%.2e (relative), tau = %.5f s (error %.2e s), %zu/%zu inliers\n",
      axxb::calibrate::to_string(cal->diagnostics.initial_route), rot, trans, cal->time_offset,
      std::abs(cal->time_offset - so.time_offset), cal->inliers, cal->correspondences);
  ok = ok && rot < 5e-3 && trans < 5e-2 && std::abs(cal->time_offset - so.time_offset) < 2e-3;
#else
  std::printf("2. calibrate: not built (no calibrate/ module); alignment only\n");
#endif
  std::printf("%s\n", ok ? "OK" : "FAILED");
  return ok ? 0 : 1;
}
