// `axxb methods`: the solvers `axxb solve --method` accepts, one line each.
#include <cstdio>
#include <memory>

#include "axxb/solvers/solvers.h"
#include "commands.h"
#include "common.h"

namespace axxb::cli {
namespace {

int run_methods(bool as_json) {
  if (as_json) {
    Json list = Json::array();
    for (const solvers::MethodInfo& m : solvers::methods()) {
      list.push_back({{"name", m.name},
                      {"description", m.description},
                      {"paper", m.paper},
                      {"section", m.section},
                      {"correspondence", true}});
    }
    list.push_back(
        {{"name", "batch"},
         {"description", "Batch method: X from the group means and covariances of unordered sets"},
         {"paper", "Ackerman and Chirikjian 2013"},
         {"section", "3.8, Eqs. 50-66 (docs/math.md 4)"},
         {"correspondence", false}});
    write_json_output(list, "");
    return kExitOk;
  }
  std::printf("%-18s %-22s %s\n", "method", "review", "description");
  for (const solvers::MethodInfo& m : solvers::methods()) {
    std::printf("%-18s %-22s %s (%s)\n", m.name.c_str(), m.section.c_str(), m.description.c_str(),
                m.paper.c_str());
  }
  std::printf("%-18s %-22s %s\n", "batch", "3.8, Eqs. 50-66",
              "no correspondence: group means and covariances of unordered sets (Ackerman and "
              "Chirikjian 2013); use with --unordered");
  return kExitOk;
}

void setup_methods(CLI::App& app) {
  CLI::App* sub = app.add_subcommand("methods", "List the solvers of `axxb solve --method`");
  auto as_json = std::make_shared<bool>(false);
  sub->add_flag("--json", *as_json, "Print the list as JSON");
  on_run(sub, [as_json] { return run_methods(*as_json); });
}

}  // namespace

AXXB_CLI_COMMAND(methods, 70, setup_methods)

}  // namespace axxb::cli
