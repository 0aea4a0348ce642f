# axxb::calibrate: the end-to-end pipeline from two unsynchronized pose logs to X, the time
# offset and W (docs/math.md 9 and 10), one source file per stage (src/pipeline.h). Ceres is used
# only in src/eye_model.cc (the cost function the Jacobian tests check and its manifold); the
# refinement solves its normal equations itself (src/least_squares.cc). The SE(3) manifold
# comes from the internal axxb_ceres_support (internal/CMakeLists.txt).
find_package(Ceres 2.1 REQUIRED)
axxb_add_module(calibrate
  SOURCES
    src/calibrate.cc
    src/correspondence.cc
    src/initial_estimate.cc
    src/noise_model.cc
    src/refinement.cc
    src/least_squares.cc
    src/uncertainty.cc
    src/hac.cc
    src/halves.cc
    src/verdict.cc
    src/eye_model.cc
    src/conventions.cc
  DEPENDS lie stats batch invariants
  PRIVATE_DEPENDS solvers
  INTERNAL axxb_ceres_support
  PRIVATE_LIBS Ceres::ceres
)
