"""Tests of the two ways axxb reads ROS 1 bags, on bags written by Debian's python3-rosbag with
the hand as a two-link tf chain (base_link -> flange moving on /tf, flange -> tool0 on /tf_static)
and the eye as a geometry_msgs/PoseStamped topic, made from the bundled robot-arm TUM files:
  * RosbagToTumTest: scripts/rosbag_to_tum.py converts the bag to TUM logs that calibrate to the
    same X and time offset as the TUM files (to 1e-6); its refusals name what the bag holds.
  * AxxbBagTest: axxb's own reader (`axxb calibrate --bag`, `axxb convert --bag`) on bags with
    uncompressed, bz2 and lz4 chunks: the same X and time offset as the TUM files (to 1e-6), the
    same logs (stamps the same doubles, poses to 1e-12, and the very rows the script's TUM file
    gives), and refusals (unknown topic or frame, truncated or missing bag: exit 2, naming it).
    And with the hand split into two moving edges at the same stamps, as robot_state_publisher
    publishes an arm's joints (base_link -> link1 -> tool0): the same X and time offset; on it
    and on tests/io/data/chain.bag (moving edges at different rates, a gap) the very rows the
    script gives.
Run by ctest with the system python3; AXXB_EXE is the axxb executable.
"""

import json
import os
import subprocess
import sys
import tempfile
import unittest

import numpy as np

try:
    import rosbag
    import rospy
    from geometry_msgs.msg import PoseStamped, TransformStamped
    from tf2_msgs.msg import TFMessage
except ImportError as e:  # the test tools are installed by scripts/install-deps.sh
    sys.exit("test_rosbag: needs python3-rosbag, python3-geometry-msgs and python3-tf2-msgs: %s" % e)

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(os.path.dirname(HERE))
SCRIPT = os.path.join(ROOT, "scripts", "rosbag_to_tum.py")
DATA = os.path.join(ROOT, "data", "robot_arm_real")
AXXB = os.environ.get("AXXB_EXE")

# flange -> tool0, the static link of the chain (a rotation about a tilted axis and an offset).
FLANGE_TOOL = (np.array([0.01, -0.02, 0.15]),
               np.array([0.1, -0.2, 0.3, 0.9]) / np.linalg.norm([0.1, -0.2, 0.3, 0.9]))


def read_tum(path):
    rows = []
    with open(path) as f:
        for line in f:
            if line.strip() and not line.startswith("#"):
                c = line.split()
                rows.append((c[0], np.array([float(x) for x in c[1:4]]),
                             np.array([float(x) for x in c[4:8]])))
    return rows


def qmul(a, b):
    ax, ay, az, aw = a
    bx, by, bz, bw = b
    return np.array([aw * bx + ax * bw + ay * bz - az * by, aw * by - ax * bz + ay * bw + az * bx,
                     aw * bz + ax * by - ay * bx + az * bw, aw * bw - ax * bx - ay * by - az * bz])


def rot(q, v):
    return qmul(qmul(q, np.r_[v, 0.0]), q * np.array([-1, -1, -1, 1]))[:3]


def inverse(t, q):
    qi = q * np.array([-1, -1, -1, 1])
    return -rot(qi, t), qi


def compose(a, b):
    return a[0] + rot(a[1], b[0]), qmul(a[1], b[1])


def ros_time(s):
    secs, _, frac = s.partition(".")
    return rospy.Time(int(secs), int((frac + "000000000")[:9]))


def transform(stamp, parent, child, t, q):
    m = TransformStamped()
    m.header.stamp, m.header.frame_id, m.child_frame_id = stamp, parent, child
    m.transform.translation.x, m.transform.translation.y, m.transform.translation.z = t
    r = m.transform.rotation
    r.x, r.y, r.z, r.w = q
    return m


