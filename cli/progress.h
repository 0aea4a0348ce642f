// cli/progress.h: progress of long runs on stderr. A line "axxb calibrate: refinement (robust)
// 62% 3.4 s" that updates in place (carriage return) while the run lasts, shown only when stderr
// is a terminal, --quiet is not given, and the run has lasted longer than a delay (1 s), so that
// quick runs and captured stderr (tests, pipes, log files) stay clean. The line is erased when
// the run ends, before any result or warning is printed.
#pragma once

#include <chrono>
#include <condition_variable>
#include <functional>
#include <mutex>
#include <ostream>
#include <string>
#include <thread>

namespace axxb::cli {

/// True when file descriptor `fd` is a terminal (isatty).
bool is_terminal(int fd);

/// The delay before a progress line appears: the environment variable AXXB_PROGRESS_DELAY
/// (seconds, finite and >= 0; the tests set 0) or else 1 s.
std::chrono::duration<double> progress_delay();

/// The text of one progress line (no carriage return): "axxb COMMAND: STAGE NN% T.T s", the
/// percentage omitted when fraction is not in [0, 1], e.g.
/// progress_line("calibrate", "time alignment", 0.25, 1.53) == "axxb calibrate: time alignment
/// 25% 1.5 s".
std::string progress_line(const std::string& command, const std::string& stage, double fraction,
                          double elapsed_seconds);

/// Shows the progress of one run. While enabled, a background thread redraws the line on `out`
/// every 0.1 s once `delay` has passed since construction ("\r" + line + erase-to-end-of-line);
/// the destructor (or finish()) stops it and erases the line if one was drawn. Disabled: does
/// nothing at all. update() may be called from any thread.
class Progress {
 public:
  /// enabled: typically `is_terminal(2) && !quiet()` (cli/common.h).
  Progress(std::string command, bool enabled, std::ostream& out,
           std::chrono::duration<double> delay = progress_delay());
  ~Progress();
  Progress(const Progress&) = delete;
  Progress& operator=(const Progress&) = delete;

  /// The current stage and the fraction of the whole run done (0..1; outside: not shown).
  void update(const std::string& stage, double fraction);
  /// A callback for calibrate::CalibrateOptions::progress that forwards to update().
  std::function<void(const std::string&, double)> callback();
  /// Stops the redraws and erases the line (idempotent).
  void finish();
  /// Whether a line was drawn at least once.
  bool drew() const;
  /// The stage of the last line drawn ("" before the first): a caller that must see a given
  /// stage on screen waits for it (the first line may show the initial "starting").
  std::string drawn_stage() const;

 private:
  void run();

  std::string command_;
  bool enabled_;
  std::ostream& out_;
  std::chrono::duration<double> delay_;
  std::chrono::steady_clock::time_point start_;
  mutable std::mutex mutex_;
  std::condition_variable wake_;
  std::string stage_ = "starting";
  double fraction_ = -1;
  bool stop_ = false;
  bool drew_ = false;  // a line was drawn at some point
  std::string drawn_stage_;
  bool visible_ = false;  // a line is on the terminal now
  std::thread thread_;
};

}  // namespace axxb::cli
