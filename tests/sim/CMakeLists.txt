find_package(nlohmann_json 3 REQUIRED)
axxb_add_test(sim_test SOURCES trajectory_test.cc simulate_test.cc writer_test.cc
              LIBS axxb::sim nlohmann_json::nlohmann_json)
if(TARGET axxb::io)
  # Re-read the written TUM files with the project's own reader as well.
  target_link_libraries(sim_test PRIVATE axxb::io)
  target_compile_definitions(sim_test PRIVATE AXXB_SIM_TEST_HAVE_IO=1)
endif()
