# axxb::batch: the Batch method for AX = XB without correspondence (MATH.md 3, 4, 6).
# Ceres is used only in src/refine.cc (optional refinement on the group); never in public headers.
find_package(Ceres 2.1 REQUIRED)
find_package(Threads REQUIRED)
add_library(axxb_batch
  src/batch.cc
  src/refine.cc
)
add_library(axxb::batch ALIAS axxb_batch)
set_target_properties(axxb_batch PROPERTIES EXPORT_NAME batch)
target_include_directories(axxb_batch PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
                                             $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(axxb_batch PUBLIC axxb::lie axxb::stats PRIVATE Ceres::ceres Threads::Threads axxb_warnings)
install(TARGETS axxb_batch EXPORT axxbTargets)
install(DIRECTORY include/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
