# The Python module `axxb` (pybind11, numpy in and out). Built when /usr/bin/python3 with numpy and
# the development headers and Debian's pybind11-dev are present; skipped with a message otherwise.
# The module lands in ${CMAKE_BINARY_DIR}/python, so `PYTHONPATH=<build>/python python3 -c 'import
# axxb'` works straight from the build tree.
if(NOT DEFINED Python3_EXECUTABLE AND EXISTS /usr/bin/python3)
  # The Debian interpreter (the one python3-numpy and pybind11-dev belong to), not a pyenv shim.
  set(Python3_EXECUTABLE /usr/bin/python3)
endif()
find_package(Python3 COMPONENTS Interpreter Development.Module NumPy QUIET)
if(Python3_FOUND)
  find_package(pybind11 CONFIG QUIET)
endif()
if(NOT Python3_FOUND OR NOT Python3_NumPy_FOUND OR NOT pybind11_FOUND)
  message(STATUS "axxb: Python module skipped (needs python3-dev, python3-numpy and pybind11-dev; "
                 "Python3 found: ${Python3_FOUND}, NumPy: ${Python3_NumPy_FOUND}, "
                 "pybind11: ${pybind11_FOUND})")
  set(AXXB_PYTHON_MODULE_BUILT OFF CACHE INTERNAL "")
  return()
endif()
message(STATUS "axxb: Python module for ${Python3_EXECUTABLE} (${Python3_VERSION}, "
               "numpy ${Python3_NumPy_VERSION}, pybind11 ${pybind11_VERSION})")

# NO_EXTRAS: no LTO (the static axxb libraries are not LTO objects; it would only slow the link).
pybind11_add_module(axxb_python MODULE NO_EXTRAS axxb_module.cc)
set_target_properties(axxb_python PROPERTIES OUTPUT_NAME axxb
                      LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/python)
target_link_libraries(axxb_python PRIVATE axxb::lie axxb::stats axxb::io axxb::solvers
                      axxb::batch axxb_warnings)
if(TARGET axxb::calibrate AND TARGET axxb::report)
  # axxb.calibrate returns the JSON of report::calibration_json (the CLI's builder), converted
  # to Python objects: the same keys as `axxb calibrate` by construction.
  find_package(nlohmann_json 3 REQUIRED)
  target_link_libraries(axxb_python PRIVATE axxb::calibrate axxb::invariants axxb::report
                        axxb_json_values nlohmann_json::nlohmann_json)
  target_compile_definitions(axxb_python PRIVATE AXXB_PYTHON_HAS_CALIBRATE=1)
endif()

# `cmake --install` puts the module in <prefix>/${AXXB_PYTHON_INSTALL_DIR}. Default: the
# interpreter's platlib under the prefix: lib/pythonX.Y/dist-packages for Debian's python3 (on
# sys.path for the default prefix /usr/local), lib/pythonX.Y/site-packages elsewhere. Other
# prefixes: PYTHONPATH=<prefix>/<that dir>. Component "python" installs the module alone.
if(NOT DEFINED AXXB_PYTHON_INSTALL_DIR)
  execute_process(
    COMMAND ${Python3_EXECUTABLE} -c
            "import sysconfig as s; d = 'dist' if 'deb_system' in s.get_scheme_names() else 'site'; print('lib/python%s/%s-packages' % (s.get_python_version(), d))"
    OUTPUT_VARIABLE _axxb_pydir OUTPUT_STRIP_TRAILING_WHITESPACE RESULT_VARIABLE _axxb_pyrc)
  if(NOT _axxb_pyrc EQUAL 0 OR _axxb_pydir STREQUAL "")
    set(_axxb_pydir lib/python${Python3_VERSION_MAJOR}.${Python3_VERSION_MINOR}/site-packages)
  endif()
  set(AXXB_PYTHON_INSTALL_DIR ${_axxb_pydir} CACHE STRING
      "Install directory of the Python module axxb, relative to CMAKE_INSTALL_PREFIX")
endif()
install(TARGETS axxb_python LIBRARY DESTINATION ${AXXB_PYTHON_INSTALL_DIR} COMPONENT python)
message(STATUS "axxb: Python module installs to <prefix>/${AXXB_PYTHON_INSTALL_DIR}")
set(AXXB_PYTHON_MODULE_BUILT ON CACHE INTERNAL "")
set(AXXB_PYTHON_EXECUTABLE ${Python3_EXECUTABLE} CACHE INTERNAL "")
