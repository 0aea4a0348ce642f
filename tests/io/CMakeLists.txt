# Tests of axxb::io: the pose-log reader/writer and the atomic file helpers.
axxb_add_test(io_pose_io_test SOURCES pose_io_test.cc LIBS axxb::io)
target_compile_definitions(io_pose_io_test PRIVATE AXXB_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
axxb_add_test(io_file_test SOURCES file_test.cc LIBS axxb::io)
# Quaternion order, JPL quaternions and the rostopic echo -p /tf CSV reader.
axxb_add_test(io_rostopic_test SOURCES rostopic_test.cc LIBS axxb::io)
# The ROS 1 bag reader, on the small bags of data/ (written by data/make_bags.py).
axxb_add_test(io_rosbag_test SOURCES rosbag_test.cc LIBS axxb::io)
target_compile_definitions(io_rosbag_test PRIVATE AXXB_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
