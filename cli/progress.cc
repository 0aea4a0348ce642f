// Progress of long runs on stderr (see progress.h).
#include "progress.h"

#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <utility>

namespace axxb::cli {

bool is_terminal(int fd) { return ::isatty(fd) == 1; }

std::chrono::duration<double> progress_delay() {
  if (const char* v = std::getenv("AXXB_PROGRESS_DELAY")) {
    char* end = nullptr;
    const double s = std::strtod(v, &end);
    if (end != v && *end == '\0' && std::isfinite(s) && s >= 0) {
      return std::chrono::duration<double>(s);
    }
  }
  return std::chrono::seconds(1);
}

std::string progress_line(const std::string& command, const std::string& stage, double fraction,
                          double elapsed_seconds) {
  std::string line = "axxb " + command + ": " + stage;
  char buf[32];
  if (fraction >= 0 && fraction <= 1) {
    std::snprintf(buf, sizeof buf, " %d%%", static_cast<int>(std::floor(fraction * 100 + 1e-9)));
    line += buf;
  }
  std::snprintf(buf, sizeof buf, " %.1f s", elapsed_seconds);
  return line + buf;
}

Progress::Progress(std::string command, bool enabled, std::ostream& out,
                   std::chrono::duration<double> delay)
    : command_(std::move(command)),
      enabled_(enabled),
      out_(out),
      delay_(delay),
      start_(std::chrono::steady_clock::now()) {
  if (enabled_) thread_ = std::thread([this] { run(); });
}

Progress::~Progress() { finish(); }

void Progress::update(const std::string& stage, double fraction) {
  if (!enabled_) return;
  std::lock_guard<std::mutex> lock(mutex_);
  stage_ = stage;
  fraction_ = fraction;
}

std::function<void(const std::string&, double)> Progress::callback() {
  return [this](const std::string& stage, double fraction) { update(stage, fraction); };
}

void Progress::finish() {
  if (!enabled_) return;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    stop_ = true;
  }
  wake_.notify_all();
  if (thread_.joinable()) thread_.join();
  std::lock_guard<std::mutex> lock(mutex_);
  if (visible_) {
    out_ << "\r\033[K" << std::flush;
    visible_ = false;  // erased; a second finish() writes nothing
  }
}

bool Progress::drew() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return drew_;
}

std::string Progress::drawn_stage() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return drawn_stage_;
}

void Progress::run() {
  std::unique_lock<std::mutex> lock(mutex_);
  // Nothing before the delay: runs shorter than that never show a line.
  if (wake_.wait_for(lock, delay_, [this] { return stop_; })) return;
  while (!stop_) {
    // Nothing to say before the first update() (a delay of 0 can wake before it).
    if (!stage_.empty()) {
      const double t =
          std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
      // "\033[K" erases what a longer previous line left to the right.
      out_ << '\r' << progress_line(command_, stage_, fraction_, t) << "\033[K" << std::flush;
      drew_ = visible_ = true;
      drawn_stage_ = stage_;
    }
    wake_.wait_for(lock, std::chrono::milliseconds(100), [this] { return stop_; });
  }
}

}  // namespace axxb::cli
