# axxb::report: what `axxb calibrate` hands back besides X: the result's JSON (one builder for the
# CLI and the Python module, so their keys cannot drift) and the self-contained HTML report with
# inline SVG plots (invariant signals, cross-correlation, residuals, estimate with uncertainty).
find_package(nlohmann_json 3 REQUIRED)
# The JSON of matrices, vectors and poses (internal/axxb/report/json_values.h), shared with the
# CLI: header-only and not installed, since it exposes nlohmann-json.
axxb_add_internal_target(axxb_json_values MODULE report INCLUDE_DIRS internal
                         LIBS nlohmann_json::nlohmann_json axxb::lie)

# nlohmann-json is header-only and used in the .cc files alone: BUILD_INTERFACE keeps it out of
# the exported link interface (as in sim/).
axxb_add_module(report
  SOURCES
    src/calibration_json.cc
    src/html_report.cc
    src/svg_plot.cc
  DEPENDS calibrate invariants lie
  INTERNAL axxb_json_values
)
