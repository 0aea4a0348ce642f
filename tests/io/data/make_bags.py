#!/usr/bin/env python3
"""Writes the small ROS 1 bags of tests/io/rosbag_test.cc with Debian's python3-rosbag (run with
the system python3 from this folder): tiny_none.bag, tiny_bz2.bag, tiny_lz4.bag, each with
  * /camera/pose, geometry_msgs/PoseStamped: pose k at stamp 100 + k (k = 0..11) s + 7 ns,
    position (k, 2k, 3k) / 10, rotation k * 0.05 rad about z;
  * /tf: base_link -> flange, translation (0, 0, k / 10), identity rotation, at the same stamps;
  * /tf_static: flange -> tool0, translation (0, 0, 0.5), identity rotation.
Small chunks (chunk_threshold 4096) so the bags have several chunks each.

And chain.bag (lz4, one chunk): tf chains with several moving edges, for the
interpolation of the chain lookup. With R(u, a) the rotation by a rad about the unit axis u,
T(t, R) the transform with translation t and rotation R, and u = (0.3, 0.4, 0.866) normalized:
  * arm, robot_state_publisher style: one /tf message per stamp 10 s + k * 0.1 s (k = 0..11)
    holding base -> link1 = T((0.1k, -0.05k, 0.4), R(u, 0.2 + 0.1k)) and
    link1 -> link2 = T((0.25, 0.01k, 0), R(x, -0.15k)); /tf_static
    link2 -> tool0 = T((0, 0, 0.12), R(y, 0.5));
  * two rates: fast_base -> fast at 100 Hz, stamps 20 s + k * 10 ms (k = 0..29),
    T((0.1 + 0.3s, -0.2s, 0.05), R((1, 2, 2) / 3, 0.5 + 2s)) with s = stamp - 20 s (linear in
    time about a fixed axis, so slerp and lerp between any two of them are exact);
    fast -> slow at 37 Hz, stamps 19.95 s + round(j * 1e9 / 37) ns (j = 0..13),
    T((0.02j, 0, 0.1), R(z, 0.4j)); /tf_static slow -> tip = T((0.03, 0, 0), identity);
  * a gap: g0 -> g1 at 100 Hz, stamps 30 s + k * 10 ms and 31 s + k * 10 ms (k = 0..9),
    T((0.1s, 0, 0), R(z, s)) with s = stamp - 30 s; g1 -> g2 at 10 Hz, stamps
    30.005 s + j * 0.1 s (j = 0..11), T((0, 0.01j, 0), R(x, 0.1j));
  * disjoint ranges: x0 -> x1 at 40.0, 40.1, 40.2 s, T((0.1k, 0, 0), identity);
    x1 -> x2 at 50.0 and 50.1 s, T((0, 0.1j, 0), identity).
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


def rotation(axis, angle):
    n = math.sqrt(sum(a * a for a in axis))
    s = math.sin(angle / 2) / n
    return (axis[0] * s, axis[1] * s, axis[2] * s, math.cos(angle / 2))


def edge(ns, parent, child, t, q):
    m = transform(rospy.Time(ns // 10**9, ns % 10**9), parent, child, 0.0)
    m.transform.translation.x, m.transform.translation.y, m.transform.translation.z = t
    r = m.transform.rotation
    r.x, r.y, r.z, r.w = q
    return m


def chain_messages():
    """(receive ns, topic, transforms) of chain.bag, in any order."""
    u, x, y, z = (0.3, 0.4, 0.866), (1, 0, 0), (0, 1, 0), (0, 0, 1)
    out = [(10 * 10**9, "/tf_static", [edge(10 * 10**9, "link2", "tool0", (0, 0, 0.12),
                                            rotation(y, 0.5))]),
           (20 * 10**9, "/tf_static", [edge(20 * 10**9, "slow", "tip", (0.03, 0, 0),
                                            rotation(z, 0))])]
    for k in range(12):
        ns = 10 * 10**9 + k * 10**8
        out.append((ns, "/tf", [edge(ns, "base", "link1", (0.1 * k, -0.05 * k, 0.4),
                                     rotation(u, 0.2 + 0.1 * k)),
                                edge(ns, "link1", "link2", (0.25, 0.01 * k, 0),
                                     rotation(x, -0.15 * k))]))
    for k in range(30):
        ns = 20 * 10**9 + k * 10**7
        s = (ns - 20 * 10**9) / 1e9
        out.append((ns, "/tf", [edge(ns, "fast_base", "fast", (0.1 + 0.3 * s, -0.2 * s, 0.05),
                                     rotation((1, 2, 2), 0.5 + 2 * s))]))
    for j in range(14):
        ns = 19950 * 10**6 + round(j * 1e9 / 37)
        out.append((ns, "/tf", [edge(ns, "fast", "slow", (0.02 * j, 0, 0.1),
                                     rotation(z, 0.4 * j))]))
    for k in range(20):
        ns = (30 + k // 10) * 10**9 + (k % 10) * 10**7
        s = (ns - 30 * 10**9) / 1e9
        out.append((ns, "/tf", [edge(ns, "g0", "g1", (0.1 * s, 0, 0), rotation(z, s))]))
    for j in range(12):
        ns = 30005 * 10**6 + j * 10**8
        out.append((ns, "/tf", [edge(ns, "g1", "g2", (0, 0.01 * j, 0), rotation(x, 0.1 * j))]))
    for k in range(3):
        ns = 40 * 10**9 + k * 10**8
        out.append((ns, "/tf", [edge(ns, "x0", "x1", (0.1 * k, 0, 0), rotation(z, 0))]))
    for j in range(2):
        ns = 50 * 10**9 + j * 10**8
        out.append((ns, "/tf", [edge(ns, "x1", "x2", (0, 0.1 * j, 0), rotation(z, 0))]))
    return sorted(out, key=lambda m: m[0])


def write_chain(path):
    with rosbag.Bag(path, "w", compression="lz4") as bag:
        for ns, topic, transforms in chain_messages():
            bag.write(topic, TFMessage(transforms), rospy.Time(ns // 10**9, ns % 10**9))


for c in ("none", "bz2", "lz4"):
    write("tiny_%s.bag" % c, c)
write_chain("chain.bag")
