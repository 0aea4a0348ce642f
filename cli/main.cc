// The `axxb` executable: parses the command line with CLI11, then runs the chosen subcommand
// inside run_guarded (error printing and exit codes: cli/common.h). Subcommands register
// themselves from cli/cmd_<name>.cc (cli/commands.h); this file needs no edit to add one.
#include <iostream>

#ifdef AXXB_CLI_HAS_GLOG
#include <glog/logging.h>
#endif

#include "commands.h"
#include "common.h"

#ifndef AXXB_VERSION
#define AXXB_VERSION "unknown"
#endif

namespace {

// Ceres writes its warnings through glog straight to stderr, past warn() and --quiet (e.g.
// "Covariance matrix is near rank deficient", with a glog preamble about InitGoogleLogging). The
// library reports every such failure itself (an Error, a verdict check, a diagnostics warning),
// so the CLI never shows glog's lines. Without InitGoogleLogging glog logs to stderr only (no log
// files), so raising the minimum level is all it takes; FATAL still prints (it aborts).
void silence_library_logging() {
#ifdef AXXB_CLI_HAS_GLOG
  FLAGS_minloglevel = google::GLOG_FATAL;
  FLAGS_stderrthreshold = google::GLOG_FATAL;
#endif
}

int run_command(int argc, char** argv);

}  // namespace

int main(int argc, char** argv) {
  axxb::cli::reserve_standard_streams();
  return axxb::cli::finish_stdout(run_command(argc, argv));
}

namespace {

int run_command(int argc, char** argv) {
  using namespace axxb::cli;
  CLI::App app{
      "axxb: hand-eye calibration (AX = XB), with or without correspondence between the hand "
      "and eye pose streams.\nConventions: xi = (omega, v); X = T_hand_eye; Q(t) = W P(t) X; "
      "quaternions x y z w (Hamilton).\nExit codes: 0 ok, 1 data that cannot be answered, "
      "2 bad input.",
      "axxb"};
  app.set_version_flag("--version", std::string("axxb ") + AXXB_VERSION);
  bool quiet = false;
  app.add_flag("-q,--quiet", quiet, "Silence warnings and progress on stderr");
  app.require_subcommand(1);
  app.fallthrough();  // --quiet is accepted after the subcommand name too

  int status = kExitOk;
  status = run_guarded([&] {
    for (const CommandEntry& c : registered_commands()) c.setup(app);
    return kExitOk;
  });
  if (status != kExitOk) return status;

  if (argc <= 1) {
    std::cerr << app.help();
    return kExitBadInput;
  }
  // CLI11 reports an unknown first word as "A subcommand is required"; name it instead.
  if (argv[1][0] != '-') {
    std::string names;
    bool known = false;
    for (const CommandEntry& c : registered_commands()) {
      known = known || c.name == argv[1];
      names += (names.empty() ? "" : ", ") + c.name;
    }
    if (!known) {
      print_error(std::string("unknown command '") + argv[1] + "' (commands: " + names + ")");
      std::cerr << "Run with --help for more information." << std::endl;
      return kExitBadInput;
    }
  }
  try {
    app.parse(argc, argv);
  } catch (const CLI::Success& e) {  // --help, --help-all, --version
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    print_error(e.what());
    std::cerr << "Run with --help for more information." << std::endl;
    return kExitBadInput;
  }
  set_quiet(quiet);
  silence_library_logging();
  for (const CLI::App* sub : app.get_subcommands()) {
    const std::function<int()> runner = runner_for(sub);
    if (runner) return run_guarded(runner);
  }
  print_error("no runnable subcommand was given");
  return kExitBadInput;
}

}  // namespace
