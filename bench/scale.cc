// scale: calibration time and memory against the cost of reading the input (docs/benchmarks.md
// "Scale (bench/scale)"; issue "Calibrate at the speed of reading its input"). For each log
// length it simulates a hand and an eye log (axxb::sim, general motion, 1 mrad / 1 mm noise),
// writes them as TUM files (axxb::io) and measures side by side:
//   (a) a plain parse of both files: read(2) in 1 MiB chunks and std::from_chars of every
//       number, the floor any reader pays (best of 3);
//   (b) axxb's reader, io::read_pose_file of both files (best of 3);
//   (c) `axxb calibrate --hand H --eye E --out J` as the CLI runs it, in a child process: wall
//       time and peak resident memory (wait4, ru_maxrss), diagnostics.stage_seconds from its JSON,
//       and its error against the simulation's truth next to the reported 1-sigma.
// Prints two Markdown tables (speed and memory; seconds per stage).
//
// Usage: scale [--full] [--dir DIR] [--seed S]
//   default logs: 60 s and 600 s at hand 200 Hz / eye 30 Hz;
//   --full adds 1 h at 200 Hz / 30 Hz and 30 min at 1 kHz / 30 Hz.
//   DIR (default /tmp/axxb_scale) holds the written logs and the JSON results.
#include <fcntl.h>
#include <sys/resource.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <charconv>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <limits>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "axxb/io/pose_io.h"
#include "axxb/lie/se3.h"
#include "axxb/sim/simulate.h"

#ifndef AXXB_CLI_PATH
#error "AXXB_CLI_PATH (the axxb executable) must be defined by the build"
#endif

namespace {

using namespace axxb;
using Clock = std::chrono::steady_clock;

struct Case {
  std::string name;
  double duration;  // s
  double hand_hz, eye_hz;
};

double seconds_since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

// (a) The floor: read(2) the file in 1 MiB chunks (as axxb's reader does, so neither pays for
// holding the whole file) and std::from_chars every number of the complete lines in each chunk
// ('#' lines skipped). Returns the sum of the numbers (so nothing is optimized away); *count
// gets how many were parsed.
double plain_parse(const std::string& path, std::size_t* count) {
  const int fd = ::open(path.c_str(), O_RDONLY);
  if (fd < 0) throw std::runtime_error("cannot open " + path);
  std::vector<char> buf(1 << 20);
  std::size_t held = 0;  // bytes of an incomplete line carried to the front
  double sum = 0;
  std::size_t n = 0;
  bool eof = false;
  while (!eof) {
    const ssize_t r = ::read(fd, buf.data() + held, buf.size() - held);
    if (r < 0) throw std::runtime_error(path + ": read failed");
    eof = r == 0;
    const std::size_t size = held + static_cast<std::size_t>(r);
    std::size_t last = size;  // parse [0, last): up to the last newline, all at the end
    if (!eof) {
      while (last > 0 && buf[last - 1] != '\n') --last;
      if (last == 0) throw std::runtime_error(path + ": line longer than 1 MiB");
    }
    const char* p = buf.data();
    const char* const end = p + last;
    while (p < end) {
      if (*p == '#') {  // comment line
        while (p < end && *p != '\n') ++p;
        continue;
      }
      if (*p == ' ' || *p == '\t' || *p == '\n' || *p == '\r' || *p == ',') {
        ++p;
        continue;
      }
      double x = 0;
      const auto res = std::from_chars(p, end, x);
      if (res.ec != std::errc()) throw std::runtime_error(path + ": not a number");
      sum += x;
      ++n;
      p = res.ptr;
    }
    held = size - last;
    std::copy(buf.begin() + static_cast<std::ptrdiff_t>(last),
              buf.begin() + static_cast<std::ptrdiff_t>(size), buf.begin());
  }
  ::close(fd);
  *count = n;
  return sum;
}

// Best of `reps` wall times of f().
template <class F>
double best_of(int reps, F&& f) {
  double best = std::numeric_limits<double>::infinity();
  for (int i = 0; i < reps; ++i) {
    const auto t0 = Clock::now();
    f();
    best = std::min(best, seconds_since(t0));
  }
  return best;
}

struct ChildRun {
  int exit_code = -1;
  double seconds = 0;
  double peak_mb = 0;  // ru_maxrss of the child
  double cpu_s = 0;    // user + system CPU time of the child
};

// Runs argv as a child process (stdout to /dev/null; stderr passes through) and waits for it.
ChildRun run_child(const std::vector<std::string>& args) {
  std::vector<char*> argv;
  for (const std::string& a : args) argv.push_back(const_cast<char*>(a.c_str()));
  argv.push_back(nullptr);
  ChildRun run;
  const auto t0 = Clock::now();
  const pid_t pid = ::fork();
  if (pid < 0) throw std::runtime_error("fork failed");
  if (pid == 0) {
    const int null = ::open("/dev/null", O_WRONLY);
    if (null >= 0) ::dup2(null, 1);
    ::execv(argv[0], argv.data());
    ::_exit(127);
  }
  int status = 0;
  struct rusage ru {};
  if (::wait4(pid, &status, 0, &ru) != pid) throw std::runtime_error("wait4 failed");
  run.seconds = seconds_since(t0);
  run.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
  run.peak_mb = static_cast<double>(ru.ru_maxrss) / 1024.0;  // Linux: kilobytes
  run.cpu_s = static_cast<double>(ru.ru_utime.tv_sec + ru.ru_stime.tv_sec) +
              1e-6 * static_cast<double>(ru.ru_utime.tv_usec + ru.ru_stime.tv_usec);
  return run;
}

lie::Se3d pose_from_json(const nlohmann::json& j) {
  Eigen::Matrix4d M;
  for (int r = 0; r < 4; ++r)
    for (int c = 0; c < 4; ++c) M(r, c) = j["matrix"][r][c].get<double>();
  return lie::Se3d(lie::So3d::project(M.topLeftCorner<3, 3>()), M.topRightCorner<3, 1>());
}

// The stages calibrate reports, in pipeline order.
const std::vector<std::string> kStages = {"read",       "align",  "conventions", "seed",
                                          "correspond", "refine", "uncertainty", "residuals",
                                          "halves",     "checks"};

struct Row {
  std::string name;
  std::size_t hand_poses = 0, eye_poses = 0;
  double mb = 0;  // both files
  double parse_s = 0, reader_s = 0;
  ChildRun cal;
  bool have_json = false;
  bool verdict_ok = false;
  double rot_err_deg = NAN, trans_err_mm = NAN, rot_sigma_deg = NAN, trans_sigma_mm = NAN;
  double tau_err_ms = NAN, tau_sigma_ms = NAN;
  std::map<std::string, double> stages;
};

}  // namespace

