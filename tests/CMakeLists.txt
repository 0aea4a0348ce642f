# Tests: GoogleTest + RapidCheck, discovered by ctest. The RapidCheck seed is pinned so CI is
# reproducible; every property runs >= 300 cases.
find_package(GTest REQUIRED)
find_package(rapidcheck REQUIRED)
include(GoogleTest)

set(AXXB_RC_PARAMS "seed=7 max_success=300" CACHE STRING "RC_PARAMS for property tests")

# Test code is compiled once and run once, and its cost is the compiler's: at -O1 a test source
# compiles in about two thirds of the -O3 time (tests/lie/se3_test.cc: 25 s against 38 s of CPU)
# and the suite still runs in about a minute, because the code under test (the libraries) keeps
# the build type's flags. The last -O on the command line wins, so this overrides Release's -O3.
add_library(axxb_test_flags INTERFACE)
target_compile_options(axxb_test_flags INTERFACE $<$<CONFIG:Release>:-O1>)

# axxb_add_test(NAME SOURCES a.cc b.cc LIBS axxb::stats ...)
function(axxb_add_test name)
  cmake_parse_arguments(T "" "" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${T_SOURCES})
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR}/tests)
  target_link_libraries(${name} PRIVATE ${T_LIBS} GTest::gtest_main GTest::gmock rapidcheck_gtest rapidcheck
                        axxb_warnings axxb_test_flags)
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 TEST_PREFIX "${name}."
                       PROPERTIES ENVIRONMENT "RC_PARAMS=${AXXB_RC_PARAMS}")
endfunction()

# One folder per module, tests/<module>/<file>_test.cc, each with its own CMakeLists.txt.
file(GLOB children RELATIVE ${CMAKE_CURRENT_SOURCE_DIR} ${CMAKE_CURRENT_SOURCE_DIR}/*)
list(SORT children)
foreach(child IN LISTS children)
  if(IS_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}/${child} AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${child}/CMakeLists.txt
     AND NOT child STREQUAL "cmake_consumer" AND NOT child STREQUAL "fuzz")
    add_subdirectory(${child})
  endif()
endforeach()
