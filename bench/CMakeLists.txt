# Benchmarks and accuracy studies (built only with -DAXXB_BUILD_BENCH=ON). One target per program;
# the programs print Markdown tables for docs/benchmarks.md.
add_executable(batch_accuracy batch_accuracy.cc)
target_include_directories(batch_accuracy PRIVATE ${PROJECT_SOURCE_DIR}/tests)
target_link_libraries(batch_accuracy PRIVATE axxb::batch axxb_warnings)

# Calibration of the Batch method's predicted rotation error over a sweep of spreads.
add_executable(batch_prediction batch_prediction.cc)
target_include_directories(batch_prediction PRIVATE ${PROJECT_SOURCE_DIR}/tests)
target_link_libraries(batch_prediction PRIVATE axxb::batch axxb_warnings)

# End-to-end speed of the Batch method on 1e6 motions per side: parse (axxb::io) vs solve.
if(TARGET axxb::io)
  add_executable(batch_speed batch_speed.cc)
  target_include_directories(batch_speed PRIVATE ${PROJECT_SOURCE_DIR}/tests)
  target_link_libraries(batch_speed PRIVATE axxb::batch axxb::io axxb_warnings)
endif()

# How often the verdict refuses good simulated logs (docs/trust.md; no OpenCV needed).
add_executable(verdict_acceptance verdict_acceptance.cc)
target_include_directories(verdict_acceptance PRIVATE ${PROJECT_SOURCE_DIR}/tests)
target_link_libraries(verdict_acceptance PRIVATE axxb::calibrate axxb::sim axxb_warnings)

# Every axxb solver with correspondence vs OpenCV's calibrateHandEye (docs/benchmarks.md). OpenCV
# is linked only here, never by the library or the CLI. OpenCV is optional: without it these two
# are not built.
find_package(OpenCV QUIET COMPONENTS core calib3d)
if(OpenCV_FOUND)
add_executable(solvers_vs_opencv solvers_vs_opencv.cc)
target_compile_definitions(solvers_vs_opencv PRIVATE AXXB_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
target_link_libraries(solvers_vs_opencv PRIVATE axxb::solvers axxb::io ${OpenCV_LIBS} axxb_warnings)
target_include_directories(solvers_vs_opencv SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})

# The unsynchronized-streams pipeline (axxb::calibrate) against the ML oracle with the true
# correspondence (Ceres), its Cramer-Rao bound and OpenCV's calibrateHandEye (docs/benchmarks.md).
find_package(Ceres 2.1 REQUIRED)
add_executable(streams_accuracy streams_accuracy.cc)
target_link_libraries(streams_accuracy PRIVATE axxb::calibrate axxb::sim Ceres::ceres
                      ${OpenCV_LIBS} axxb_warnings)
target_include_directories(streams_accuracy SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})
endif()

# Coverage of the reported covariances (i.i.d. and correlation-robust) on simulated logs with
# i.i.d. and AR(1) pose noise, and the robot-arm logs split in halves (docs/uncertainty.md).
add_executable(uncertainty_coverage uncertainty_coverage.cc)
target_compile_definitions(uncertainty_coverage PRIVATE AXXB_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
target_link_libraries(uncertainty_coverage PRIVATE axxb::calibrate axxb::sim axxb::io axxb_warnings)

# Calibration time and peak memory against a plain parse of the input and axxb's reader, for
# long logs (docs/benchmarks.md "Scale"): runs the built `axxb calibrate` as a child process.
if(TARGET axxb::io AND TARGET axxb)
  find_package(nlohmann_json 3 REQUIRED)
  add_executable(scale scale.cc)
  target_compile_definitions(scale PRIVATE AXXB_CLI_PATH="$<TARGET_FILE:axxb>")
  target_link_libraries(scale PRIVATE axxb::sim axxb::io nlohmann_json::nlohmann_json
                        axxb_warnings)
  add_dependencies(scale axxb)
endif()
