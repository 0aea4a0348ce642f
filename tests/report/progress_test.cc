// Tests of cli/progress.h: the line's text, silence when disabled, the in-place redraw and its
// erasure, and terminal detection on a pseudo-terminal and a pipe.
#include "progress.h"

#include <gtest/gtest.h>
#include <pty.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <sstream>
#include <thread>

namespace axxb::cli {
namespace {

using namespace std::chrono_literals;

TEST(ProgressLine, Format) {
  EXPECT_EQ(progress_line("calibrate", "time alignment", 0.25, 1.53),
            "axxb calibrate: time alignment 25% 1.5 s");
  EXPECT_EQ(progress_line("calibrate", "done", 1.0, 12.0), "axxb calibrate: done 100% 12.0 s");
  EXPECT_EQ(progress_line("align", "reading", -1, 0.04), "axxb align: reading 0.0 s");
  EXPECT_EQ(progress_line("solve", "x", 0.999, 2), "axxb solve: x 99% 2.0 s");
}

// Waits (up to 10 s) until the progress has drawn a line of the given stage (its first line can
// be the initial "starting", drawn before the test's update() under load).
bool wait_drawn(const Progress& p, const std::string& stage) {
  for (int i = 0; i < 1000 && p.drawn_stage() != stage; ++i) std::this_thread::sleep_for(10ms);
  return p.drawn_stage() == stage;
}

TEST(Progress, DisabledWritesNothing) {
  std::ostringstream out;
  {
    Progress p("calibrate", false, out, 0s);
    p.update("time alignment", 0.1);
    std::this_thread::sleep_for(50ms);
    EXPECT_FALSE(p.drew());
  }
  EXPECT_EQ(out.str(), "");
}

TEST(Progress, QuickRunsShowNothing) {
  std::ostringstream out;
  {
    Progress p("calibrate", true, out, 3600s);  // the run ends long before the delay
    p.update("time alignment", 0.1);
  }
  EXPECT_EQ(out.str(), "");
}

TEST(Progress, RedrawsInPlaceAndErasesAtTheEnd) {
  std::ostringstream out;
  Progress p("calibrate", true, out, 0s);
  p.update("refinement (robust)", 0.35);
  ASSERT_TRUE(wait_drawn(p, "refinement (robust)"));
  p.finish();
  p.finish();  // idempotent: erases once
  const std::string s = out.str();
  EXPECT_EQ(s.rfind('\r', 0), 0u);  // starts with a carriage return: redrawn in place
  EXPECT_NE(s.find("axxb calibrate: refinement (robust) 35% "), std::string::npos) << s;
  EXPECT_EQ(s.find('\n'), std::string::npos);  // never a new line
  const std::string erase = "\r\033[K";
  ASSERT_GE(s.size(), erase.size());
  EXPECT_EQ(s.substr(s.size() - erase.size()), erase);
  EXPECT_EQ(s.find(erase + erase), std::string::npos);
}

TEST(Progress, CallbackForwards) {
  std::ostringstream out;
  Progress p("calibrate", true, out, 0s);
  p.callback()("initial X", 0.15);
  ASSERT_TRUE(wait_drawn(p, "initial X"));
  p.finish();
  EXPECT_NE(out.str().find("initial X 15%"), std::string::npos);
}

TEST(ProgressDelay, FromTheEnvironment) {
  unsetenv("AXXB_PROGRESS_DELAY");
  EXPECT_EQ(progress_delay().count(), 1.0);
  setenv("AXXB_PROGRESS_DELAY", "0.25", 1);
  EXPECT_EQ(progress_delay().count(), 0.25);
  for (const char* bad : {"-1", "abc", "1s", "", "inf"}) {
    setenv("AXXB_PROGRESS_DELAY", bad, 1);
    EXPECT_EQ(progress_delay().count(), 1.0) << bad;
  }
  unsetenv("AXXB_PROGRESS_DELAY");
}

TEST(IsTerminal, PseudoTerminalYesPipeNo) {
  int master = -1, slave = -1;
  ASSERT_EQ(openpty(&master, &slave, nullptr, nullptr, nullptr), 0);
  EXPECT_TRUE(is_terminal(slave));
  close(master);
  close(slave);
  int fds[2];
  ASSERT_EQ(pipe(fds), 0);
  EXPECT_FALSE(is_terminal(fds[0]));
  EXPECT_FALSE(is_terminal(fds[1]));
  close(fds[0]);
  close(fds[1]);
}

}  // namespace
}  // namespace axxb::cli