def write_bag(path, hand, eye, compression="none"):
    with rosbag.Bag(path, "w", compression=compression) as bag:
        first = ros_time(hand[0][0])
        static = TFMessage([transform(first, "flange", "tool0", *FLANGE_TOOL)])
        bag.write("/tf_static", static, first)
        tool_flange = inverse(*FLANGE_TOOL)
        for s, t, q in hand:  # base_link -> flange = T_base_tool T_tool_flange
            bt = compose((t, q), tool_flange)
            stamp = ros_time(s)
            bag.write("/tf", TFMessage([transform(stamp, "base_link", "flange", *bt)]), stamp)
        for s, t, q in eye:
            m = PoseStamped()
            m.header.stamp, m.header.frame_id = ros_time(s), "world"
            m.pose.position.x, m.pose.position.y, m.pose.position.z = t
            o = m.pose.orientation
            o.x, o.y, o.z, o.w = q
            bag.write("/camera/pose", m, m.header.stamp)


def joint(k):
    """A time-varying transform M_k for splitting the hand into two moving edges."""
    axis = np.array([0.2, -0.5, 0.8]) / np.linalg.norm([0.2, -0.5, 0.8])
    a = 0.3 + 0.01 * k
    return (np.array([0.1, 0.05 * np.sin(k / 10), 0.2]), np.r_[axis * np.sin(a / 2), np.cos(a / 2)])


def write_arm_bag(path, hand, eye):
    """The hand as base_link -> link1 = T_base_tool M_k and link1 -> tool0 = M_k^-1, both on /tf in
    one message per stamp; their product is the hand pose (to rounding)."""
    with rosbag.Bag(path, "w") as bag:
        for k, (s, t, q) in enumerate(hand):
            m = joint(k)
            stamp = ros_time(s)
            bag.write("/tf", TFMessage([transform(stamp, "base_link", "link1", *compose((t, q), m)),
                                        transform(stamp, "link1", "tool0", *inverse(*m))]), stamp)
        for s, t, q in eye:
            p = PoseStamped()
            p.header.stamp, p.header.frame_id = ros_time(s), "world"
            p.pose.position.x, p.pose.position.y, p.pose.position.z = t
            o = p.pose.orientation
            o.x, o.y, o.z, o.w = q
            bag.write("/camera/pose", p, p.header.stamp)


def convert(bag, source, out):
    return subprocess.run([sys.executable, SCRIPT, bag, source, out], capture_output=True, text=True)


def calibrate(hand, eye, *extra):
    r = subprocess.run([AXXB, "calibrate", "--hand", hand, "--eye", eye, "--quiet"] + list(extra),
                       capture_output=True, text=True)
    if r.returncode != 0:
        raise AssertionError("axxb calibrate exit %d: %s" % (r.returncode, r.stderr))
    return json.loads(r.stdout)


