# Tests of axxb::invariants.
axxb_add_test(invariants_stream_test SOURCES stream_test.cc LIBS axxb::invariants)
axxb_add_test(invariants_screw_test SOURCES screw_invariants_test.cc LIBS axxb::invariants)
axxb_add_test(invariants_time_alignment_test SOURCES time_alignment_test.cc LIBS axxb::invariants)
axxb_add_test(invariants_matching_test SOURCES matching_test.cc LIBS axxb::invariants)
axxb_add_test(invariants_selection_test SOURCES selection_test.cc LIBS axxb::invariants)
axxb_add_test(invariants_zncc_test SOURCES zncc_test.cc LIBS axxb::invariants)
axxb_add_test(invariants_drift_bound_test SOURCES drift_bound_test.cc LIBS axxb::invariants axxb::io axxb::sim)
target_compile_definitions(invariants_drift_bound_test PRIVATE AXXB_DATA_DIR="${PROJECT_SOURCE_DIR}/data")
