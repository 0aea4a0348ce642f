# The `axxb` executable. Every cli/cmd_<name>.cc is picked up by the glob (one file per
# subcommand, registered with AXXB_CLI_COMMAND; see cli/commands.h), and the executable links
# every axxb module that is built, so adding a subcommand needs no edit here.
find_package(CLI11 2.1 REQUIRED)
find_package(nlohmann_json 3.10 REQUIRED)
find_package(Threads REQUIRED)  # the progress line's redraw thread (progress.cc)

file(GLOB AXXB_CLI_COMMAND_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/cmd_*.cc)
list(SORT AXXB_CLI_COMMAND_SOURCES)
add_executable(axxb main.cc common.cc progress.cc ${AXXB_CLI_COMMAND_SOURCES})
target_include_directories(axxb PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_compile_definitions(axxb PRIVATE AXXB_VERSION="${PROJECT_VERSION}")
foreach(m IN LISTS AXXB_PRESENT_MODULES)
  target_link_libraries(axxb PRIVATE axxb::${m})
endforeach()
target_link_libraries(axxb PRIVATE CLI11::CLI11 nlohmann_json::nlohmann_json axxb_json_values Threads::Threads
                      axxb_warnings)
# Ceres logs through glog; main.cc silences it under --quiet.
find_package(glog CONFIG QUIET)
if(TARGET glog::glog)
  target_link_libraries(axxb PRIVATE glog::glog)
  target_compile_definitions(axxb PRIVATE AXXB_CLI_HAS_GLOG=1)
endif()
install(TARGETS axxb RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
