#!/usr/bin/env python3
"""Writes the small ROS 1 bags of tests/io/rosbag_test.cc with Debian's python3-rosbag (run with
the system python3 from this folder): tiny_none.bag, tiny_bz2.bag, tiny_lz4.bag, each with
  * /camera/pose, geometry_msgs/PoseStamped: pose k at stamp 100 + k (k = 0..11) s + 7 ns,
    position (k, 2k, 3k) / 10, rotation k * 0.05 rad about z;
  * /tf: base_link -> flange, translation (0, 0, k / 10), identity rotation, at the same stamps;
  * /tf_static: flange -> tool0, translation (0, 0, 0.5), identity rotation.
Small chunks (chunk_threshold 4096) so the bags have several chunks each.
"""
import math

import rosbag
import rospy
from geometry_msgs.msg import PoseStamped, TransformStamped
from tf2_msgs.msg import TFMessage

COUNT = 12
CHUNK_BYTES = 4096


def transform(stamp, parent, child, z):
    m = TransformStamped()
    m.header.stamp, m.header.frame_id, m.child_frame_id = stamp, parent, child
    m.transform.translation.z = z
    m.transform.rotation.w = 1.0
    return m


def write(path, compression):
    with rosbag.Bag(path, "w", compression=compression, chunk_threshold=CHUNK_BYTES) as bag:
        first = rospy.Time(100, 7)
        bag.write("/tf_static", TFMessage([transform(first, "flange", "tool0", 0.5)]), first)
        for k in range(COUNT):
            stamp = rospy.Time(100 + k, 7)
            bag.write("/tf", TFMessage([transform(stamp, "base_link", "flange", k / 10)]), stamp)
            m = PoseStamped()
            m.header.stamp, m.header.frame_id = stamp, "world"
            m.pose.position.x, m.pose.position.y, m.pose.position.z = k / 10, 2 * k / 10, 3 * k / 10
            m.pose.orientation.z = math.sin(k * 0.025)
            m.pose.orientation.w = math.cos(k * 0.025)
            bag.write("/camera/pose", m, stamp)


for c in ("none", "bz2", "lz4"):
    write("tiny_%s.bag" % c, c)
