# axxb::io: pose-log formats (TUM, ETH CSV, KITTI, 4x4, xyz+quaternion) and atomic file writing.
# Depends on axxb::lie only, so every layer above can use it.
add_library(axxb_io
  src/file.cc
  src/pose_io.cc
  src/rigid.cc
  src/rostopic.cc
)
add_library(axxb::io ALIAS axxb_io)
set_target_properties(axxb_io PROPERTIES EXPORT_NAME io)
target_include_directories(axxb_io PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
                                          $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(axxb_io PUBLIC axxb::lie PRIVATE axxb_warnings)
install(TARGETS axxb_io EXPORT axxbTargets)
install(DIRECTORY include/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
