// tests/support/sim_streams.h: simulated logs as the pose streams calibrate reads, for the
// calibrate and report tests.
#pragma once

#include <cmath>
#include <stdexcept>
#include <utility>
#include <vector>

#include "axxb/invariants/stream.h"
#include "axxb/sim/simulate.h"

namespace axxb::testing {

/// The stamps and poses of one simulated log as a PoseStream.
inline invariants::PoseStream to_stream(const sim::StreamSamples& s) {
  invariants::PoseStream p;
  p.t = s.stamps;
  p.pose = s.poses;
  return p;
}

/// sim::simulate(o), throwing on an error (a test setup that cannot fail quietly).
inline sim::SimulationResult simulate_or_throw(const sim::SimulationOptions& o) {
  Result<sim::SimulationResult> r = sim::simulate(o);
  if (!r.ok()) throw std::runtime_error("simulate failed: " + r.error().message);
  return std::move(r).value();
}

/// Root mean square of v.
inline double rms(const std::vector<double>& v) {
  double s = 0;
  for (double x : v) s += x * x;
  return std::sqrt(s / static_cast<double>(v.size()));
}

}  // namespace axxb::testing
