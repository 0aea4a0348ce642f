# axxb::stats: probability on SE(3): group mean and covariance, Gaussians, sampling, propagation.
add_library(axxb_stats
  src/gaussian.cc
  src/mean.cc
  src/propagation.cc
  src/robust.cc
)
add_library(axxb::stats ALIAS axxb_stats)
set_target_properties(axxb_stats PROPERTIES EXPORT_NAME stats)
target_include_directories(axxb_stats PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
                                             $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(axxb_stats PUBLIC axxb::lie PRIVATE axxb_warnings)
install(TARGETS axxb_stats EXPORT axxbTargets)
install(DIRECTORY include/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