class RosbagToTumTest(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.tmp = tempfile.TemporaryDirectory()
        cls.hand = read_tum(os.path.join(DATA, "hand.tum"))
        cls.eye = read_tum(os.path.join(DATA, "eye.tum"))
        cls.bag = os.path.join(cls.tmp.name, "run.bag")
        write_bag(cls.bag, cls.hand, cls.eye)

    @classmethod
    def tearDownClass(cls):
        cls.tmp.cleanup()

    def path(self, name):
        return os.path.join(self.tmp.name, name)

    def test_topic_and_chain_round_trip(self):
        for source, ref, name in (("/camera/pose", self.eye, "eye.tum"),
                                  ("base_link:tool0", self.hand, "hand.tum")):
            r = convert(self.bag, source, self.path(name))
            self.assertEqual(r.returncode, 0, r.stderr)
            got = read_tum(self.path(name))
            self.assertEqual(len(got), len(ref))
            for (s, t, q), (s0, t0, q0) in zip(got, ref):
                self.assertEqual(ros_time(s), ros_time(s0))  # stamps exact, to the nanosecond
                self.assertLess(np.abs(t - t0).max(), 1e-12)
                # q and -q are one rotation; the chain may return either sign.
                self.assertLess(min(np.abs(q - q0).max(), np.abs(q + q0).max()), 1e-12)

    def test_calibrates_like_the_tum_files(self):
        for source, name in (("/camera/pose", "eye.tum"), ("base_link:tool0", "hand.tum")):
            self.assertEqual(convert(self.bag, source, self.path(name)).returncode, 0)
        a = calibrate(self.path("hand.tum"), self.path("eye.tum"))
        b = calibrate(os.path.join(DATA, "hand.tum"), os.path.join(DATA, "eye.tum"))
        self.assertLess(np.abs(np.array(a["X"]["matrix"]) - np.array(b["X"]["matrix"])).max(), 1e-6)
        self.assertLess(abs(a["time_offset"] - b["time_offset"]), 1e-6)

    def test_refusals_name_what_the_bag_holds(self):
        r = convert(self.bag, "/no/such/topic", self.path("x.tum"))
        self.assertEqual(r.returncode, 1)
        self.assertIn("/camera/pose", r.stderr)
        r = convert(self.bag, "base_link:camera", self.path("x.tum"))
        self.assertEqual(r.returncode, 1)
        self.assertIn("base_link:flange", r.stderr)
        r = convert(self.path("missing.bag"), "/camera/pose", self.path("x.tum"))
        self.assertEqual(r.returncode, 2)
        self.assertFalse(os.path.exists(self.path("x.tum")))


def axxb(*args):
    return subprocess.run([AXXB] + list(args), capture_output=True, text=True)


def data_lines(path):
    with open(path) as f:
        return [line for line in f if not line.startswith("#")]


class AxxbBagTest(unittest.TestCase):
    COMPRESSIONS = ("none", "bz2", "lz4")

    @classmethod
    def setUpClass(cls):
        cls.tmp = tempfile.TemporaryDirectory()
        cls.hand = read_tum(os.path.join(DATA, "hand.tum"))
        cls.eye = read_tum(os.path.join(DATA, "eye.tum"))
        cls.bags = {}
        for c in cls.COMPRESSIONS:
            cls.bags[c] = os.path.join(cls.tmp.name, "run_%s.bag" % c)
            write_bag(cls.bags[c], cls.hand, cls.eye, compression=c)
        cls.tum = calibrate(os.path.join(DATA, "hand.tum"), os.path.join(DATA, "eye.tum"))
        cls.arm = os.path.join(cls.tmp.name, "arm.bag")
        write_arm_bag(cls.arm, cls.hand, cls.eye)

    @classmethod
    def tearDownClass(cls):
        cls.tmp.cleanup()

    def path(self, name):
        return os.path.join(self.tmp.name, name)

    def test_calibrates_like_the_tum_files(self):
        for c, bag in self.bags.items():
            with self.subTest(compression=c):
                a = calibrate("base_link:tool0", "/camera/pose", "--bag", bag)
                dx = np.abs(np.array(a["X"]["matrix"]) - np.array(self.tum["X"]["matrix"])).max()
                self.assertLess(dx, 1e-6)
                self.assertLess(abs(a["time_offset"] - self.tum["time_offset"]), 1e-6)
                self.assertEqual(a["hand"], "%s (base_link:tool0)" % bag)

    def test_convert_reproduces_the_logs(self):
        for c, bag in self.bags.items():
            for source, ref, name in (("/camera/pose", self.eye, "eye"),
                                      ("base_link:tool0", self.hand, "hand")):
                with self.subTest(compression=c, source=source):
                    out = self.path("%s_%s.tum" % (name, c))
                    r = axxb("convert", "--bag", bag, source, out)
                    self.assertEqual(r.returncode, 0, r.stderr)
                    got = read_tum(out)
                    self.assertEqual(len(got), len(ref))
                    for (s, t, q), (s0, t0, q0) in zip(got, ref):
                        # The same double axxb reads from the TUM file's exact decimal stamp.
                        self.assertEqual(float(s), float(s0))
                        self.assertLess(np.abs(t - t0).max(), 1e-12)
                        self.assertLess(min(np.abs(q - q0).max(), np.abs(q + q0).max()), 1e-12)

    def test_same_rows_as_the_script(self):
        for source, name in (("/camera/pose", "eye"), ("base_link:tool0", "hand")):
            script = self.path("%s_script.tum" % name)
            self.assertEqual(convert(self.bags["lz4"], source, script).returncode, 0)
            self.assertEqual(axxb("convert", script, script + ".axxb").returncode, 0)
            r = axxb("convert", "--bag", self.bags["lz4"], source, self.path(name + "_bag.tum"))
            self.assertEqual(r.returncode, 0, r.stderr)
            self.assertEqual(data_lines(script + ".axxb"), data_lines(self.path(name + "_bag.tum")))

    def test_two_moving_edges_calibrate_like_the_tum_files(self):
        a = calibrate("base_link:tool0", "/camera/pose", "--bag", self.arm)
        dx = np.abs(np.array(a["X"]["matrix"]) - np.array(self.tum["X"]["matrix"])).max()
        self.assertLess(dx, 1e-6)
        self.assertLess(abs(a["time_offset"] - self.tum["time_offset"]), 1e-6)

    def test_same_chain_rows_as_the_script_with_several_moving_edges(self):
        chain = os.path.join(ROOT, "tests", "io", "data", "chain.bag")
        for bag, source in ((self.arm, "base_link:tool0"), (chain, "base:tool0"),
                            (chain, "fast_base:tip"), (chain, "tip:fast_base"), (chain, "g0:g2")):
            with self.subTest(bag=bag, source=source):
                script = self.path("chain_script.tum")
                r = convert(bag, source, script)
                self.assertEqual(r.returncode, 0, r.stderr)
                self.assertEqual(axxb("convert", script, script + ".axxb").returncode, 0)
                out = self.path("chain_bag.tum")
                r2 = axxb("convert", "--bag", bag, source, out)
                self.assertEqual(r2.returncode, 0, r2.stderr)
                self.assertEqual(data_lines(script + ".axxb"), data_lines(out))
                # The same drop counts (axxb prefixes the bag's name).
                for line in r.stderr.splitlines():
                    self.assertIn(line.replace("rosbag_to_tum: warning: ", ""), r2.stderr)
        r = convert(chain, "x0:x2", self.path("x.tum"))
        self.assertEqual(r.returncode, 1)
        self.assertIn("x0:x1 40.000000000 to 40.200000000 s", r.stderr)
        r = axxb("convert", "--bag", chain, "x0:x2", self.path("x.tum"))
        self.assertEqual(r.returncode, 2)
        self.assertIn("x0:x1 40.000000000 to 40.200000000 s", r.stderr)

    def test_refusals_name_the_problem(self):
        bag, out = self.bags["bz2"], self.path("x.tum")
        r = axxb("convert", "--bag", bag, "/no/such/topic", out)
        self.assertEqual(r.returncode, 2)
        self.assertIn("/camera/pose (geometry_msgs/PoseStamped)", r.stderr)
        r = axxb("calibrate", "--bag", bag, "--hand", "base_link:camera", "--eye", "/camera/pose")
        self.assertEqual(r.returncode, 2)
        self.assertIn("no tf chain from base_link to camera", r.stderr)
        self.assertIn("base_link:flange, flange:tool0", r.stderr)
        with open(bag, "rb") as f:
            data = f.read()
        cut = self.path("cut.bag")
        with open(cut, "wb") as f:
            f.write(data[: len(data) // 2])
        r = axxb("convert", "--bag", cut, "/camera/pose", out)
        self.assertEqual(r.returncode, 2)
        self.assertIn("axxb: error: %s: the index position" % cut, r.stderr)
        self.assertIn("truncated bag", r.stderr)
        r = axxb("convert", "--bag", self.path("missing.bag"), "/camera/pose", out)
        self.assertEqual(r.returncode, 2)
        self.assertIn("missing.bag: cannot open", r.stderr)
        r = axxb("calibrate", "--bag", bag, "--hand", "base_link:tool0", "--eye", "/camera/pose",
                 "--eye-format", "tum")
        self.assertEqual(r.returncode, 2)
        self.assertIn("a format does not apply to a bag", r.stderr)
        self.assertFalse(os.path.exists(out))


if __name__ == "__main__":
    unittest.main(argv=sys.argv[:1] + sys.argv[1:])
