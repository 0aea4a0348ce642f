#!/usr/bin/env python3
"""Extract one pose log from a ROS 1 bag as a TUM file that axxb reads.

    rosbag_to_tum.py BAG SOURCE OUT.tum

SOURCE is either
  * a topic of geometry_msgs/PoseStamped, PoseWithCovarianceStamped, TransformStamped or
    nav_msgs/Odometry (one pose per message; header.stamp), or
  * PARENT:CHILD, a transform looked up in /tf and /tf_static: T_PARENT_CHILD, chained through the
    tf tree when the two frames are not one edge apart. At most one edge of the chain may move
    (the others come from /tf_static, or are constant); the log then has the moving edge's stamps.

Each line is "t tx ty tz qx qy qz qw" (TUM), t = header.stamp in seconds written exactly
(secs.nsecs, no rounding), the quaternion as stored (Hamilton, x y z w). Frames in the file's
header comment. Needs Debian's python3-rosbag (run with the system python3). axxb also reads
bags itself by the same rules (`axxb calibrate --bag`, `axxb convert --bag`; io/include/axxb/io/
rosbag.h); this script is for those who prefer TUM files. Exit 0 ok, 1 the source is not in the
bag, 2 bad arguments.
"""
import sys

try:
    import rosbag
except ImportError:
    sys.exit("rosbag_to_tum: error: needs python3-rosbag (apt-get install python3-rosbag) and "
             "the system python3 (/usr/bin/python3)")

POSE_TYPES = ("geometry_msgs/PoseStamped", "geometry_msgs/PoseWithCovarianceStamped",
              "geometry_msgs/TransformStamped", "nav_msgs/Odometry")


def fail(code, message):
    sys.stderr.write("rosbag_to_tum: error: %s\n" % message)
    sys.exit(code)


def stamp(s):
    return "%d.%09d" % (s.secs, s.nsecs)


def pose_of(msg_type, m):
    """(stamp string, (x y z), (qx qy qz qw)) of one pose message."""
    if msg_type == "geometry_msgs/TransformStamped":
        t, q = m.transform.translation, m.transform.rotation
    else:
        p = m.pose.pose if msg_type != "geometry_msgs/PoseStamped" else m.pose
        t, q = p.position, p.orientation
    return stamp(m.header.stamp), (t.x, t.y, t.z), (q.x, q.y, q.z, q.w)


# --- rigid transforms as (translation, quaternion xyzw) tuples -------------------------------
def qmul(a, b):
    ax, ay, az, aw = a
    bx, by, bz, bw = b
    return (aw * bx + ax * bw + ay * bz - az * by, aw * by - ax * bz + ay * bw + az * bx,
            aw * bz + ax * by - ay * bx + az * bw, aw * bw - ax * bx - ay * by - az * bz)


def rotate(q, v):
    x, y, z, _ = qmul(qmul(q, (v[0], v[1], v[2], 0.0)), (-q[0], -q[1], -q[2], q[3]))
    return (x, y, z)


def compose(a, b):  # T_a * T_b
    t = rotate(a[1], b[0])
    return ((a[0][0] + t[0], a[0][1] + t[1], a[0][2] + t[2]), qmul(a[1], b[1]))


def invert(a):
    qi = (-a[1][0], -a[1][1], -a[1][2], a[1][3])
    t = rotate(qi, a[0])
    return ((-t[0], -t[1], -t[2]), qi)


def read_topic(bag, topic, msg_type):
    rows = []
    for _, m, _ in bag.read_messages(topics=[topic]):
        rows.append(pose_of(msg_type, m))
    return rows


def read_tf(bag):
    """Edges (parent, child) -> list of (stamp string, transform), and which came from tf_static."""
    edges, static = {}, set()
    for topic, m, _ in bag.read_messages(topics=["/tf", "/tf_static", "tf", "tf_static"]):
        for tr in m.transforms:
            key = (tr.header.frame_id.lstrip("/"), tr.child_frame_id.lstrip("/"))
            t, q = tr.transform.translation, tr.transform.rotation
            edges.setdefault(key, []).append((stamp(tr.header.stamp), ((t.x, t.y, t.z),
                                                                      (q.x, q.y, q.z, q.w))))
            if topic.lstrip("/") == "tf_static":
                static.add(key)
    return edges, static


def chain(edges, parent, child):
    """Path parent -> child through the tf tree as [(edge key, inverted?)], or None."""
    nbr = {}
    for (p, c) in edges:
        nbr.setdefault(p, []).append((c, (p, c), False))
        nbr.setdefault(c, []).append((p, (p, c), True))
    seen, frontier = {parent: []}, [parent]
    while frontier:
        nxt = []
        for f in frontier:
            for g, key, inv in nbr.get(f, []):
                if g not in seen:
                    seen[g] = seen[f] + [(key, inv)]
                    nxt.append(g)
        frontier = nxt
    return seen.get(child)


def read_frames(bag, parent, child):
    edges, static = read_tf(bag)
    path = chain(edges, parent, child)
    if path is None:
        pairs = ", ".join("%s:%s" % k for k in sorted(edges)) or "none"
        fail(1, "no tf chain from %s to %s in the bag (its edges: %s)" % (parent, child, pairs))

    def constant(key):
        values = {tr for _, tr in edges[key]}
        return key in static or len(values) == 1

    moving = [k for k, _ in path if not constant(k)]
    if len(moving) > 1:
        fail(1, "the chain %s:%s has %d moving edges (%s); only one can move: record their "
             "composite" % (parent, child, len(moving), ", ".join("%s:%s" % k for k in moving)))
    stamps = [s for s, _ in edges[moving[0]]] if moving else [edges[path[0][0]][-1][0]]
    rows = []
    for i, s in enumerate(stamps):
        T = ((0.0, 0.0, 0.0), (0.0, 0.0, 0.0, 1.0))
        for key, inv in path:
            tr = edges[key][i][1] if key in moving else edges[key][-1][1]
            T = compose(T, invert(tr) if inv else tr)
        rows.append((s, T[0], T[1]))
    return rows


def main(argv):
    if len(argv) != 4:
        fail(2, "usage: rosbag_to_tum.py BAG TOPIC|PARENT:CHILD OUT.tum")
    path, source, out = argv[1:]
    try:
        bag = rosbag.Bag(path)
    except Exception as e:  # rosbag raises its own exception types and IOError
        fail(2, "%s: cannot read the bag: %s" % (path, e))
    with bag:
        types = {t: info.msg_type for t, info in bag.get_type_and_topic_info().topics.items()}
        if source in types:
            if types[source] not in POSE_TYPES:
                fail(1, "%s is %s, not one of %s" % (source, types[source], ", ".join(POSE_TYPES)))
            rows, what = read_topic(bag, source, types[source]), "topic %s" % source
        elif ":" in source and not source.startswith("/"):
            parent, child = source.split(":", 1)
            rows, what = read_frames(bag, parent, child), "T_%s_%s from tf" % (parent, child)
        else:
            fail(1, "%s is not a topic of the bag (topics: %s) nor a PARENT:CHILD frame pair"
                 % (source, ", ".join(sorted(types)) or "none"))
    if not rows:
        fail(1, "%s has no messages" % source)
    with open(out, "w") as f:
        f.write("# axxb pose log from %s, %s; t tx ty tz qx qy qz qw\n" % (path, what))
        for s, t, q in rows:
            f.write("%s %r %r %r %r %r %r %r\n" % ((s,) + tuple(t) + tuple(q)))


if __name__ == "__main__":
    main(sys.argv)
