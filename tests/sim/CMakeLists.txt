find_package(nlohmann_json 3 REQUIRED)
axxb_add_test(sim_test SOURCES trajectory_test.cc simulate_test.cc writer_test.cc correlated_noise_test.cc
              LIBS axxb::sim nlohmann_json::nlohmann_json)
if(TARGET axxb::io)
  # Re-read the written TUM files with the project's own reader as well.
  target_link_libraries(sim_test PRIVATE axxb::io)
  target_compile_definitions(sim_test PRIVATE AXXB_SIM_TEST_HAVE_IO=1)
endif()

# `axxb simulate` end to end: a short log is written, and bad input exits with code 2.
if(TARGET axxb)
  add_test(NAME sim_cli_simulate
           COMMAND axxb simulate --out ${CMAKE_CURRENT_BINARY_DIR}/cli_sim --duration 5 --seed 3
                   --eye-jitter 0.001 --eye-outliers 0.02 --gap eye:1:2 --drift-ppm 100)
  add_test(NAME sim_cli_simulate_bad_gap
           COMMAND ${CMAKE_COMMAND} -DCMD=$<TARGET_FILE:axxb> -DEXPECT=2
                   -DOUT=${CMAKE_CURRENT_BINARY_DIR}/cli_bad -P ${CMAKE_CURRENT_SOURCE_DIR}/expect_exit.cmake)
endif()
# --noise-correlation-time reaches the simulator (truth.json records it per stream).
if(TARGET axxb)
  add_test(NAME sim_cli_simulate_correlated
           COMMAND axxb simulate --out ${CMAKE_CURRENT_BINARY_DIR}/cli_sim_ar --duration 5 --seed 3
                   --noise-correlation-time 0.2)
  add_test(NAME sim_cli_simulate_correlated_bad
           COMMAND axxb simulate --out ${CMAKE_CURRENT_BINARY_DIR}/cli_sim_ar_bad --duration 5
                   --noise-correlation-time -1)
  set_tests_properties(sim_cli_simulate_correlated_bad PROPERTIES WILL_FAIL TRUE)
endif()
