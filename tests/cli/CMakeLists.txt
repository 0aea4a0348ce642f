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
