#!/usr/bin/env python3
"""Extract one pose log from a ROS 1 bag as a TUM file that axxb reads.

    rosbag_to_tum.py BAG SOURCE OUT.tum

SOURCE is either
  * a topic of geometry_msgs/PoseStamped, PoseWithCovarianceStamped, TransformStamped or
    nav_msgs/Odometry (one pose per message; header.stamp), or
  * PARENT:CHILD, a transform looked up in /tf and /tf_static: T_PARENT_CHILD, chained through the
    tf tree when the two frames are not one edge apart, as tf2's lookupTransform does at each
    stamp. Edges on /tf_static or with all transforms equal are constant (their last value). The
    log has the stamps of the moving edge with the fewest transforms (ties: the one nearest
    PARENT); every other moving edge gives its own transform at a matching stamp, else one
    interpolated between its two neighbours (rotation by slerp on the shortest arc, translation
    linearly: tf2's rule). Stamps outside another moving edge's time range (no extrapolation), or
    whose neighbours on it are more than max(0.5 s, 10 x its median interval) apart (a gap:
    interpolating would invent motion), are dropped with a warning that counts them.

Each line is "t tx ty tz qx qy qz qw" (TUM), t = header.stamp in seconds written exactly
(secs.nsecs, no rounding), the quaternion as stored (Hamilton, x y z w). Frames in the file's
header comment. Needs Debian's python3-rosbag (run with the system python3). axxb also reads
bags itself by the same rules, giving the same rows (`axxb calibrate --bag`, `axxb convert
--bag`; io/include/axxb/io/rosbag.h); this script is for those who prefer TUM files. Exit 0 ok,
1 the source is not in the bag (or a chain has no stamp left), 2 bad arguments.
"""
import bisect
import math
import sys

try:
    import rosbag
except ImportError:
    sys.exit("rosbag_to_tum: error: needs python3-rosbag (apt-get install python3-rosbag) and "
             "the system python3 (/usr/bin/python3)")

# The gap rule (io/include/axxb/io/rosbag.h names and explains it): a moving edge is not
# interpolated between transforms more than max(MIN_GAP_NS, GAP_INTERVALS x its median interval)
# apart.
MIN_GAP_NS = 500000000
GAP_INTERVALS = 10
GAP_RULE = "max(0.5 s, 10 median intervals)"

POSE_TYPES = ("geometry_msgs/PoseStamped", "geometry_msgs/PoseWithCovarianceStamped",
              "geometry_msgs/TransformStamped", "nav_msgs/Odometry")


def fail(code, message):
    sys.stderr.write("rosbag_to_tum: error: %s\n" % message)
    sys.exit(code)


def stamp(s):
    return "%d.%09d" % (s.secs, s.nsecs)


def stamp_text(ns):
    return "%d.%09d" % divmod(ns, 10**9)


def nanoseconds(text):
    secs, nsecs = text.split(".")
    return int(secs) * 10**9 + int(nsecs)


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


def timeline(values):
    """A moving edge's transforms by stamp: ([ns], [transform], largest gap interpolated across).
    Of transforms with one stamp the first read counts, as in tf2's cache."""
    stamps, trs = [], []
    for s, tr in sorted(values, key=lambda v: nanoseconds(v[0])):
        if not stamps or stamps[-1] != nanoseconds(s):
            stamps.append(nanoseconds(s))
            trs.append(tr)
    steps = sorted(b - a for a, b in zip(stamps, stamps[1:]))
    median = steps[len(steps) // 2] if steps else 0
    return stamps, trs, max(MIN_GAP_NS, GAP_INTERVALS * median)


def interpolate(a, b, r):
    """tf2's rule: slerp on the shortest arc, translation linearly (axxb's arithmetic, in order)."""
    qa, qb = a[1], b[1]
    if sum(x * y for x, y in zip(qa, qb)) < 0:
        qb = tuple(-x for x in qb)
    minus = sum((x - y) * (x - y) for x, y in zip(qa, qb))
    plus = sum((x + y) * (x + y) for x, y in zip(qa, qb))
    angle = 2 * math.atan2(math.sqrt(minus), math.sqrt(plus))
    t = tuple((1 - r) * x + r * y for x, y in zip(a[0], b[0]))
    if angle == 0:
        return (t, qa)
    s = math.sin(angle)
    wa, wb = math.sin((1 - r) * angle) / s, math.sin(r * angle) / s
    return (t, tuple(wa * x + wb * y for x, y in zip(qa, qb)))


def look_up(line, t):
    """The edge's transform at ns t, or "outside" / "gap" (never extrapolated)."""
    stamps, trs, max_gap = line
    k = bisect.bisect_left(stamps, t)
    if k == len(stamps):
        return "outside"
    if stamps[k] == t:
        return trs[k]
    if k == 0:
        return "outside"
    if stamps[k] - stamps[k - 1] > max_gap:
        return "gap"
    return interpolate(trs[k - 1], trs[k], (t - stamps[k - 1]) / (stamps[k] - stamps[k - 1]))


def warn(message):
    sys.stderr.write("rosbag_to_tum: warning: %s\n" % message)


def chain_rows(edges, path, stamps, clock, moving):
    """T along path at each (stamp, transform) of the clock, and the rows dropped:
    {"outside" | "gap": [count, edges that caused it]}."""
    lines = {k: timeline(edges[k]) for k in moving if k != clock}
    rows, dropped = [], {"outside": [0, []], "gap": [0, []]}
    for s, own in stamps:
        T, why = ((0.0, 0.0, 0.0), (0.0, 0.0, 0.0, 1.0)), None
        for key, inv in path:
            tr = own if key == clock else edges[key][-1][1]
            if key in lines:
                tr = look_up(lines[key], nanoseconds(s))
                if isinstance(tr, str):
                    why = why or tr
                    if key not in dropped[tr][1]:
                        dropped[tr][1].append(key)
                    continue
            T = compose(T, invert(tr) if inv else tr)
        if why:
            dropped[why][0] += 1
        else:
            rows.append((s, T[0], T[1]))
    return rows, dropped


def warn_dropped(dropped, of, order):
    """One warning per reason, counting the rows; edges named in order of first appearance."""
    texts = {"outside": " lie outside the time range of moving edge(s) %s and were dropped (tf "
                        "does not extrapolate)",
             "gap": " fall between transforms of %s more than " + GAP_RULE + " apart and were "
                    "dropped (interpolating across the gap would invent motion)"}
    for why in ("outside", "gap"):
        count, keys = dropped[why]
        if count:
            names = ", ".join("%s:%s" % k for k in sorted(keys, key=order.index))
            warn(str(count) + of + texts[why] % names)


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
    # The clock: the moving edge with the fewest transforms, the first (nearest PARENT) of ties.
    clock = min(moving, key=lambda k: len(edges[k])) if moving else path[0][0]
    stamps = edges[clock] if moving else edges[clock][-1:]
    rows, dropped = chain_rows(edges, path, stamps, clock, moving)
    if not rows:
        ranges = []
        for k in moving:
            ns = timeline(edges[k])[0]
            ranges.append("%s:%s %s to %s s%s" % (k + (stamp_text(ns[0]), stamp_text(ns[-1]),
                                                    " (the clock)" if k == clock else "")))
        fail(1, "the chain %s:%s has no stamp of its clock inside the time ranges of its other "
             "moving edges, with no gap over %s (tf does not extrapolate): %s"
             % (parent, child, GAP_RULE, ", ".join(ranges)))
    of = " of the %d stamps of %s:%s (the chain's clock)" % ((len(stamps),) + clock)
    warn_dropped(dropped, of, list(edges))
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
