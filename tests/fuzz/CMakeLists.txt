# libFuzzer targets for every parser of user text (malformed input must be refused, never crash;
# docs/robustness.md "Fuzzing").
# Added by the top-level CMakeLists.txt when -DAXXB_FUZZ=ON, which needs clang:
#   cmake -S . -B build-fuzz -DCMAKE_CXX_COMPILER=clang++ -DAXXB_FUZZ=ON -DAXXB_BUILD_TESTS=OFF
#   cmake --build build-fuzz --target axxb_fuzz_targets
#   build-fuzz/tests/fuzz/fuzz_pose_auto -max_total_time=60 tests/fuzz/corpus/fuzz_pose_auto
# The whole build then has -fsanitize=fuzzer-no-link,address,undefined (top level); the targets
# link the libFuzzer driver with -fsanitize=fuzzer.
add_custom_target(axxb_fuzz_targets)

function(axxb_add_fuzzer name source)
  add_executable(${name} ${source})
  target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_link_libraries(${name} PRIVATE axxb::io axxb::lie axxb_warnings)
  target_link_options(${name} PRIVATE -fsanitize=fuzzer)
  add_dependencies(axxb_fuzz_targets ${name})
endfunction()

# The pose reader, once per forced format (and auto detection).
foreach(f auto:kAuto tum:kTum8 csv:kTum8 xyzquat:kXyzQuat7 kitti:kKitti12 matrix:kMatrix16)
  string(REPLACE ":" ";" pair ${f})
  list(GET pair 0 short)
  list(GET pair 1 enumerator)
  axxb_add_fuzzer(fuzz_pose_${short} fuzz_pose.cc)
  target_compile_definitions(fuzz_pose_${short} PRIVATE AXXB_FUZZ_FORMAT=${enumerator})
endforeach()
axxb_add_fuzzer(fuzz_format_name fuzz_format_name.cc)
# The ROS 1 bag reader (--bag); seeds from make_rosbag_seeds.py, each under the 4096-byte
# -max_len of scripts/test-all.sh. An eighth target keeps the fuzz stage at four rounds of two.
axxb_add_fuzzer(fuzz_rosbag fuzz_rosbag.cc)
