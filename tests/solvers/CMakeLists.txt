find_package(Ceres 2.1 REQUIRED)
axxb_add_test(solvers_test
  SOURCES exact_test.cc degeneracy_test.cc property_test.cc ml_test.cc gradient_test.cc
          daniilidis_noise_test.cc poses_test.cc verdict_test.cc
  LIBS axxb::solvers axxb::io axxb_ceres_support)
target_compile_definitions(solvers_test PRIVATE AXXB_DATA_DIR="${PROJECT_SOURCE_DIR}/data")
# ml_test.cc checks the internal SE(3) manifold (internal/ceres_support/ceres_support.h) with
# Ceres' own manifold invariants; the other tests include solvers/src headers.
target_include_directories(solvers_test PRIVATE ${PROJECT_SOURCE_DIR}/solvers/src)
# The CSDP methods (heller-global, zhao-linf) and the SDP glue (solvers/src/csdp_problem.h).
axxb_add_test(solvers_global_test SOURCES global_test.cc LIBS axxb::solvers)
target_include_directories(solvers_global_test PRIVATE ${PROJECT_SOURCE_DIR}/solvers/src)
