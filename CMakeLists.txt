cmake_minimum_required(VERSION 3.20)
project(axxb VERSION 0.1.0 LANGUAGES CXX)

# axxb: AX = XB hand-eye calibration, with and without correspondence.
# Module graph (the only allowed direction):
#   lie <- stats <- {solvers, batch, invariants} <- calibrate <- report <- {cli, python}
#   io <- lie only;  sim <- lie, and io privately (its atomic file set) (+ SUNDIALS)
include(GNUInstallDirs)
include(CMakePackageConfigHelpers)

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)

string(COMPARE EQUAL "${CMAKE_SOURCE_DIR}" "${PROJECT_SOURCE_DIR}" AXXB_TOP_LEVEL)
option(AXXB_BUILD_TESTS "Build the tests" ${AXXB_TOP_LEVEL})
option(AXXB_BUILD_BENCH "Build the benchmarks (needs Google Benchmark; OpenCV optional)" OFF)
option(AXXB_BUILD_EXAMPLES "Build the examples" ${AXXB_TOP_LEVEL})
option(AXXB_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)

# UBSan's alignment, null and vptr checks are left out: they instrument every Eigen access and
# member call and took 43 % of a test's compile time (calibrate_test.cc: 36 s against 21 s of
# CPU), while ASan already reports a null dereference with its stack, Eigen asserts the alignment
# of its fixed-size types (assertions are on in this build) and x86-64 loads unaligned data.
if(AXXB_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-sanitize=alignment,null,vptr
                      -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()
# libFuzzer targets (tests/fuzz; clang only): every target is instrumented for coverage and
# built with ASan + UBSan; the fuzz targets add the libFuzzer driver (-fsanitize=fuzzer).
option(AXXB_FUZZ "Build the libFuzzer targets of tests/fuzz (needs clang)" OFF)
if(AXXB_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
    message(FATAL_ERROR "AXXB_FUZZ=ON needs clang: -DCMAKE_CXX_COMPILER=clang++")
  endif()
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-omit-frame-pointer
                      -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()

# ccache, when installed, makes rebuilds of unchanged sources (a second build tree, the
# sanitizer and fuzz builds of scripts/test-all.sh on the same machine) nearly free.
option(AXXB_CCACHE "Compile through ccache when it is installed" ON)
find_program(AXXB_CCACHE_PROGRAM ccache)
if(AXXB_CCACHE AND AXXB_CCACHE_PROGRAM AND NOT CMAKE_CXX_COMPILER_LAUNCHER)
  set(CMAKE_CXX_COMPILER_LAUNCHER ${AXXB_CCACHE_PROGRAM})
endif()

# lld, when installed, links: the sanitizer build's ~120 test executables are ~120 MB each, and
# GNU ld takes 2.5x lld's CPU time on them (4.2 against 1.7 s for calibrate_test).
option(AXXB_LLD "Link with lld when it is installed" ON)
if(AXXB_LLD)
  include(CheckLinkerFlag)
  check_linker_flag(CXX -fuse-ld=lld AXXB_HAVE_LLD)
  if(AXXB_HAVE_LLD)
    add_link_options(-fuse-ld=lld)
  endif()
endif()

find_package(Eigen3 3.4 REQUIRED NO_MODULE)

# Warnings apply to our own targets only (never to third-party headers, which we include as SYSTEM).
add_library(axxb_warnings INTERFACE)
target_compile_options(axxb_warnings INTERFACE -Wall -Wextra -Wpedantic)

# Each module folder declares its own target axxb::<module> with axxb_add_module, which also
# declares the modules it may depend on and include (the module_graph test checks the includes).
# The list is in dependency order: a module may only name modules before it.
include(cmake/axxb_add_module.cmake)
# Build-only targets that several modules share (internal/CMakeLists.txt), declared before the
# modules that list them.
add_subdirectory(internal)
set(AXXB_MODULES lie stats io solvers batch invariants sim calibrate report)
foreach(m IN LISTS AXXB_MODULES)
  if(EXISTS ${PROJECT_SOURCE_DIR}/${m}/CMakeLists.txt)
    add_subdirectory(${m})
    list(APPEND AXXB_PRESENT_MODULES ${m})
  endif()
endforeach()
set(AXXB_MODULE_GRAPH_FILE ${PROJECT_BINARY_DIR}/axxb_module_graph.cmake)
axxb_write_module_graph(${AXXB_MODULE_GRAPH_FILE} ${AXXB_PRESENT_MODULES})

# Umbrella target axxb::axxb and <axxb/axxb.h>.
add_library(axxb_axxb INTERFACE)
add_library(axxb::axxb ALIAS axxb_axxb)
set_target_properties(axxb_axxb PROPERTIES EXPORT_NAME axxb)
foreach(m IN LISTS AXXB_PRESENT_MODULES)
  target_link_libraries(axxb_axxb INTERFACE axxb::${m})
endforeach()
target_include_directories(axxb_axxb INTERFACE $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include>
                                               $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
install(DIRECTORY include/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(TARGETS axxb_axxb axxb_warnings EXPORT axxbTargets)

if(EXISTS ${PROJECT_SOURCE_DIR}/cli/CMakeLists.txt)
  add_subdirectory(cli)
endif()
if(EXISTS ${PROJECT_SOURCE_DIR}/python/CMakeLists.txt)
  add_subdirectory(python)
endif()

if(AXXB_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(AXXB_FUZZ)
  add_subdirectory(tests/fuzz)
endif()
if(AXXB_BUILD_EXAMPLES AND EXISTS ${PROJECT_SOURCE_DIR}/examples/CMakeLists.txt)
  add_subdirectory(examples)
endif()
if(AXXB_BUILD_BENCH AND EXISTS ${PROJECT_SOURCE_DIR}/bench/CMakeLists.txt)
  add_subdirectory(bench)
endif()

set(cfg_dir ${CMAKE_INSTALL_LIBDIR}/cmake/axxb)
install(EXPORT axxbTargets NAMESPACE axxb:: DESTINATION ${cfg_dir})
configure_package_config_file(cmake/axxbConfig.cmake.in axxbConfig.cmake INSTALL_DESTINATION ${cfg_dir})
write_basic_package_version_file(axxbConfigVersion.cmake COMPATIBILITY SameMinorVersion)
install(FILES ${PROJECT_BINARY_DIR}/axxbConfig.cmake ${PROJECT_BINARY_DIR}/axxbConfigVersion.cmake
        DESTINATION ${cfg_dir})
