// cli/commands.h: how subcommands plug into the one `axxb` executable.
//
// THE PATTERN (one file per subcommand, nothing else to edit):
//   1. Create cli/cmd_<name>.cc. cli/CMakeLists.txt globs cmd_*.cc (re-run cmake after adding
//      a file) and links every axxb module that is built, so no CMake edit is needed.
//   2. In it, write a setup function that adds the subcommand and its options to the app, and
//      hands the work to on_run() (cli/common.h). Register it with AXXB_CLI_COMMAND:
//
//        #include "commands.h"
//        #include "common.h"
//        namespace axxb::cli {
//        namespace {
//        struct SolveOptions { std::string a, b, out; };
//        int run_solve(const SolveOptions& o) {
//          check_output(o.out);                      // before any work (unwritable path: exit 2)
//          const io::PoseLog A = read_poses(...);    // ParseError -> exit 2, printed for you
//          const X x = unwrap(solve(...), "solve");  // a Result's Error -> exit 1
//          Json j; j["X"] = pose_json(x);
//          write_json_output(j, o.out);              // atomic --out file, or stdout
//          return kExitOk;
//        }
//        void setup_solve(CLI::App& app) {
//          CLI::App* sub = app.add_subcommand("solve", "AX = XB from motion pairs");
//          auto o = std::make_shared<SolveOptions>();
//          sub->add_option("--a", o->a, "hand motions A_i")->required();
//          add_out_option(sub, &o->out);
//          on_run(sub, [o] { return run_solve(*o); });
//        }
//        }  // namespace
//        AXXB_CLI_COMMAND(solve, 30, setup_solve)
//        }  // namespace axxb::cli
//
//   3. Shared option helpers (cli/common.h): add_pose_format_options(sub, &input, "hand", ...)
//      gives --hand-format / --invert-hand; add_out_option(sub, &o->out) gives -o,--out and also
//      --format json|yaml|ros, --parent-frame, --child-frame (unless the subcommand already has
//      options of those names), which write_json_output(j, o->out) honours. So do not add
//      --format yourself after add_out_option (CLI11 would refuse the duplicate at start-up).
//   4. Throw, do not print-and-exit: run_guarded (called by main.cc around the chosen
//      subcommand's runner) maps axxb::InvalidArgument / io::ParseError / io::IoError to exit 2,
//      DataError (from unwrap of a failed Result) and BadResultAccess to exit 1, and prints
//      `axxb: error: ...` once. CLI11 parse errors also exit 2.
//
// The registry below is the single place where subcommands are collected; main.cc adds them
// to the app sorted by rank (the order of `axxb --help`), then by name. Ranks in use or
// reserved: calibrate 10, align 20, solve 30, simulate 40, stats 50, convert 60, methods 70.
#pragma once

#include <CLI/CLI.hpp>
#include <string>
#include <vector>

namespace axxb::cli {

/// Adds one subcommand (and its options) to the app.
using SetupFn = void (*)(CLI::App& app);

struct CommandEntry {
  std::string name;
  int rank;
  SetupFn setup;
};

/// Every registered subcommand, sorted by (rank, name).
std::vector<CommandEntry> registered_commands();

/// Registers a subcommand at static-initialization time (use AXXB_CLI_COMMAND).
struct CommandRegistrar {
  CommandRegistrar(const char* name, int rank, SetupFn setup);
};

}  // namespace axxb::cli

/// AXXB_CLI_COMMAND(name, rank, setup): register subcommand `name`, listed by `rank` in --help.
/// Use at namespace scope in cli/cmd_<name>.cc, once per subcommand.
#define AXXB_CLI_COMMAND(NAME, RANK, SETUP) \
  static const ::axxb::cli::CommandRegistrar axxb_cli_registrar_##NAME(#NAME, RANK, SETUP);
