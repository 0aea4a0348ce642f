# axxb::batch: the Batch method for AX = XB without correspondence (docs/math.md 3, 4, 6).
# Ceres is used only in src/refine.cc (optional refinement on the group); never in public headers.
find_package(Ceres 2.1 REQUIRED)
find_package(Threads REQUIRED)
axxb_add_module(batch
  SOURCES
    src/batch.cc
    src/refine.cc
  DEPENDS lie stats
  PRIVATE_LIBS Ceres::ceres Threads::Threads
)
