"""Tests of the OpenCV-compatible front end of the Python module (axxb.calibrate_hand_eye,
axxb.calibrate_robot_world_hand_eye; docs/coming_from_opencv.md), run by ctest like test_axxb.py.

Every reference is computed here with numpy: the cv2 arguments are built from known X and W by
the definitions (gripper2base = T_base_gripper, target2cam = T_cam_target = inverse of the eye
pose T_target_cam), so a wrong frame mapping in the module shows as a wrong X. OpenCV itself is
used only by CompareWithOpenCvTest, which is skipped when python3-opencv is not installed.
"""

import os
import sys
import unittest

import numpy as np

import axxb

HERE = os.path.dirname(os.path.abspath(__file__))
USDA = os.path.join(HERE, "..", "..", "data", "usda_ds1")

# Exact data: X is recovered to rounding (1e-9 rad / relative 1e-9, far above double rounding
# ~1e-15 times the condition of the all-pairs systems, far below any real error).
EXACT_TOL = 1e-9
# usda_ds1 against Tabb's published reference: OpenCV's own calibrateRobotWorldHandEye test
# accepts 1 deg and 50 mm on this data (data/usda_ds1/README.md).
USDA_ROT_TOL_DEG = 1.0
USDA_TRANS_TOL_MM = 50.0
# W comes from a group mean of Q_k X^-1 P_k^-1 (or ml's joint fit): a few orders of rounding more.
EXACT_W_TOL = 1e-8
# mm and m: the same weighting, so the same X up to the solvers' convergence tolerances.
UNIT_INVARIANCE_TOL = 1e-6
# axxb's park-martin and cv2's PARK compute the same rotation from the same pairs.
SAME_ROTATION_TOL_DEG = 1e-6


def hat(w):
    return np.array([[0, -w[2], w[1]], [w[2], 0, -w[0]], [-w[1], w[0], 0]])


def rodrigues(w):
    th = np.linalg.norm(w)
    K = hat(w)
    if th < 1e-12:
        return np.eye(3) + K
    return np.eye(3) + np.sin(th) / th * K + (1 - np.cos(th)) / th**2 * K @ K


def rotation_angle(R):
    """|log(R)| by atan2 (accurate for small angles, unlike arccos of the trace)."""
    v = 0.5 * np.array([R[2, 1] - R[1, 2], R[0, 2] - R[2, 0], R[1, 0] - R[0, 1]])
    return np.arctan2(np.linalg.norm(v), 0.5 * (np.trace(R) - 1))


def pose(R, t):
    H = np.eye(4)
    H[:3, :3] = R
    H[:3, 3] = np.ravel(t)
    return H


def inv(H):
    return pose(H[:3, :3].T, -H[:3, :3].T @ H[:3, 3])


def random_pose(rng, angle, trans):
    return pose(rodrigues(rng.normal(size=3) * angle), rng.normal(size=3) * trans)


def split(Hs):
    """cv2's argument pair: (n, 3, 3) rotations and (n, 3, 1) translations."""
    Hs = np.asarray(Hs)
    return Hs[:, :3, :3].copy(), Hs[:, :3, 3:4].copy()


def exact_scene(rng, n=12):
    """Eye-in-hand: P = T_base_gripper, Q = T_target_cam = W P X."""
    X = random_pose(rng, 0.8, 0.1)
    W = random_pose(rng, 0.8, 1.0)
    P = [random_pose(rng, 0.6, 0.5) for _ in range(n)]
    Q = [W @ p @ X for p in P]
    return X, W, P, Q


def assert_pose_close(test, H, H_true, tol, what):
    rot = rotation_angle(H_true[:3, :3].T @ H[:3, :3])
    trans = np.linalg.norm(H_true[:3, 3] - H[:3, 3]) / np.linalg.norm(H_true[:3, 3])
    test.assertLess(rot, tol, what + ": rotation error %.3g rad" % rot)
    test.assertLess(trans, tol, what + ": relative translation error %.3g" % trans)


