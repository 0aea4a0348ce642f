# examples/: one small program per workflow, each run as a ctest smoke test (example.<name>).
set(AXXB_EXAMPLES shuffled_sets classical_vs_batch mean_and_covariance unsynchronized_streams
                  online_calibration)
set(deps_shuffled_sets axxb::batch axxb::stats)
set(deps_classical_vs_batch axxb::solvers axxb::batch axxb::stats)
set(deps_mean_and_covariance axxb::stats)
set(deps_unsynchronized_streams axxb::sim axxb::invariants)
set(deps_online_calibration axxb::solvers)
foreach(ex IN LISTS AXXB_EXAMPLES)
  add_executable(example_${ex} ${ex}.cc)
  # axxb.h includes every built module's headers, so the umbrella target carries the include paths.
  target_link_libraries(example_${ex} PRIVATE axxb::axxb ${deps_${ex}} axxb_warnings)
  if(AXXB_BUILD_TESTS)
    add_test(NAME example.${ex} COMMAND example_${ex})
    set_tests_properties(example.${ex} PROPERTIES TIMEOUT 30)
  endif()
endforeach()
if(TARGET axxb::calibrate)
  target_link_libraries(example_unsynchronized_streams PRIVATE axxb::calibrate)
  target_compile_definitions(example_unsynchronized_streams PRIVATE AXXB_EXAMPLES_HAVE_CALIBRATE=1)
endif()
# The cv2-compatible Python functions on data/usda_ds1 (needs the Python module and calibrate).
if(AXXB_BUILD_TESTS AND TARGET axxb_python AND TARGET axxb::calibrate)
  add_test(NAME example.opencv_compat
           COMMAND ${AXXB_PYTHON_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/opencv_compat.py)
  set_tests_properties(example.opencv_compat PROPERTIES TIMEOUT 60
                       ENVIRONMENT "PYTHONPATH=$<TARGET_FILE_DIR:axxb_python>")
endif()
