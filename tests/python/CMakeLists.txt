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
# One ctest per unittest class of FILE, read from the file itself so that a new class is never
# left out of the suite.
function(axxb_python_tests file prefix)
  set(path ${CMAKE_CURRENT_SOURCE_DIR}/${file})
  file(STRINGS ${path} lines REGEX "^class [A-Za-z0-9_]+\\(unittest\\.TestCase\\)")
  set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${path})
  foreach(line IN LISTS lines)
    string(REGEX REPLACE "^class ([A-Za-z0-9_]+).*" "\\1" cls "${line}")
    add_test(NAME ${prefix}${cls} COMMAND ${AXXB_PYTHON_EXECUTABLE} ${path} ${cls})
    set_tests_properties(${prefix}${cls} PROPERTIES ENVIRONMENT "${env}" TIMEOUT 120)
  endforeach()
endfunction()
axxb_python_tests(test_axxb.py python.)
# The OpenCV-compatible front end (calibrate_hand_eye, calibrate_robot_world_hand_eye); needs
# the calibrate module (the convention check). CompareWithOpenCvTest skips without python3-opencv.
if(TARGET axxb::calibrate)
  axxb_python_tests(test_opencv_compat.py python.opencv.)
endif()
# scripts/rosbag_to_tum.py (ROS 1 bags to TUM logs, through Debian's python3-rosbag); runs the
# axxb executable on the converted logs.
if(TARGET axxb)
  axxb_python_tests(test_rosbag.py python.rosbag.)
endif()
