# axxb::lie: header-only SO(3)/SE(3) core on Eigen, templated on the scalar (works with ceres::Jet).
add_library(axxb_lie INTERFACE)
add_library(axxb::lie ALIAS axxb_lie)
set_target_properties(axxb_lie PROPERTIES EXPORT_NAME lie)
target_compile_features(axxb_lie INTERFACE cxx_std_17)
target_include_directories(axxb_lie INTERFACE $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
                                              $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(axxb_lie INTERFACE Eigen3::Eigen)
install(TARGETS axxb_lie EXPORT axxbTargets)
install(DIRECTORY include/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
