# axxb::calibrate: the end-to-end pipeline from two unsynchronized pose logs to X, the time
# offset and W (docs/math.md 7). Ceres is used only in src/refinement.cc and src/eye_model.cc.
find_package(Ceres 2.1 REQUIRED)
add_library(axxb_calibrate
  src/calibrate.cc
  src/correspondence.cc
  src/initial_estimate.cc
  src/noise_model.cc
  src/refinement.cc
  src/uncertainty.cc
  src/hac.cc
  src/halves.cc
  src/verdict.cc
  src/eye_model.cc
  src/conventions.cc
)
add_library(axxb::calibrate ALIAS axxb_calibrate)
set_target_properties(axxb_calibrate PROPERTIES EXPORT_NAME calibrate)
target_include_directories(axxb_calibrate PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
                                                 $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(axxb_calibrate PUBLIC axxb::lie axxb::stats axxb::batch axxb::invariants
                      PRIVATE axxb::solvers $<BUILD_INTERFACE:axxb_solvers_internal> Ceres::ceres
                              axxb_warnings)
install(TARGETS axxb_calibrate EXPORT axxbTargets)
install(DIRECTORY include/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