int main(int argc, char** argv) {
  bool full = false;
  std::string dir = "/tmp/axxb_scale";
  std::uint64_t seed = 1;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--full") full = true;
    if (a == "--dir" && i + 1 < argc) dir = argv[++i];
    if (a == "--seed" && i + 1 < argc) seed = std::strtoull(argv[++i], nullptr, 10);
  }
  std::vector<Case> cases = {{"60 s, 200/30 Hz", 60, 200, 30}, {"600 s, 200/30 Hz", 600, 200, 30}};
  if (full) {
    cases.push_back({"1 h, 200/30 Hz", 3600, 200, 30});
    cases.push_back({"30 min, 1000/30 Hz", 1800, 1000, 30});
  }
  ::mkdir(dir.c_str(), 0755);

  std::vector<Row> rows;
  for (std::size_t ci = 0; ci < cases.size(); ++ci) {
    const Case& c = cases[ci];
    Row row;
    row.name = c.name;
    const std::string tag = dir + "/case" + std::to_string(ci);
    const std::string hand_path = tag + "_hand.tum", eye_path = tag + "_eye.tum";
    const std::string json_path = tag + "_calibrate.json";

    sim::SimulationOptions o;
    o.seed = seed + ci;
    o.hand = sim::StreamOptions::at_rate(c.hand_hz);
    o.eye = sim::StreamOptions::at_rate(c.eye_hz);
    o.hand.duration = o.eye.duration = c.duration;
    auto t0 = Clock::now();
    const Result<sim::SimulationResult> sr = sim::simulate(o);
    if (!sr.ok()) {
      std::fprintf(stderr, "%s: simulate failed: %s\n", c.name.c_str(), sr.error().message.c_str());
      return 1;
    }
    const sim::SimulationResult& s = *sr;
    io::write_tum_file(hand_path, s.hand.stamps, s.hand.poses);
    io::write_tum_file(eye_path, s.eye.stamps, s.eye.poses);
    std::fprintf(stderr, "%s: simulated and written in %.1f s\n", c.name.c_str(),
                 seconds_since(t0));
    struct stat st {};
    double bytes = 0;
    if (::stat(hand_path.c_str(), &st) == 0) bytes += static_cast<double>(st.st_size);
    if (::stat(eye_path.c_str(), &st) == 0) bytes += static_cast<double>(st.st_size);
    row.mb = bytes / 1e6;

    // (a) plain parse and (b) the reader, both files, best of 3 (the files are in the page
    // cache after writing, for all three measurements alike).
    volatile double sink = 0;
    std::size_t numbers = 0;
    row.parse_s = best_of(3, [&] {
      std::size_t nh = 0, ne = 0;
      sink = sink + plain_parse(hand_path, &nh) + plain_parse(eye_path, &ne);
      numbers = nh + ne;
    });
    row.reader_s = best_of(3, [&] {
      const io::PoseLog h = io::read_pose_file(hand_path);
      const io::PoseLog e = io::read_pose_file(eye_path);
      row.hand_poses = h.poses.size();
      row.eye_poses = e.poses.size();
    });
    if (numbers != 8 * (row.hand_poses + row.eye_poses)) {
      std::fprintf(stderr, "%s: plain parse saw %zu numbers, reader %zu poses\n", c.name.c_str(),
                   numbers, row.hand_poses + row.eye_poses);
    }

    // (c) the CLI, as a child process.
    std::remove(json_path.c_str());
    row.cal = run_child(
        {AXXB_CLI_PATH, "calibrate", "--hand", hand_path, "--eye", eye_path, "--out", json_path});
    std::ifstream jf(json_path);
    if (row.cal.exit_code == 0 && jf) {
      const nlohmann::json j = nlohmann::json::parse(jf);
      row.have_json = true;
      row.verdict_ok = j["verdict"].value("ok", false);
      const lie::Se3d X = pose_from_json(j["X"]);
      row.rot_err_deg = (s.X.so3().inverse() * X.so3()).log().norm() * 180 / kPi;
      row.trans_err_mm = (X.translation() - s.X.translation()).norm() * 1000;
      if (!j["covariance"].is_null()) {
        double vr = 0, vt = 0;
        for (int k = 0; k < 3; ++k) {
          vr += j["covariance"][k][k].get<double>();
          vt += j["covariance"][k + 3][k + 3].get<double>();
        }
        row.rot_sigma_deg = std::sqrt(vr) * 180 / kPi;
        row.trans_sigma_mm = std::sqrt(vt) * 1000;
      }
      row.tau_err_ms = (j["time_offset"].get<double>() - o.time_offset) * 1000;
      if (j["time_offset_std"].is_number()) {
        row.tau_sigma_ms = j["time_offset_std"].get<double>() * 1000;
      }
      for (const auto& [k, v] : j["diagnostics"]["stage_seconds"].items()) {
        row.stages[k] = v.get<double>();
      }
    } else {
      std::fprintf(stderr, "%s: axxb calibrate exited with %d\n", c.name.c_str(),
                   row.cal.exit_code);
    }
    std::fprintf(stderr, "%s: parse %.3f s, reader %.3f s, calibrate %.2f s, %.0f MB\n",
                 c.name.c_str(), row.parse_s, row.reader_s, row.cal.seconds, row.cal.peak_mb);
    rows.push_back(row);
  }

  std::printf(
      "| log | poses (hand + eye) | files MB | plain parse s | reader s | calibrate s | "
      "calibrate CPU s | calibrate / parse | peak MB | exit |\n");
  std::printf("|---|---|---|---|---|---|---|---|---|---|\n");
  for (const Row& r : rows) {
    std::printf("| %s | %zu + %zu | %.1f | %.3f | %.3f | %.2f | %.2f | %.1f | %.0f | %d |\n",
                r.name.c_str(), r.hand_poses, r.eye_poses, r.mb, r.parse_s, r.reader_s,
                r.cal.seconds, r.cal.cpu_s, r.cal.seconds / r.parse_s, r.cal.peak_mb,
                r.cal.exit_code);
  }

  std::printf(
      "\n| log | verdict | rotation error deg | 1-sigma deg | translation error mm | 1-sigma mm | "
      "offset error ms | 1-sigma ms |\n");
  std::printf("|---|---|---|---|---|---|---|---|\n");
  for (const Row& r : rows) {
    if (!r.have_json) {
      std::printf("| %s | no result | | | | | | |\n", r.name.c_str());
      continue;
    }
    std::printf("| %s | %s | %.4f | %.4f | %.3f | %.3f | %.3f | %.3f |\n", r.name.c_str(),
                r.verdict_ok ? "ok" : "refused", r.rot_err_deg, r.rot_sigma_deg, r.trans_err_mm,
                r.trans_sigma_mm, r.tau_err_ms, r.tau_sigma_ms);
  }

  // Stage seconds: the known stages in order, then any others calibrate reports.
  std::vector<std::string> names = kStages;
  for (const Row& r : rows)
    for (const auto& [k, v] : r.stages)
      if (std::find(names.begin(), names.end(), k) == names.end()) names.push_back(k);
  std::printf("\n| log |");
  for (const std::string& n : names) std::printf(" %s |", n.c_str());
  std::printf(" sum | largest |\n|---|");
  for (std::size_t i = 0; i < names.size(); ++i) std::printf("---|");
  std::printf("---|---|\n");
  for (const Row& r : rows) {
    std::printf("| %s |", r.name.c_str());
    double sum = 0, largest = -1;
    std::string largest_name = "-";
    for (const std::string& n : names) {
      const auto it = r.stages.find(n);
      if (it == r.stages.end()) {
        std::printf(" - |");
        continue;
      }
      std::printf(" %.3f |", it->second);
      sum += it->second;
      if (it->second > largest) {
        largest = it->second;
        largest_name = n;
      }
    }
    std::printf(" %.2f | %s |\n", sum, largest_name.c_str());
  }
  // The machine's load while this ran (the figures are wall times).
  std::ifstream load("/proc/loadavg");
  std::string l1, l5, l15;
  if (load >> l1 >> l5 >> l15) {
    std::printf("\nload average at the end: %s %s %s\n", l1.c_str(), l5.c_str(), l15.c_str());
  }
  return 0;
}
