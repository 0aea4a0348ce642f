# axxb::sim: simulated hand-eye logs. Trajectories dP/dt = P hat(xi(t)) integrated with SUNDIALS
# CVODE, two pose streams on their own clocks (offset, drift, jitter, gaps, dropouts, outliers,
# noise), and a writer for TUM files plus truth.json. Depends on axxb::lie, and privately on
# axxb::io (the writer's atomic file set); SUNDIALS and nlohmann-json appear in the .cc files only.
find_package(SUNDIALS 6.4 REQUIRED COMPONENTS cvode nvecserial sunlinsoldense sunmatrixdense)
find_package(nlohmann_json 3 REQUIRED)
add_library(axxb_sim
  src/trajectory.cc
  src/simulate.cc
  src/writer.cc
)
add_library(axxb::sim ALIAS axxb_sim)
set_target_properties(axxb_sim PROPERTIES EXPORT_NAME sim)
target_include_directories(axxb_sim PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
                                           $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(axxb_sim PUBLIC axxb::lie
                      PRIVATE axxb::io SUNDIALS::cvode SUNDIALS::nvecserial SUNDIALS::sunlinsoldense
                              SUNDIALS::sunmatrixdense axxb_warnings)
# nlohmann-json is header-only and used by writer.cc alone: BUILD_INTERFACE keeps it out of the
# exported link interface, so consumers of the installed package need not find it. SUNDIALS
# must be found by them (static library): cmake/axxbConfig.cmake.in needs
# find_dependency(SUNDIALS COMPONENTS cvode nvecserial sunlinsoldense sunmatrixdense).
target_link_libraries(axxb_sim PRIVATE $<BUILD_INTERFACE:nlohmann_json::nlohmann_json>)
install(TARGETS axxb_sim EXPORT axxbTargets)
install(DIRECTORY include/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})

# SUNDIALS RAII shared with the other CVODE user (internal/, never installed).
target_include_directories(axxb_sim PRIVATE ${PROJECT_SOURCE_DIR}/internal)
