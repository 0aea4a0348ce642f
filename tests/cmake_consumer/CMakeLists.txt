# An outside project using the installed axxb package: find_package(axxb) and axxb::axxb.
# Built and run by the ctest consumer.install_and_build (tests/consumer/), against a fresh
# `cmake --install` of the build tree; it is not part of the axxb build itself.
cmake_minimum_required(VERSION 3.20)
project(axxb_consumer LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
find_package(axxb 0.1 REQUIRED)
add_executable(consumer main.cc)
target_link_libraries(consumer PRIVATE axxb::axxb)
