axxb_add_test(calibrate_test SOURCES calibrate_test.cc LIBS axxb::calibrate axxb::sim axxb::io)
axxb_add_test(calibrate_real_test SOURCES real_data_test.cc LIBS axxb::calibrate axxb::io)
target_compile_definitions(calibrate_real_test PRIVATE AXXB_DATA_DIR="${PROJECT_SOURCE_DIR}/data")
axxb_add_test(calibrate_uncertainty_test SOURCES uncertainty_test.cc LIBS axxb::calibrate axxb::sim)
axxb_add_test(calibrate_conventions_test SOURCES conventions_test.cc LIBS axxb::calibrate axxb::sim axxb::io)
target_compile_definitions(calibrate_conventions_test PRIVATE AXXB_DATA_DIR="${PROJECT_SOURCE_DIR}/data")
axxb_add_test(calibrate_order_property_test SOURCES order_property_test.cc LIBS axxb::calibrate axxb::sim axxb::io)
axxb_add_test(calibrate_jitter_test SOURCES jitter_test.cc LIBS axxb::calibrate axxb::sim)
# The refinement's residual model is internal to the library (calibrate/src/eye_model.h).
find_package(Ceres 2.1 REQUIRED)
axxb_add_test(calibrate_eye_model_test SOURCES eye_model_test.cc LIBS axxb::calibrate axxb_ceres_support)
target_include_directories(calibrate_eye_model_test PRIVATE ${PROJECT_SOURCE_DIR}/calibrate/src)
axxb_add_test(calibrate_verdict_test SOURCES verdict_test.cc LIBS axxb::calibrate axxb::sim)

# The correlation-robust covariance and the split halves: real logs and a simulated coverage
# check (~3 s in Release; labelled slow so that a sanitizer run can skip it: ctest -LE slow).
add_executable(calibrate_correlated_test correlated_covariance_test.cc)
target_link_libraries(calibrate_correlated_test PRIVATE axxb::calibrate axxb::sim axxb::io
                      GTest::gtest_main axxb_warnings axxb_test_flags)
target_compile_definitions(calibrate_correlated_test PRIVATE AXXB_DATA_DIR="${PROJECT_SOURCE_DIR}/data")
add_test(NAME calibrate_correlated_test COMMAND calibrate_correlated_test)
set_tests_properties(calibrate_correlated_test PROPERTIES LABELS slow TIMEOUT 300)
