axxb_add_test(calibrate_test SOURCES calibrate_test.cc LIBS axxb::calibrate axxb::sim axxb::io)
axxb_add_test(calibrate_real_test SOURCES real_data_test.cc LIBS axxb::calibrate axxb::io)
target_compile_definitions(calibrate_real_test PRIVATE AXXB_DATA_DIR="${PROJECT_SOURCE_DIR}/data")
