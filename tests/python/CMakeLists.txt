# Python tests of the axxb module (python/), one ctest per unittest class, run with the Debian
# interpreter and PYTHONPATH at the build tree's python/ folder. Skipped when the module is not
# built (no python3-dev, python3-numpy or pybind11-dev). CliKeysTest runs the axxb executable
# too (AXXB_EXE); InstallTest runs `cmake --install --component python` into a temporary prefix.
if(NOT TARGET axxb_python)
  message(STATUS "axxb: Python tests skipped (the Python module is not built)")
  return()
endif()
set(env "PYTHONPATH=$<TARGET_FILE_DIR:axxb_python>" "AXXB_BUILD_DIR=${PROJECT_BINARY_DIR}"
    "AXXB_PYTHON_INSTALL_DIR=${AXXB_PYTHON_INSTALL_DIR}" "AXXB_CMAKE=${CMAKE_COMMAND}")
if(TARGET axxb)
  list(APPEND env "AXXB_EXE=$<TARGET_FILE:axxb>")
endif()
foreach(cls ImportTest SolveTest ErrorTest SameValidationAsFilesTest MeanCovTest QuaternionHelperTest CalibrateTest
            CliKeysTest InstallTest SolveVerdictTest)
  add_test(NAME python.${cls}
           COMMAND ${AXXB_PYTHON_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/test_axxb.py ${cls})
  set_tests_properties(python.${cls} PROPERTIES
                       ENVIRONMENT "${env}" TIMEOUT 120)
endforeach()
# The OpenCV-compatible front end (calibrate_hand_eye, calibrate_robot_world_hand_eye); needs
# the calibrate module (the convention check). CompareWithOpenCvTest skips without python3-opencv.
if(TARGET axxb::calibrate)
  foreach(cls ExactTest SetupTest ConventionTest UsdaTest CompareWithOpenCvTest)
    add_test(NAME python.opencv.${cls}
             COMMAND ${AXXB_PYTHON_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/test_opencv_compat.py ${cls})
    set_tests_properties(python.opencv.${cls} PROPERTIES ENVIRONMENT "${env}" TIMEOUT 120)
  endforeach()
endif()
