# consumer.install_and_build: `cmake --install` of this build tree into a temporary prefix, then
# the outside project tests/cmake_consumer configured with find_package(axxb), built and run
# against it. Needs the whole build (every installed target) to be up to date.
add_test(NAME consumer.install_and_build
         COMMAND ${CMAKE_COMMAND} -DBUILD_DIR=${PROJECT_BINARY_DIR} -DSOURCE_DIR=${PROJECT_SOURCE_DIR}
                 -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/consumer_work
                 -P ${CMAKE_CURRENT_SOURCE_DIR}/run_consumer.cmake)
set_tests_properties(consumer.install_and_build PROPERTIES TIMEOUT 300)
