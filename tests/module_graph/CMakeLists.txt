# The module graph check (cmake/check_module_graph.cmake) on the real modules, and on a fixture
# with two known violations, so that a check which can no longer fail is noticed.
add_test(NAME module_graph
         COMMAND ${CMAKE_COMMAND} -DGRAPH=${AXXB_MODULE_GRAPH_FILE}
                 -P ${PROJECT_SOURCE_DIR}/cmake/check_module_graph.cmake)

set(fixture ${CMAKE_CURRENT_SOURCE_DIR}/fixture)
set(fixture_graph ${CMAKE_CURRENT_BINARY_DIR}/fixture_graph.cmake)
file(WRITE ${fixture_graph}
     "set(AXXB_GRAPH_MODULES \"low;high\")\n"
     "set(AXXB_GRAPH_INTERNALS \"\")\n"
     "set(AXXB_GRAPH_HOW_low axxb_add_module)\n"
     "set(AXXB_GRAPH_DIR_low \"${fixture}/low\")\n"
     "set(AXXB_GRAPH_DEPS_low \"\")\n"
     "set(AXXB_GRAPH_HOW_high axxb_add_module)\n"
     "set(AXXB_GRAPH_DIR_high \"${fixture}/high\")\n"
     "set(AXXB_GRAPH_DEPS_high \"low\")\n")
add_test(NAME module_graph_detects_violations
         COMMAND ${CMAKE_COMMAND} -DGRAPH=${fixture_graph}
                 -P ${PROJECT_SOURCE_DIR}/cmake/check_module_graph.cmake)
# Both violations of low/src/low.cc, and none in high/ (its includes are allowed). The exit code
# is non-zero too; the expression makes sure it fails for these reasons and no other.
set_tests_properties(module_graph_detects_violations PROPERTIES
  PASS_REGULAR_EXPRESSION
  "VIOLATION: low/src/low.cc: low may not include axxb/high/high.h[^\n]*\nVIOLATION: low/src/low.cc: low includes private header high_private.h of module 'high'[^\n]*\ngraph: low -> {}\ngraph: high -> {low}\n.*module graph: 2 include\\(s\\) break")
