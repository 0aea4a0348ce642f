# axxb::report: what `axxb calibrate` hands back besides X: the result's JSON (one builder for the
# CLI and the Python module, so their keys cannot drift) and the self-contained HTML report with
# inline SVG plots (invariant signals, cross-correlation, residuals, estimate with uncertainty).
find_package(nlohmann_json 3 REQUIRED)
# The JSON of matrices, vectors and poses (internal/axxb/report/json_values.h), shared with the
# CLI: header-only and not installed, since it exposes nlohmann-json.
add_library(axxb_json_values INTERFACE)
target_include_directories(axxb_json_values INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/internal)
target_link_libraries(axxb_json_values INTERFACE nlohmann_json::nlohmann_json axxb::lie)

add_library(axxb_report
  src/calibration_json.cc
  src/html_report.cc
  src/svg_plot.cc
)
add_library(axxb::report ALIAS axxb_report)
set_target_properties(axxb_report PROPERTIES EXPORT_NAME report)
target_include_directories(axxb_report PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
                                              $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
# nlohmann-json is header-only and used in the .cc files alone: BUILD_INTERFACE keeps it out of
# the exported link interface (as in sim/).
target_link_libraries(axxb_report PUBLIC axxb::calibrate axxb::invariants axxb::lie
                      PRIVATE $<BUILD_INTERFACE:axxb_json_values> axxb_warnings)
install(TARGETS axxb_report EXPORT axxbTargets)
install(DIRECTORY include/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
