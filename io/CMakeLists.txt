# axxb::io: pose-log formats (TUM, ETH CSV, KITTI, 4x4, xyz+quaternion, rostopic /tf CSV), the
# rigid-motion checks shared with the Python module, and atomic file writing. Depends on
# axxb::lie only, so every layer above can use it.
axxb_add_module(io
  SOURCES
    src/file.cc
    src/pose_io.cc
    src/rigid.cc
    src/rostopic.cc
  DEPENDS lie
)
