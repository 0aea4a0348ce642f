# End-to-end tests of the `axxb` executable. The tests run the built binary, whose path they get
# as the compile definition AXXB_CLI; they link no axxb library (the agreement test's reference
# implementation must be independent of axxb::lie and axxb::stats).
if(NOT TARGET axxb)
  return()
endif()
find_package(nlohmann_json 3.10 REQUIRED)

function(axxb_add_cli_test name source)
  axxb_add_test(${name} SOURCES ${source} LIBS nlohmann_json::nlohmann_json Eigen3::Eigen)
  target_compile_definitions(${name} PRIVATE AXXB_CLI="$<TARGET_FILE:axxb>"
                                             AXXB_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  add_dependencies(${name} axxb)
endfunction()

axxb_add_cli_test(cli_test cli_test.cc)
axxb_add_cli_test(cli_stats_agreement_test stats_agreement_test.cc)

# The generator of the bundled sample data/samples/stats_sample.tum, and the test that checks the
# bundled file against it: cmake --build build --target axxb_make_stats_sample, then
# build/tests/cli/axxb_make_stats_sample data/samples/stats_sample.tum
add_executable(axxb_make_stats_sample make_stats_sample.cc)
target_link_libraries(axxb_make_stats_sample PRIVATE axxb::io axxb::lie axxb_warnings)
axxb_add_cli_test(cli_sample_test sample_test.cc)
target_compile_definitions(cli_sample_test PRIVATE
                           AXXB_MAKE_SAMPLE="$<TARGET_FILE:axxb_make_stats_sample>")
add_dependencies(cli_sample_test axxb_make_stats_sample)

# `axxb solve` / `axxb methods` end to end; makes its data with the header-only axxb::lie.
axxb_add_cli_test(cli_solve_test solve_test.cc)
target_link_libraries(cli_solve_test PRIVATE axxb::lie)

# The Batch verdict end to end (refusal of nearly isotropic sets, --force, acceptance); makes
# its data with the batch tests' header-only generator.
axxb_add_cli_test(cli_batch_verdict_test batch_verdict_test.cc)
target_link_libraries(cli_batch_verdict_test PRIVATE axxb::lie)
target_include_directories(cli_batch_verdict_test PRIVATE ${PROJECT_SOURCE_DIR}/tests)

# Robustness end to end: the convention check and degenerate motion (calibrate and solve).
axxb_add_cli_test(cli_robustness_test robustness_test.cc)
target_link_libraries(cli_robustness_test PRIVATE axxb::lie)

# Refusals before any work and checked output: same-file outputs, stdout write errors, option
# ranges and grid bounds, non-UTF-8 names (docs/robustness.md, "Outputs and options").
axxb_add_cli_test(cli_guard_test guard_test.cc)

# The verdict end to end (docs/trust.md): degenerate logs at three noise levels exit 1 naming the
# problem, --force answers with "ok": false, --report shows a refusal.
axxb_add_cli_test(cli_verdict_test verdict_cli_test.cc)
target_link_libraries(cli_verdict_test PRIVATE axxb::io)
# The verdict of `axxb solve` (degenerate corpus, usda_ds1, --force).
axxb_add_cli_test(cli_solve_verdict_test solve_verdict_test.cc)
target_link_libraries(cli_solve_verdict_test PRIVATE axxb::io)

# The OpenCV / ROS user's path: result formats for ROS tools, --setup, --pairs auto on usda_ds1.
axxb_add_cli_test(cli_ros_test ros_test.cc)
target_link_libraries(cli_ros_test PRIVATE axxb::lie)
