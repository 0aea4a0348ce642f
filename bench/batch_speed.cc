// batch_speed: end-to-end time of the Batch method on N motions per side (default 1e6), read
// from files, against the time to merely parse the two files (docs/benchmarks.md).
//
// Usage: batch_speed [--n N] [--repeats R] [--dir DIR]
// Writes DIR/batch_speed_A.txt and _B.txt (xyz + quaternion, 7 columns, shortest round-trip
// digits) from the docs/math.md 6 data (k = 0.15, noise 0.01 on B), then reports the best of R runs
// of: parse both files (axxb::io::read_pose_file), solve (axxb::batch::solve_batch, default
// options), and both in sequence. Wall-clock times; the machine's other load is not controlled.
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <ctime>
#include <string>

#include "axxb/batch/batch.h"
#include "axxb/io/pose_io.h"
#include "axxb/lie/metrics.h"
#include "batch/batch_data.h"

namespace {
double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}
/// CPU time of the whole process (all threads), seconds.
double cpu_seconds() {
  timespec t{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &t);
  return static_cast<double>(t.tv_sec) + 1e-9 * static_cast<double>(t.tv_nsec);
}
}  // namespace

int main(int argc, char** argv) {
  std::size_t n = 1000000;
  int repeats = 3;
  std::string dir = "/tmp";
  for (int i = 1; i < argc; ++i) {
    if (!std::strcmp(argv[i], "--n") && i + 1 < argc) {
      n = static_cast<std::size_t>(std::atof(argv[++i]));
    } else if (!std::strcmp(argv[i], "--repeats") && i + 1 < argc) {
      repeats = std::atoi(argv[++i]);
    } else if (!std::strcmp(argv[i], "--dir") && i + 1 < argc) {
      dir = argv[++i];
    } else {
      std::fprintf(stderr, "usage: batch_speed [--n N] [--repeats R] [--dir DIR]\n");
      return 2;
    }
  }
  axxb::testing::BatchDataSpec spec;
  spec.n = n;
  spec.k = 0.15;
  spec.noise_B = 0.01;
  const auto d = axxb::testing::make_batch_data(spec, 2024);
  const std::string fa = dir + "/batch_speed_A.txt", fb = dir + "/batch_speed_B.txt";
  axxb::io::write_pose_file(fa, d.A, {}, axxb::io::PoseFormat::kXyzQuat7);
  axxb::io::write_pose_file(fb, d.B, {}, axxb::io::PoseFormat::kXyzQuat7);

  double parse_best = 1e300, solve_best = 1e300, total_best = 1e300;
  double parse_cpu = 1e300, solve_cpu = 1e300, total_cpu = 1e300;
  double rot_err = 0;
  for (int r = 0; r < repeats; ++r) {
    auto t0 = std::chrono::steady_clock::now();
    double c0 = cpu_seconds();
    const auto la = axxb::io::read_pose_file(fa);
    const auto lb = axxb::io::read_pose_file(fb);
    parse_best = std::min(parse_best, seconds_since(t0));
    parse_cpu = std::min(parse_cpu, cpu_seconds() - c0);

    t0 = std::chrono::steady_clock::now();
    c0 = cpu_seconds();
    const auto sol = axxb::batch::solve_batch(la.poses, lb.poses);
    solve_best = std::min(solve_best, seconds_since(t0));
    solve_cpu = std::min(solve_cpu, cpu_seconds() - c0);
    if (!sol) {
      std::fprintf(stderr, "batch_speed: %s\n", sol.error().message.c_str());
      return 1;
    }
    rot_err = axxb::lie::rotation_error(d.X.so3(), sol->X.so3());

    t0 = std::chrono::steady_clock::now();
    c0 = cpu_seconds();
    const auto la2 = axxb::io::read_pose_file(fa);
    const auto lb2 = axxb::io::read_pose_file(fb);
    const auto sol2 = axxb::batch::solve_batch(la2.poses, lb2.poses);
    total_best = std::min(total_best, seconds_since(t0));
    total_cpu = std::min(total_cpu, cpu_seconds() - c0);
    if (!sol2) return 1;
  }
  std::printf(
      "| motions per side | time | parse both files (s) | solve (s) | end to end (s) | "
      "end to end / parse |\n|---|---|---|---|---|---|\n");
  std::printf("| %zu | wall | %.3f | %.3f | %.3f | %.2f |\n", n, parse_best, solve_best, total_best,
              total_best / parse_best);
  std::printf("| %zu | CPU | %.3f | %.3f | %.3f | %.2f |\n", n, parse_cpu, solve_cpu, total_cpu,
              total_cpu / parse_cpu);
  std::printf("\nbest of %d runs; rotation error of the solve %.1e rad\n", repeats, rot_err);
  std::remove(fa.c_str());
  std::remove(fb.c_str());
  return 0;
}