class ExactTest(unittest.TestCase):
    """Exact synthetic poses given as cv2 would be given them recover X to rounding."""

    def test_every_cv2_method_recovers_cam2gripper(self):
        X, _, P, Q = exact_scene(np.random.default_rng(1))
        R_g2b, t_g2b = split(P)
        R_t2c, t_t2c = split([inv(q) for q in Q])
        for method in ("ml", 0, 1, 2, 3, 4, "park", "tsai-lenz"):
            R, t = axxb.calibrate_hand_eye(R_g2b, t_g2b, R_t2c, t_t2c, method=method)
            self.assertEqual(R.shape, (3, 3))
            self.assertEqual(t.shape, (3, 1))
            assert_pose_close(self, pose(R, t), X, EXACT_TOL, "method %r" % (method,))

    def test_lists_rodrigues_and_flat_translations_give_the_same_answer(self):
        X, _, P, Q = exact_scene(np.random.default_rng(2))
        R_g2b, t_g2b = split(P)
        R_t2c, t_t2c = split([inv(q) for q in Q])
        ref = pose(*axxb.calibrate_hand_eye(R_g2b, t_g2b, R_t2c, t_t2c, method="park"))
        rvecs = []
        for R in R_t2c:
            th = rotation_angle(R)
            v = 0.5 * np.array([R[2, 1] - R[1, 2], R[0, 2] - R[2, 0], R[1, 0] - R[0, 1]])
            rvecs.append((th / np.sin(th) * v).reshape(3, 1))
        got = pose(*axxb.calibrate_hand_eye(list(R_g2b), list(t_g2b), rvecs, t_t2c[:, :, 0],
                                            method="park"))
        assert_pose_close(self, got, ref, EXACT_TOL, "lists / Rodrigues / (n, 3)")
        assert_pose_close(self, got, X, EXACT_TOL, "lists / Rodrigues / (n, 3)")

    def test_return_result_holds_the_full_answer(self):
        X, W, P, Q = exact_scene(np.random.default_rng(3))
        r = axxb.calibrate_hand_eye(*split(P), *split([inv(q) for q in Q]), return_result=True)
        assert_pose_close(self, r["X"], X, EXACT_TOL, "X")
        assert_pose_close(self, pose(r["R"], r["t"]), X, EXACT_TOL, "R, t")
        assert_pose_close(self, r["target"], W, EXACT_W_TOL, "T_target_base")
        self.assertEqual(r["covariance"].shape, (6, 6))
        self.assertEqual(r["setup"], "eye-in-hand")
        self.assertEqual(len(r["residuals"]["rotation"]), 12 * 11 // 2)
        self.assertLess(np.max(r["residuals"]["translation"]), EXACT_TOL)
        # The solvers now judge their answer too (the checks of `axxb solve`, docs/trust.md).
        self.assertTrue(r["verdict"]["ok"], r["verdict"])

    def test_robot_world_hand_eye(self):
        X, W, P, Q = exact_scene(np.random.default_rng(4))
        # cv2's inputs: world2cam = T_cam_world = Q^-1, base2gripper = T_gripper_base = P^-1.
        R_b2w, t_b2w, R_g2c, t_g2c = axxb.calibrate_robot_world_hand_eye(
            *split([inv(q) for q in Q]), *split([inv(p) for p in P]))
        self.assertEqual(t_b2w.shape, (3, 1))
        assert_pose_close(self, pose(R_b2w, t_b2w), W, EXACT_W_TOL, "base2world")
        assert_pose_close(self, pose(R_g2c, t_g2c), inv(X), EXACT_W_TOL, "gripper2cam")

    def test_shah_and_li_are_refused(self):
        _, _, P, Q = exact_scene(np.random.default_rng(4))
        with self.assertRaisesRegex(ValueError, "SHAH"):
            axxb.calibrate_robot_world_hand_eye(*split(Q), *split(P), 0)


class SetupTest(unittest.TestCase):
    """setup="eye-to-hand": camera fixed, marker on the gripper; same arguments as eye-in-hand."""

    def test_eye_to_hand_recovers_base_camera_and_gripper_marker(self):
        rng = np.random.default_rng(5)
        T_base_cam = random_pose(rng, 1.0, 1.0)
        T_gripper_marker = random_pose(rng, 0.5, 0.1)
        P = [random_pose(rng, 0.6, 0.5) for _ in range(10)]
        # The camera sees the marker: T_cam_marker = T_base_cam^-1 T_base_gripper T_gripper_marker.
        T_cam_marker = [inv(T_base_cam) @ p @ T_gripper_marker for p in P]
        for method in ("ml", "park-martin", "daniilidis"):
            r = axxb.calibrate_hand_eye(*split(P), *split(T_cam_marker), method=method,
                                        setup="eye-to-hand", return_result=True)
            assert_pose_close(self, pose(r["R"], r["t"]), T_base_cam, EXACT_TOL, method)
            assert_pose_close(self, r["target"], T_gripper_marker, EXACT_W_TOL, method)
            self.assertEqual(r["camera_frames"], ("base", "camera"))

    def test_eye_to_hand_data_as_eye_in_hand_is_refused(self):
        rng = np.random.default_rng(6)
        T_base_cam = random_pose(rng, 1.0, 1.0)
        T_gripper_marker = random_pose(rng, 0.5, 0.1)
        P = [random_pose(rng, 0.6, 0.5) for _ in range(10)]
        T_cam_marker = [inv(T_base_cam) @ p @ T_gripper_marker for p in P]
        with self.assertRaises(axxb.DataError):
            axxb.calibrate_hand_eye(*split(P), *split(T_cam_marker))

    def test_bad_setup_name(self):
        _, _, P, Q = exact_scene(np.random.default_rng(7))
        with self.assertRaisesRegex(ValueError, "eye-to-hand"):
            axxb.calibrate_hand_eye(*split(P), *split(Q), setup="eye-on-base")


class ConventionTest(unittest.TestCase):
    """cam2target passed as target2cam raises axxb.DataError naming the argument to invert."""

    def test_cam2target_raises_naming_target2cam(self):
        rng = np.random.default_rng(8)
        _, _, P, Q = exact_scene(rng, n=15)
        # A little noise, as a real log has: the check compares the fit with the noise level.
        Qn = [q @ pose(rodrigues(rng.normal(size=3) * 1e-3), rng.normal(size=3) * 1e-3) for q in Q]
        with self.assertRaisesRegex(axxb.DataError, "R_target2cam, t_target2cam"):
            axxb.calibrate_hand_eye(*split(P), *split(Qn))  # Qn is cam2target: wrong
        R, t = axxb.calibrate_hand_eye(*split(P), *split([inv(q) for q in Qn]))
        self.assertEqual(R.shape, (3, 3))

    def test_bad_shapes_are_value_errors(self):
        _, _, P, Q = exact_scene(np.random.default_rng(9))
        R, t = split(P)
        with self.assertRaisesRegex(ValueError, "t_gripper2base"):
            axxb.calibrate_hand_eye(R, t[:, :2], *split(Q))
        with self.assertRaisesRegex(ValueError, "at least 3"):
            axxb.calibrate_hand_eye(R[:2], t[:2], *split(Q[:2]))
        with self.assertRaisesRegex(ValueError, "unknown method"):
            axxb.calibrate_hand_eye(R, t, *split(Q), method="PARK")


def read_usda():
    """The raw files exactly as OpenCV's test reads them (mm): robot_cali.txt holds
    T_gripper_base (base2gripper), cali.txt the extrinsics [R|t] = T_cam_target (target2cam)."""
    with open(os.path.join(USDA, "raw", "robot_cali.txt")) as f:
        nums = [float(x) for x in f.read().split()]
    n = int(nums[0])
    base2gripper = np.array(nums[1:1 + 16 * n]).reshape(n, 4, 4)
    target2cam = []
    with open(os.path.join(USDA, "raw", "cali.txt")) as f:
        lines = f.read().splitlines()[1:]
    for line in lines[:n]:
        v = [float(x) for x in line.split()[1:]]
        target2cam.append(pose(np.array(v[9:18]).reshape(3, 3), v[18:21]))
    ref = {}
    with open(os.path.join(USDA, "reference_tabb_rwhe.txt")) as f:
        for line in f:
            if line.strip() and not line.startswith("#"):
                name, *v = line.split()
                v = [float(x) for x in v]
                x, y, z, w = v[3:]
                R = np.array([[1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
                              [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
                              [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)]])
                ref[name] = pose(R, np.array(v[:3]) * 1000.0)  # m -> mm, as the raw files
    return base2gripper, np.array(target2cam), ref


def usda_errors(H, H_ref):
    return (np.degrees(rotation_angle(H_ref[:3, :3].T @ H[:3, :3])),
            np.linalg.norm(H_ref[:3, 3] - H[:3, 3]))


class UsdaTest(unittest.TestCase):
    """data/usda_ds1 given exactly as cv2 is given it lands near Tabb's published reference."""

    @classmethod
    def setUpClass(cls):
        cls.base2gripper, cls.target2cam, cls.ref = read_usda()
        cls.gripper2base = np.array([inv(h) for h in cls.base2gripper])

    def test_hand_eye_every_method_near_the_reference(self):
        for method in ("ml", "park", "tsai", "horaud", "andreff", "daniilidis"):
            R, t = axxb.calibrate_hand_eye(*split(self.gripper2base), *split(self.target2cam),
                                           method=method)
            rot, trans = usda_errors(pose(R, t), self.ref["X_hand_eye"])
            print("usda_ds1 calibrate_hand_eye %-10s %.3f deg %.1f mm" % (method, rot, trans))
            self.assertLess(rot, USDA_ROT_TOL_DEG, method)
            self.assertLess(trans, USDA_TRANS_TOL_MM, method)

    def test_robot_world_hand_eye_near_the_reference(self):
        R_b2w, t_b2w, R_g2c, t_g2c = axxb.calibrate_robot_world_hand_eye(
            *split(self.target2cam), *split(self.base2gripper))
        rot, trans = usda_errors(inv(pose(R_g2c, t_g2c)), self.ref["X_hand_eye"])
        print("usda_ds1 calibrate_robot_world_hand_eye X: %.3f deg %.1f mm" % (rot, trans))
        self.assertLess(rot, USDA_ROT_TOL_DEG)
        self.assertLess(trans, USDA_TRANS_TOL_MM)
        rot, trans = usda_errors(pose(R_b2w, t_b2w), self.ref["W_world_base"])
        print("usda_ds1 calibrate_robot_world_hand_eye W: %.3f deg %.1f mm" % (rot, trans))
        self.assertLess(rot, USDA_ROT_TOL_DEG)
        self.assertLess(trans, USDA_TRANS_TOL_MM)

    def test_millimetres_and_metres_give_the_same_answer(self):
        # ml and daniilidis weigh rotation against translation by the data's noise, not by the
        # unit (axxb/solvers/units.h); in mm with fixed weights daniilidis lands 27 deg off.
        for method in ("ml", "daniilidis"):
            R, t = axxb.calibrate_hand_eye(*split(self.gripper2base), *split(self.target2cam),
                                           method=method)
            g2b, t2c = self.gripper2base.copy(), self.target2cam.copy()
            g2b[:, :3, 3] /= 1000
            t2c[:, :3, 3] /= 1000
            Rm, tm = axxb.calibrate_hand_eye(*split(g2b), *split(t2c), method=method)
            self.assertLess(rotation_angle(R.T @ Rm), UNIT_INVARIANCE_TOL, method)
            self.assertLess(np.linalg.norm(t / 1000 - tm), UNIT_INVARIANCE_TOL, method)

    def test_cam2target_raises(self):
        cam2target = np.array([inv(h) for h in self.target2cam])
        with self.assertRaisesRegex(axxb.DataError, "R_target2cam"):
            axxb.calibrate_hand_eye(*split(self.gripper2base), *split(cam2target))


class CompareWithOpenCvTest(unittest.TestCase):
    """Optional: the same call through cv2 (python3-opencv), when installed."""

    def test_same_rotation_as_cv2_park(self):
        try:
            import cv2
        except ImportError:
            self.skipTest("python3-opencv is not installed")
        base2gripper, target2cam, ref = read_usda()
        g2b = np.array([inv(h) for h in base2gripper])
        args = (*split(g2b), *split(target2cam))
        for name, value in (("tsai", cv2.CALIB_HAND_EYE_TSAI), ("park", cv2.CALIB_HAND_EYE_PARK),
                            ("horaud", cv2.CALIB_HAND_EYE_HORAUD),
                            ("andreff", cv2.CALIB_HAND_EYE_ANDREFF),
                            ("daniilidis", cv2.CALIB_HAND_EYE_DANIILIDIS)):
            Rc, tc = cv2.calibrateHandEye(*args, method=value)
            Ra, ta = axxb.calibrate_hand_eye(*args, method=value)
            rot, trans = usda_errors(pose(Ra, ta), pose(Rc, tc))
            print("usda_ds1 axxb vs cv2 %-10s %.4f deg %.1f mm; cv2 vs reference %.3f deg %.1f mm"
                  % ((name, rot, trans) + usda_errors(pose(Rc, tc), ref["X_hand_eye"])))
            if name == "park":
                # Same rotation formula on the same pairs: only rounding apart (degrees).
                self.assertLess(rot, SAME_ROTATION_TOL_DEG)


if __name__ == "__main__":
    unittest.main(argv=sys.argv, verbosity=2)
