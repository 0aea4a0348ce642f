// verdict_acceptance: how often calibrate() refuses GOOD data (docs/trust.md, docs/benchmarks.md
// "Verdict on good logs"). Simulates logs that determine X (general motion) with varied rates,
// time offsets, noise, gaps, outliers and stamp jitter, calibrates each with default options and
// counts the refusals, per failed check. Goal: at most 1 % refused.
//
// Usage: verdict_acceptance [--trials N] [--seed S]   (default 200 trials from seed 5000)
#include <cstdio>
#include <cstdlib>
#include <map>
#include <random>
#include <string>

#include "axxb/calibrate/calibrate.h"
#include "axxb/sim/simulate.h"
#include "support/sim_streams.h"

namespace {

using namespace axxb;

// One trial's simulation options, drawn from its seed.
sim::SimulationOptions draw(std::uint64_t seed, std::string* what) {
  std::mt19937_64 rng(seed);
  auto pick = [&](std::initializer_list<double> v) {
    return *(v.begin() + std::uniform_int_distribution<std::size_t>(0, v.size() - 1)(rng));
  };
  sim::SimulationOptions o;
  o.seed = seed;
  o.hand = sim::StreamOptions::at_rate(pick({50, 100, 200, 400}));
  o.eye = sim::StreamOptions::at_rate(pick({10, 20, 30, 60}));
  o.hand.duration = o.eye.duration = 30;
  o.time_offset = std::uniform_real_distribution<double>(-5, 5)(rng);
  const double noise = pick({1e-4, 1e-3, 3e-3});
  const double outliers = pick({0, 0, 0.02});
  const double jitter = pick({0, 0, 1e-3});
  const int gaps = static_cast<int>(pick({0, 0, 1, 2}));
  for (sim::StreamOptions* s : {&o.hand, &o.eye}) {
    s->rotation_noise = s->translation_noise = noise;
    s->outlier_fraction = outliers;
    s->jitter_std = jitter;
    s->random_gaps = gaps;
    s->random_gap_length = 3;
  }
  char buf[200];
  std::snprintf(buf, sizeof buf,
                "hand %g Hz, eye %g Hz, tau %.3f s, noise %g, outliers %g, "
                "jitter %g s, %d gaps",
                o.hand.rate_hz, o.eye.rate_hz, o.time_offset, noise, outliers, jitter, gaps);
  *what = buf;
  return o;
}

}  // namespace

int main(int argc, char** argv) {
  int trials = 200;
  std::uint64_t seed0 = 5000;
  for (int i = 1; i + 1 < argc; i += 2) {
    const std::string a = argv[i];
    if (a == "--trials") trials = std::atoi(argv[i + 1]);
    if (a == "--seed") seed0 = std::strtoull(argv[i + 1], nullptr, 10);
  }
  int refused = 0, errors = 0;
  std::map<std::string, int> failed;
  for (int t = 0; t < trials; ++t) {
    std::string what;
    const sim::SimulationOptions o = draw(seed0 + static_cast<std::uint64_t>(t), &what);
    const sim::SimulationResult s = testing::simulate_or_throw(o);
    calibrate::CalibrateOptions co;
    co.force = true;  // to see which checks fail
    const Result<calibrate::Calibration> r =
        calibrate::calibrate(testing::to_stream(s.hand), testing::to_stream(s.eye), co);
    if (!r.ok()) {
      ++errors;
      std::printf("trial %d (%s): error %s: %s\n", t, what.c_str(), to_string(r.error().code),
                  r.error().message.substr(0, 200).c_str());
      continue;
    }
    if (r->verdict.ok()) continue;
    ++refused;
    std::printf("trial %d (%s): refused: %s\n", t, what.c_str(),
                r->verdict.failures().substr(0, 300).c_str());
    for (const Check& c : r->verdict.checks) {
      if (!c.ok && !c.warning) ++failed[c.name];
    }
  }
  std::printf("\n| trials | refused by the verdict | refused before the fit (errors) | total |\n");
  std::printf("| --- | --- | --- | --- |\n");
  std::printf("| %d | %d | %d | %d (%.1f %%) |\n", trials, refused, errors, refused + errors,
              100.0 * (refused + errors) / trials);
  for (const auto& [name, n] : failed) std::printf("failed check %s: %d\n", name.c_str(), n);
  return 0;
}
