# axxb::sim: simulated hand-eye logs. Trajectories dP/dt = P hat(xi(t)) integrated with SUNDIALS
# CVODE, two pose streams on their own clocks (offset, drift, jitter, gaps, dropouts, outliers,
# noise), and a writer for TUM files plus truth.json. Depends on axxb::lie, and privately on
# axxb::io (the writer's atomic file set); SUNDIALS and nlohmann-json appear in the .cc files only.
find_package(SUNDIALS 6.4 REQUIRED COMPONENTS cvode nvecserial sunlinsoldense sunmatrixdense)
find_package(nlohmann_json 3 REQUIRED)
# nlohmann-json is header-only and used by writer.cc alone: BUILD_INTERFACE keeps it out of the
# exported link interface, so consumers of the installed package need not find it. SUNDIALS
# must be found by them (static library): cmake/axxbConfig.cmake.in needs
# find_dependency(SUNDIALS COMPONENTS cvode nvecserial sunlinsoldense sunmatrixdense).
# SUNDIALS RAII (internal/sundials_raii.h) is shared with the other CVODE user, solvers.
axxb_add_module(sim
  SOURCES
    src/trajectory.cc
    src/simulate.cc
    src/writer.cc
  DEPENDS lie
  PRIVATE_DEPENDS io
  PRIVATE_LIBS SUNDIALS::cvode SUNDIALS::nvecserial SUNDIALS::sunlinsoldense
               SUNDIALS::sunmatrixdense
  PRIVATE_INCLUDE_DIRS ${PROJECT_SOURCE_DIR}/internal
)
target_link_libraries(axxb_sim PRIVATE $<BUILD_INTERFACE:nlohmann_json::nlohmann_json>)
