# axxb::io: pose-log formats (TUM, ETH CSV, KITTI, 4x4, xyz+quaternion, rostopic /tf CSV, ROS 1
# bags), the rigid-motion checks shared with the Python module, and atomic file writing. Depends
# on axxb::lie only, so every layer above can use it.
# The bag reader decompresses bz2 and lz4 chunks (Debian libbz2-dev, liblz4-dev; found on the
# system, nothing is downloaded). Both are linked PRIVATE; a static libaxxb_io.a still carries
# them as $<LINK_ONLY:...>, so axxbConfig.cmake finds them too.
find_package(BZip2 REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(LZ4 REQUIRED IMPORTED_TARGET liblz4)
if(NOT BZIP2_FOUND OR NOT LZ4_FOUND)
  message(FATAL_ERROR "axxb::io needs libbz2 and liblz4 (scripts/install-deps.sh installs them)")
endif()

axxb_add_module(io
  SOURCES
    src/file.cc
    src/pose_io.cc
    src/rigid.cc
    src/rostopic.cc
    src/rosbag.cc
  DEPENDS lie
  PRIVATE_LIBS BZip2::BZip2 PkgConfig::LZ4
)
