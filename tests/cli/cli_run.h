// tests/cli/cli_run.h: run the built `axxb` binary (path from the AXXB_CLI compile definition)
// and capture its exit code, stdout and stderr; a per-test scratch directory.
#pragma once

#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

namespace axxb_test {

struct CliRun {
  int code = -1;
  std::string out;
  std::string err;
};

inline std::string slurp(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

inline void spit(const std::string& path, const std::string& text) {
  std::ofstream out(path, std::ios::binary);
  out << text;
}

// Five poses near the identity, TUM layout: two pure translations by +-0.1 m along x, two pure
// rotations by +-0.1 rad about z, and the identity. The mean is exactly the identity.
inline constexpr const char* kSmallTum =
    "# t tx ty tz qx qy qz qw\n"
    "0.0 0.1 0 0 0 0 0 1\n"
    "0.1 -0.1 0 0 0 0 0 1\n"
    "0.2 0 0 0 0 0 0.0499791692706783 0.99875026039496628\n"
    "0.3 0 0 0 0 0 -0.0499791692706783 0.99875026039496628\n"
    "0.4 0 0 0 0 0 0 1\n";

/// A fresh scratch directory, removed with its files at the end of the test.
class Scratch {
 public:
  Scratch() {
    std::string t = ::testing::TempDir() + "/axxb_cli_XXXXXX";
    dir_ = ::mkdtemp(t.data());
  }
  // Recursively: some commands write directories of their own (simulate --out DIR).
  ~Scratch() {
    std::error_code ec;
    std::filesystem::remove_all(dir_, ec);
  }
  std::string path(const std::string& name) const { return dir_ + "/" + name; }
  const std::string& dir() const { return dir_; }

  /// Runs `axxb ARGS` (ARGS is passed through the shell unquoted: keep paths simple). Standard
  /// input is /dev/null unless ARGS redirects it with '<'.
  CliRun run(const std::string& args) const {
    return run_after("", args + (args.find('<') == std::string::npos ? " </dev/null" : ""));
  }

  /// Runs the shell command `PREFIX axxb ARGS` (PREFIX e.g. "yes | timeout 20 ") and captures
  /// the binary's exit code, stdout and stderr.
  CliRun run_after(const std::string& prefix, const std::string& args) const {
    const std::string out = path(".stdout"), err = path(".stderr");
    const std::string cmd = prefix + std::string(AXXB_CLI) + " " + args + " >" + out + " 2>" + err;
    const int status = std::system(cmd.c_str());
    CliRun r;
    r.code = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
    r.out = slurp(out);
    r.err = slurp(err);
    std::remove(out.c_str());
    std::remove(err.c_str());
    return r;
  }

 private:
  std::string dir_;
};

}  // namespace axxb_test
