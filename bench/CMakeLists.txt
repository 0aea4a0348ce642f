# Benchmarks and accuracy studies (built only with -DAXXB_BUILD_BENCH=ON). One target per program;
# the programs print Markdown tables for docs/benchmarks.md.
add_executable(batch_accuracy batch_accuracy.cc)
target_include_directories(batch_accuracy PRIVATE ${PROJECT_SOURCE_DIR}/tests)
target_link_libraries(batch_accuracy PRIVATE axxb::batch axxb_warnings)
