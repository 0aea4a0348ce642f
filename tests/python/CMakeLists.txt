# Python tests of the axxb module (python/), one ctest per unittest class, run with the Debian
# interpreter and PYTHONPATH at the build tree's python/ folder. Skipped when the module is not
# built (no python3-dev, python3-numpy or pybind11-dev).
if(NOT TARGET axxb_python)
  message(STATUS "axxb: Python tests skipped (the Python module is not built)")
  return()
endif()
foreach(cls ImportTest SolveTest ErrorTest MeanCovTest QuaternionHelperTest CalibrateTest)
  add_test(NAME python.${cls}
           COMMAND ${AXXB_PYTHON_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/test_axxb.py ${cls})
  set_tests_properties(python.${cls} PROPERTIES
                       ENVIRONMENT "PYTHONPATH=$<TARGET_FILE_DIR:axxb_python>" TIMEOUT 120)
endforeach()
