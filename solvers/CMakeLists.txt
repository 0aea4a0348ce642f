# axxb::solvers: hand-eye solvers with known correspondence (docs/math.md 13; Ma and
# Chirikjian's review, Sections 3.1-3.7).
# Ceres (horaud_nonlinear.cc, ml.cc, poses.cc; the SE(3) manifold, the robust-loss builder and
# the solver settings from the internal axxb_ceres_support, internal/CMakeLists.txt), SUNDIALS CVODE (gradient.cc) and CSDP
# (csdp_problem.cc, for heller_global.cc and zhao_linf.cc) are private dependencies, never in
# public headers.
find_package(Ceres 2.1 REQUIRED)
find_package(SUNDIALS 6.4 REQUIRED COMPONENTS cvode nvecserial sunlinsoldense sunmatrixdense)
# CSDP (Debian libsdp-dev) ships no CMake config: header <csdp/declarations.h> and libsdp, which
# needs LAPACK and BLAS. GLOBAL so that every directory linking the static axxb_solvers sees the
# target; cmake/axxbConfig.cmake.in defines the same target for installed consumers.
if(NOT TARGET CSDP::CSDP)
  find_path(CSDP_INCLUDE_DIR csdp/declarations.h REQUIRED)
  find_library(CSDP_LIBRARY sdp REQUIRED)
  find_package(LAPACK REQUIRED)
  add_library(CSDP::CSDP UNKNOWN IMPORTED GLOBAL)
  set_target_properties(CSDP::CSDP PROPERTIES IMPORTED_LOCATION "${CSDP_LIBRARY}"
                        INTERFACE_INCLUDE_DIRECTORIES "${CSDP_INCLUDE_DIR}"
                        INTERFACE_LINK_LIBRARIES "${LAPACK_LIBRARIES};m")
endif()
# SUNDIALS RAII (internal/sundials_raii.h) is shared with the other CVODE user, sim; never
# installed.
axxb_add_module(solvers
  SOURCES
    src/common.cc
    src/registry.cc
    src/poses.cc
    src/shiu_ahmad.cc
    src/park_martin.cc
    src/chou_kamel.cc
    src/horaud_dornaika.cc
    src/tsai_lenz.cc
    src/daniilidis.cc
    src/andreff.cc
    src/horaud_nonlinear.cc
    src/ml.cc
    src/gradient.cc
    src/csdp_problem.cc
    src/heller_global.cc
    src/zhao_linf.cc
    src/residual_covariance.cc
    src/verdict.cc
  DEPENDS lie stats
  INTERNAL axxb_ceres_support
  PRIVATE_LIBS Ceres::ceres SUNDIALS::cvode SUNDIALS::nvecserial SUNDIALS::sunlinsoldense
               SUNDIALS::sunmatrixdense CSDP::CSDP
  PRIVATE_INCLUDE_DIRS ${PROJECT_SOURCE_DIR}/internal
)
