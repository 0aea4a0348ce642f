"""Tests of the Python module axxb (python/axxb_module.cc), run by ctest with PYTHONPATH set to
the build tree's python/ folder. Plain unittest; every reference value is computed with numpy
only (SE(3) exp/log written out below), so the checks do not reuse the library's own math.

Conventions: X = T_hand_eye, A_i X = X B_i; tangent vectors (omega, v), right perturbations.
"""

import os
import sys
import tempfile
import unittest

import numpy as np

import axxb


def hat(w):
    return np.array([[0, -w[2], w[1]], [w[2], 0, -w[0]], [-w[1], w[0], 0]])


def so3_left_jacobian(w):
    th = np.linalg.norm(w)
    K = hat(w)
    if th < 1e-8:
        return np.eye(3) + 0.5 * K
    return (np.eye(3) + (1 - np.cos(th)) / th**2 * K + (th - np.sin(th)) / th**3 * K @ K)


def se3_exp(xi):
    """exp of xi = (omega, v): R = Rodrigues(omega), t = J_l(omega) v."""
    w, v = np.asarray(xi[:3], float), np.asarray(xi[3:], float)
    th = np.linalg.norm(w)
    K = hat(w)
    if th < 1e-12:
        R = np.eye(3) + K
    else:
        R = np.eye(3) + np.sin(th) / th * K + (1 - np.cos(th)) / th**2 * K @ K
    H = np.eye(4)
    H[:3, :3] = R
    H[:3, 3] = so3_left_jacobian(w) @ v
    return H


def rotation_angle(R):
    """Angle of a rotation matrix as atan2(|axial|, trace - 1): accurate to rounding at 0 (about
    1e-16 rad), where the inverse cosine of (trace - 1) / 2 cannot resolve angles below about
    1.5e-8 rad (its derivative is infinite at 1): exact answers would read as 2e-8 rad."""
    axial = np.array([R[2, 1] - R[1, 2], R[0, 2] - R[2, 0], R[1, 0] - R[0, 1]])
    return float(np.arctan2(np.linalg.norm(axial), np.trace(R) - 1))


def se3_log(H):
    """log^v of a rigid motion (angle below pi): omega from the rotation, v = J_l^-1 t."""
    R, t = H[:3, :3], H[:3, 3]
    th = rotation_angle(R)
    axial = np.array([R[2, 1] - R[1, 2], R[0, 2] - R[2, 0], R[1, 0] - R[0, 1]])
    if th < 1e-10:
        w = axial / 2
    else:
        w = th / (2 * np.sin(th)) * axial
    return np.concatenate([w, np.linalg.solve(so3_left_jacobian(w), t)])


def inv(H):
    out = np.eye(4)
    out[:3, :3] = H[:3, :3].T
    out[:3, 3] = -H[:3, :3].T @ H[:3, 3]
    return out


def rotation_error(R_true, R_est):
    return rotation_angle(R_true.T @ R_est)


TRUE_X = se3_exp([0.4, -0.9, 1.3, 0.05, -0.12, 0.08])


def exact_motions(n, seed):
    """A_i = exp(xi_i), xi_i Gaussian with distinct rotation spreads (the Batch method needs
    distinct eigenvalues of the rotation covariance), B_i = X^-1 A_i X exactly."""
    rng = np.random.default_rng(seed)
    mean = np.array([0.3, 0.2, -0.1, 0.1, 0.0, 0.05])
    std = np.array([0.25, 0.45, 0.7, 0.1, 0.2, 0.3])
    A = np.stack([se3_exp(mean + std * rng.standard_normal(6)) for _ in range(n)])
    Xi = inv(TRUE_X)
    B = np.stack([Xi @ a @ TRUE_X for a in A])
    return A, B


class ImportTest(unittest.TestCase):
    def test_module_has_api(self):
        for name in ("solve", "mean_cov", "calibrate", "methods", "DataError"):
            self.assertTrue(hasattr(axxb, name), name)
        self.assertTrue(issubclass(axxb.DataError, RuntimeError))
        self.assertIn("park-martin", axxb.methods())
        self.assertIn("batch", axxb.methods())


class SolveTest(unittest.TestCase):
    def check_x(self, X, tol):
        self.assertEqual(X.shape, (4, 4))
        self.assertLess(rotation_error(TRUE_X[:3, :3], X[:3, :3]), tol)
        self.assertLess(np.linalg.norm(X[:3, 3] - TRUE_X[:3, 3]) / np.linalg.norm(TRUE_X[:3, 3]),
                        tol)
        np.testing.assert_array_equal(X[3], [0, 0, 0, 1])

    def test_park_martin_exact_pairs(self):
        A, B = exact_motions(20, seed=1)
        self.check_x(axxb.solve(A, B), 1e-10)
        self.check_x(axxb.solve(A, B, method="park-martin"), 1e-10)

    def test_other_paired_method(self):
        A, B = exact_motions(20, seed=2)
        self.check_x(axxb.solve(A, B, method="daniilidis"), 1e-8)

    def test_batch_exact_shuffled_sets(self):
        # Required: exact shuffled sets solved to 1e-8 without correspondence.
        for seed in range(3):
            A, B = exact_motions(200, seed=10 + seed)
            B = B[np.random.default_rng(seed).permutation(len(B))]
            self.check_x(axxb.solve(A, B, method="batch", unordered=True), 1e-8)
            self.check_x(axxb.solve(A, B, unordered=True), 1e-8)

    def test_batch_ignores_order(self):
        A, B = exact_motions(100, seed=5)
        rng = np.random.default_rng(0)
        X1 = axxb.solve(A, B, method="batch", unordered=True)
        X2 = axxb.solve(A[rng.permutation(100)], B[rng.permutation(100)], method="batch",
                        unordered=True)
        np.testing.assert_allclose(X1, X2, atol=1e-9)

    def test_accepts_lists_and_float32(self):
        A, B = exact_motions(10, seed=3)
        self.check_x(axxb.solve(A.tolist(), B.tolist()), 1e-10)
        self.check_x(axxb.solve(A.astype(np.float32), B.astype(np.float32)), 1e-4)


class ErrorTest(unittest.TestCase):
    def test_bad_shapes(self):
        A, B = exact_motions(10, seed=4)
        with self.assertRaises(ValueError):
            axxb.solve(A[:, :3, :], B)
        with self.assertRaises(ValueError):
            axxb.solve(A[0], B[0])
        with self.assertRaises(ValueError):
            axxb.solve("not an array", B)
        with self.assertRaises(ValueError):
            axxb.solve(A, B[:9])  # paired methods need equal sizes

    def test_not_rigid(self):
        A, B = exact_motions(10, seed=4)
        A[3, :3, :3] *= 2
        with self.assertRaisesRegex(ValueError, r"A\[3\]"):
            axxb.solve(A, B)
        A, B = exact_motions(10, seed=4)
        A[2, 0, 0] = np.nan
        with self.assertRaises(ValueError):
            axxb.solve(A, B)

    def test_bad_method_and_mode(self):
        A, B = exact_motions(10, seed=4)
        with self.assertRaises(ValueError):
            axxb.solve(A, B, method="no-such-method")
        with self.assertRaises(ValueError):
            axxb.solve(A, B, method="batch")  # batch needs unordered=True
        with self.assertRaises(ValueError):
            axxb.solve(A, B, method="park-martin", unordered=True)

    def test_degenerate_data_raise_data_error(self):
        # Every rotation about the same axis: X is not observable (parallel axes).
        rng = np.random.default_rng(0)
        A = np.stack([se3_exp([0, 0, rng.uniform(0.3, 1.0), *rng.standard_normal(3)])
                      for _ in range(12)])
        B = np.stack([inv(TRUE_X) @ a @ TRUE_X for a in A])
        with self.assertRaises(axxb.DataError) as ctx:
            axxb.solve(A, B)
        self.assertIn("degenerate", str(ctx.exception))
        with self.assertRaises(RuntimeError):
            axxb.solve(A, B, method="batch", unordered=True)

    def test_too_few_for_batch(self):
        A, B = exact_motions(5, seed=6)
        with self.assertRaisesRegex(RuntimeError, "too_few_samples"):
            axxb.solve(A, B, method="batch", unordered=True)


class SameValidationAsFilesTest(unittest.TestCase):
    """Arrays are checked and repaired as the pose-file reader does (io::rigid_from_matrix)."""

    def test_rotations_printed_with_6_digits_are_repaired(self):
        A, B = exact_motions(10, seed=4)
        A6, B6 = A.copy(), B.copy()
        A6[:, :3, :3] = np.round(A[:, :3, :3], 6)
        B6[:, :3, :3] = np.round(B[:, :3, :3], 6)
        dev = max(np.linalg.norm(R.T @ R - np.eye(3)) for R in A6[:, :3, :3])
        self.assertGreater(dev, 1e-6)  # beyond So3::from_matrix's default tolerance
        X = axxb.solve(A6, B6)
        self.assertLess(rotation_error(TRUE_X[:3, :3], X[:3, :3]), 1e-4)
        with self.assertRaisesRegex(ValueError, r"A\[0\].*not orthonormal"):
            A6[0, :3, :3] *= 1.01  # |R^T R - I|_F ~ 0.035 > 1e-3, as the reader refuses
            axxb.solve(A6, B6)

    def test_translations_above_1e150_are_refused(self):
        A, B = exact_motions(10, seed=4)
        A[1, 0, 3] = 1e300
        with self.assertRaisesRegex(ValueError, r"A\[1\].*1e150"):
            axxb.solve(A, B)
        H = np.tile(np.eye(4), (3, 1, 1))
        H[2, 1, 3] = -1e151
        with self.assertRaisesRegex(ValueError, r"H\[2\].*1e150"):
            axxb.mean_cov(H)


class MeanCovTest(unittest.TestCase):
    def test_matches_numpy_definition(self):
        rng = np.random.default_rng(3)
        M_true = se3_exp([0.5, -0.2, 0.9, 1.0, 2.0, -0.5])
        H = np.stack([M_true @ se3_exp(np.array([0.2, 0.3, 0.1, 0.05, 0.1, 0.2]) *
                                       rng.standard_normal(6)) for _ in range(300)])
        M, Sigma = axxb.mean_cov(H)
        self.assertEqual(M.shape, (4, 4))
        self.assertEqual(Sigma.shape, (6, 6))
        # The mean solves sum_i log^v(M^-1 H_i) = 0 and Sigma = mean of x_i x_i^T (Eqs. 50-51).
        x = np.stack([se3_log(inv(M) @ h) for h in H])
        np.testing.assert_allclose(x.mean(axis=0), np.zeros(6), atol=1e-10)
        np.testing.assert_allclose(Sigma, x.T @ x / len(x), atol=1e-10)
        np.testing.assert_allclose(Sigma, Sigma.T, atol=1e-15)

    def test_weights(self):
        H = np.stack([se3_exp([0.1 * k, 0, 0, 0, 0, 0]) for k in range(3)])
        M, Sigma = axxb.mean_cov(H, weights=[1.0, 0.0, 1.0])
        np.testing.assert_allclose(M, se3_exp([0.1, 0, 0, 0, 0, 0]), atol=1e-12)
        np.testing.assert_allclose(Sigma[0, 0], 0.01, atol=1e-12)

    def test_identical_poses(self):
        H = np.stack([TRUE_X] * 5)
        M, Sigma = axxb.mean_cov(H)
        np.testing.assert_allclose(M, TRUE_X, atol=1e-12)
        np.testing.assert_allclose(Sigma, np.zeros((6, 6)), atol=1e-20)

    def test_bad_input(self):
        with self.assertRaises(ValueError):
            axxb.mean_cov(np.zeros((0, 4, 4)))
        with self.assertRaises(ValueError):
            axxb.mean_cov(np.zeros((3, 3, 3)))
        with self.assertRaises(ValueError):
            axxb.mean_cov(np.stack([np.eye(4)] * 3), weights=[1.0, 2.0])


def quaternion_xyzw(R):
    """Unit quaternion (x, y, z, w), w >= 0, by Shepperd's largest-pivot method."""
    tr = np.trace(R)
    k = int(np.argmax([tr, R[0, 0], R[1, 1], R[2, 2]]))
    if k == 0:
        w = np.sqrt(1 + tr) / 2
        q = np.array([(R[2, 1] - R[1, 2]) / (4 * w), (R[0, 2] - R[2, 0]) / (4 * w),
                      (R[1, 0] - R[0, 1]) / (4 * w), w])
    else:
        i = k - 1
        j, m = (i + 1) % 3, (i + 2) % 3
        v = np.zeros(3)
        v[i] = np.sqrt(1 + 2 * R[i, i] - tr) / 2
        v[j] = (R[j, i] + R[i, j]) / (4 * v[i])
        v[m] = (R[m, i] + R[i, m]) / (4 * v[i])
        w = (R[m, j] - R[j, m]) / (4 * v[i])
        q = np.array([*v, w])
    return q if q[3] >= 0 else -q


def tum_rows(stamps, poses):
    """(n, 8) TUM rows t x y z qx qy qz qw."""
    return np.array([[t, *H[:3, 3], *quaternion_xyzw(H[:3, :3])] for t, H in zip(stamps, poses)])


class QuaternionHelperTest(unittest.TestCase):
    def test_round_trip(self):
        rng = np.random.default_rng(9)
        for _ in range(50):
            w = rng.standard_normal(3)
            w *= rng.uniform(0, np.pi) / np.linalg.norm(w)
            R = se3_exp([*w, 0, 0, 0])[:3, :3]
            x, y, z, qw = quaternion_xyzw(R)
            R2 = np.array([[1 - 2 * (y * y + z * z), 2 * (x * y - z * qw), 2 * (x * z + y * qw)],
                           [2 * (x * y + z * qw), 1 - 2 * (x * x + z * z), 2 * (y * z - x * qw)],
                           [2 * (x * z - y * qw), 2 * (y * z + x * qw), 1 - 2 * (x * x + y * y)]])
            np.testing.assert_allclose(R, R2, atol=1e-12)


def hand_pose(t):
    """A smooth, non-periodic hand trajectory P(t) = T_base_hand (angles stay below ~1.3 rad)."""
    xi = np.array([
        0.5 * np.sin(0.31 * t) + 0.2 * np.sin(1.13 * t + 0.4),
        0.6 * np.sin(0.47 * t + 1.0) + 0.15 * np.cos(1.71 * t),
        0.4 * np.cos(0.23 * t) + 0.25 * np.sin(0.83 * t + 2.0),
        0.3 * np.sin(0.37 * t) + 0.1 * np.sin(1.9 * t),
        0.25 * np.cos(0.53 * t + 0.3) + 0.08 * np.sin(1.3 * t),
        0.2 * np.sin(0.29 * t + 1.7) + 0.1 * np.cos(0.97 * t),
    ])
    return se3_exp(xi)


class CalibrateTest(unittest.TestCase):
    TAU = 0.137
    W = se3_exp([-0.3, 0.6, 0.2, 1.0, -0.4, 0.7])

    @classmethod
    def setUpClass(cls):
        th = np.arange(0.0, 40.0, 0.01)  # hand 100 Hz
        te = np.arange(1.0, 38.0, 1 / 30)  # eye 30 Hz, stamps on the eye clock
        cls.hand = tum_rows(th, [hand_pose(t) for t in th])
        cls.eye = tum_rows(te, [cls.W @ hand_pose(s + cls.TAU) @ TRUE_X for s in te])

    def logs(self):
        return self.hand.copy(), self.eye.copy()

    def check(self, res):
        X = res["X"]["matrix"]
        self.assertLess(rotation_error(TRUE_X[:3, :3], X[:3, :3]), 1e-3)
        self.assertLess(np.linalg.norm(X[:3, 3] - TRUE_X[:3, 3]) / np.linalg.norm(TRUE_X[:3, 3]),
                        1e-2)
        self.assertAlmostEqual(res["time_offset"], self.TAU, delta=2e-3)
        np.testing.assert_allclose(res["X"]["translation"], X[:3, 3])
        self.assertEqual(res["X"]["quaternion_xyzw"].shape, (4,))
        for key in ("W", "time_offset_std", "covariance", "residuals", "diagnostics"):
            self.assertIn(key, res)

    def test_arrays(self):
        hand, eye = self.logs()
        try:
            res = axxb.calibrate(hand, eye)
        except NotImplementedError as e:
            self.skipTest(str(e))
        self.check(res)

    def test_threads_do_not_change_a_bit(self):
        hand, eye = self.logs()
        one = axxb.calibrate(hand, eye, threads=1)
        two = axxb.calibrate(hand, eye, threads=2)
        np.testing.assert_array_equal(one["X"]["matrix"], two["X"]["matrix"])
        self.assertEqual(one["time_offset"], two["time_offset"])
        np.testing.assert_array_equal(one["covariance"], two["covariance"])
        with self.assertRaises(ValueError):
            axxb.calibrate(hand, eye, threads=-1)

    def test_paths(self):
        hand, eye = self.logs()
        with tempfile.TemporaryDirectory() as d:
            for name, rows in (("hand.tum", hand), ("eye.tum", eye)):
                np.savetxt(os.path.join(d, name), rows, fmt="%.17g")
            try:
                res = axxb.calibrate(os.path.join(d, "hand.tum"), os.path.join(d, "eye.tum"))
            except NotImplementedError as e:
                self.skipTest(str(e))
        self.check(res)
        self.assertTrue(res["hand"].endswith("hand.tum"))

    def test_bad_input(self):
        hand, eye = self.logs()
        if "no axxb::calibrate" in (axxb.calibrate.__doc__ or ""):
            self.skipTest("no calibrate module")
        with self.assertRaises(ValueError):
            axxb.calibrate(hand[:, :7], eye)
        with self.assertRaises(ValueError):
            axxb.calibrate("/nonexistent/hand.tum", eye)
        with self.assertRaises(ValueError):
            axxb.calibrate(hand[::-1], eye)  # stamps must increase
        with self.assertRaises(ValueError):
            axxb.calibrate(hand, eye, loss="square")

    def test_paths_and_format_names_are_checked(self):
        hand, eye = self.logs()
        if "no axxb::calibrate" in (axxb.calibrate.__doc__ or ""):
            self.skipTest("no calibrate module")
        with tempfile.TemporaryDirectory() as d:
            path = os.path.join(d, "hand.tum")
            np.savetxt(path, hand, fmt="%.17g")
            # The C library would stop at the NUL and read hand.tum: refuse instead.
            with self.assertRaisesRegex(ValueError, "NUL"):
                axxb.calibrate(path + "\0.ignored", eye)
        with self.assertRaisesRegex(ValueError, "unknown pose format 'bogus'"):
            axxb.calibrate(hand, eye, hand_format="bogus")
        with self.assertRaisesRegex(ValueError, "eye_format 'kitti' does not apply to an array"):
            axxb.calibrate(hand, eye, eye_format="kitti")
        big = hand.copy()
        big[5, 2] = 1e300
        with self.assertRaisesRegex(ValueError, r"hand row 5: ty = 1e\+300 is too large"):
            axxb.calibrate(big, eye)


def verdict_logs(noise, seed=5, kind="general"):
    """Hand and eye TUM rows from hand_pose (kind "general"), its rotation about z alone
    ("single_axis"), or motion scaled to 1e-5 ("motionless"), with right-multiplied pose noise
    exp(eta), eta ~ N(0, noise^2 I6)."""
    rng = np.random.default_rng(seed)

    def P(t):
        if kind == "general":
            return hand_pose(t)
        xi = se3_log(hand_pose(t))
        if kind == "single_axis":
            xi[:2] = 0
        else:
            xi *= 1e-5
        return se3_exp(xi)

    def noisy(H):
        return H @ se3_exp(noise * rng.standard_normal(6)) if noise > 0 else H

    th = np.arange(0.0, 30.0, 0.01)
    te = np.arange(1.0, 28.0, 1 / 30)
    hand = tum_rows(th, [noisy(P(t)) for t in th])
    eye = tum_rows(te, [noisy(CalibrateTest.W @ P(s + CalibrateTest.TAU) @ TRUE_X) for s in te])
    return hand, eye


class VerdictTest(unittest.TestCase):
    """The library's verdict through Python: the refusals of `axxb calibrate` (docs/trust.md)."""

    NOISE = (0.0, 1e-5, 1e-3)

    def refused(self, hand, eye, *words, **kw):
        with self.assertRaises(axxb.DataError) as cm:
            axxb.calibrate(hand, eye, **kw)
        msg = str(cm.exception)
        self.assertTrue(any(w in msg for w in words), msg)

    def test_good_logs_pass(self):
        for n in self.NOISE:
            res = axxb.calibrate(*verdict_logs(n))
            self.assertTrue(res["verdict"]["ok"], n)
            self.assertTrue(all(c["ok"] for c in res["verdict"]["checks"]), n)

    def test_degenerate_logs_raise_naming_the_problem(self):
        for n in self.NOISE:
            self.refused(*verdict_logs(n, kind="motionless"), "excitation", "weak correlation",
                         "flat")
            self.refused(*verdict_logs(n, kind="single_axis"), "rotation_axes", "parallel")
            hand, eye = verdict_logs(n)
            hand[:, 1:4] *= 1000
            self.refused(hand, eye, "hand in mm, eye in m")

    def test_inverted_eye_log_raises_in_python_too(self):
        for n in self.NOISE:
            hand, eye = verdict_logs(n)
            inv = tum_rows(eye[:, 0], [inv_of_row(r) for r in eye])
            self.refused(hand, inv, "invert_eye", "--invert-eye")
            res = axxb.calibrate(hand, inv, conventions="auto")
            self.assertEqual(res["conventions"]["eye"], "inverted")

    def test_force_returns_the_answer_with_the_failed_checks(self):
        res = axxb.calibrate(*verdict_logs(1e-3, kind="single_axis"), force=True)
        self.assertFalse(res["verdict"]["ok"])
        failed = {c["name"] for c in res["verdict"]["checks"] if not c["ok"]}
        self.assertIn("rotation_axes", failed)


def inv_of_row(row):
    """The TUM row's pose inverted, as a 4x4 matrix."""
    x, y, z, qw = row[4:8]
    R = np.array([[1 - 2 * (y * y + z * z), 2 * (x * y - z * qw), 2 * (x * z + y * qw)],
                  [2 * (x * y + z * qw), 1 - 2 * (x * x + z * z), 2 * (y * z - x * qw)],
                  [2 * (x * z - y * qw), 2 * (y * z + x * qw), 1 - 2 * (x * x + y * y)]])
    H = np.eye(4)
    H[:3, :3] = R
    H[:3, 3] = row[1:4]
    return inv(H)


def key_tree(obj):
    """The nested key structure of a JSON-like object: dicts by key, lists element by element,
    everything else (numbers, strings, numpy arrays, None) a leaf."""
    if isinstance(obj, dict):
        return {k: key_tree(v) for k, v in obj.items()}
    if isinstance(obj, list) and any(isinstance(v, dict) for v in obj):
        return [key_tree(v) for v in obj]
    return None  # numbers, strings, None, numpy arrays and (nested) lists of numbers


# Keys `axxb calibrate` adds outside the shared builder: none (the convention check and the
# verdict run inside calibrate::calibrate, so Python has them too).
CLI_ONLY_KEYS = set()


def batch_sets(stds, noise, seed, n=3000):
    """Unordered sets as tests/batch/batch_data.h builds them: A_i = M exp(xi_i) with rotation
    stds 0.195 * stds (rad; (1, 1, 1) is the nearly isotropic case of docs/trust.md, "Batch"),
    B the shuffled X^-1 A_i X, each times exp(eta), eta ~ N(0, diag(s^2 I3, (0.1 s)^2 I3))."""
    rng = np.random.default_rng(seed)
    sd = 0.195 * np.asarray(stds, float)
    M = se3_exp([0.5, -0.4, 0.45, 0.2, 0.1, -0.15])
    Xi = inv(TRUE_X)
    A, B = [], []
    for _ in range(n):
        xi = np.concatenate([sd * rng.standard_normal(3), 0.3 * sd * rng.standard_normal(3)])
        a = M @ se3_exp(xi)
        eta = np.concatenate([noise * rng.standard_normal(3), 0.1 * noise * rng.standard_normal(3)])
        A.append(a)
        B.append(Xi @ a @ TRUE_X @ se3_exp(eta))
    B = [B[k] for k in rng.permutation(n)]
    return np.stack(A), np.stack(B)


class BatchVerdictTest(unittest.TestCase):
    """axxb.solve(unordered=True) holds the Batch answer to its checks as `axxb solve --unordered
    --method batch` does: a nearly isotropic rotation spread is refused at noise 1e-5 and 1e-3
    (its axes are sampling, not motion), a clearly anisotropic one answered with verdict ok."""

    def test_isotropic_refused_anisotropic_answered(self):
        for noise in (1e-5, 1e-3):
            A, B = batch_sets((1, 1, 1), noise, seed=11)
            with self.assertRaises(axxb.DataError) as cm:
                axxb.solve(A, B, unordered=True)
            self.assertIn("spread_anisotropy", str(cm.exception))
            forced = axxb.solve(A, B, unordered=True, force=True, return_result=True)
            self.assertFalse(forced["verdict"]["ok"])
            A, B = batch_sets((1, 2, 3), noise, seed=12, n=1000)
            r = axxb.solve(A, B, unordered=True, return_result=True)
            self.assertTrue(r["verdict"]["ok"], r["verdict"])
            self.assertEqual(r["method"], "batch")
            self.assertLess(rotation_error(TRUE_X[:3, :3], r["X"][:3, :3]), 0.01)


class CliKeysTest(unittest.TestCase):
    """axxb.calibrate returns the CLI's JSON (one builder, report::calibration_json): the same
    keys at every level and the same numbers as `axxb calibrate` on the same files."""

    def test_same_keys_and_values_as_the_cli(self):
        exe = os.environ.get("AXXB_EXE")
        if not exe or not os.path.exists(exe):
            self.skipTest("AXXB_EXE (the axxb executable) is not set")
        if "no axxb::calibrate" in (axxb.calibrate.__doc__ or ""):
            self.skipTest("no calibrate module")
        import json
        import subprocess
        CalibrateTest.setUpClass()
        with tempfile.TemporaryDirectory() as d:
            paths = []
            for name, rows in (("hand.tum", CalibrateTest.hand), ("eye.tum", CalibrateTest.eye)):
                paths.append(os.path.join(d, name))
                np.savetxt(paths[-1], rows, fmt="%.17g")
            cli = json.loads(subprocess.run(
                [exe, "calibrate", "--hand", paths[0], "--eye", paths[1]], check=True,
                capture_output=True, text=True).stdout)
            res = axxb.calibrate(paths[0], paths[1])
        cli = {k: v for k, v in cli.items() if k not in CLI_ONLY_KEYS}
        # The CLI also times its reading of the two files; axxb.calibrate reads them the same
        # way but reports the library's stages only.
        self.assertGreaterEqual(cli["diagnostics"]["stage_seconds"].pop("read"), 0)
        self.assertEqual(key_tree(res), key_tree(cli))
        self.assertEqual(set(res), set(cli))
        self.assertGreater(len(res["diagnostics"]["alignment"]), 5)
        np.testing.assert_allclose(res["X"]["matrix"], np.array(cli["X"]["matrix"]), atol=1e-9)
        self.assertAlmostEqual(res["time_offset"], cli["time_offset"], delta=1e-9)
        self.assertIsInstance(res["X"]["matrix"], np.ndarray)
        self.assertEqual(res["covariance"].shape, (6, 6))
        self.assertIsInstance(res["diagnostics"]["refinement"], list)


class InstallTest(unittest.TestCase):
    """`cmake --install --component python` puts an importable module under the prefix."""

    def test_install_and_import(self):
        build = os.environ.get("AXXB_BUILD_DIR")
        pydir = os.environ.get("AXXB_PYTHON_INSTALL_DIR")
        cmake = os.environ.get("AXXB_CMAKE", "cmake")
        if not build or not pydir:
            self.skipTest("AXXB_BUILD_DIR / AXXB_PYTHON_INSTALL_DIR are not set")
        import subprocess
        with tempfile.TemporaryDirectory() as prefix:
            subprocess.run([cmake, "--install", build, "--prefix", prefix, "--component", "python"],
                           check=True, capture_output=True)
            site = os.path.join(prefix, pydir)
            self.assertTrue(any(f.startswith("axxb.") for f in os.listdir(site)), os.listdir(site))
            env = {k: v for k, v in os.environ.items() if k != "PYTHONPATH"}
            env["PYTHONPATH"] = site
            out = subprocess.run(
                [sys.executable, "-c", "import axxb; print(axxb.__file__); print(axxb.methods())"],
                check=True, capture_output=True, text=True, env=env).stdout
            self.assertTrue(out.splitlines()[0].startswith(site), out)
            self.assertIn("park-martin", out)


def solve_verdict_poses(kind, noise, seed=3, n=30):
    """Paired poses P_k (hand), Q_k = W P_k X exp(eta_k) (eye), noise on both logs; kind:
    general, still (the hand never moves), single_axis (rotation about z only)."""
    rng = np.random.default_rng(seed)
    W = se3_exp([0.3, -0.2, 0.5, 1.0, -2.0, 0.5])
    P0 = se3_exp([0.4, 0.1, -0.3, 0.3, 0.2, 0.6])
    P, Q = [], []
    for _ in range(n):
        if kind == "general":
            xi = np.concatenate([0.5 * rng.standard_normal(3), 0.3 * rng.standard_normal(3)])
        elif kind == "single_axis":
            xi = np.concatenate([[0, 0, 1.5 * rng.standard_normal()], 0.3 * rng.standard_normal(3)])
        else:
            xi = np.zeros(6)
        p = P0 @ se3_exp(xi)
        P.append(p @ se3_exp(noise * rng.standard_normal(6)))
        Q.append(W @ p @ TRUE_X @ se3_exp(noise * rng.standard_normal(6)))
    return np.stack(P), np.stack(Q)


class SolveVerdictTest(unittest.TestCase):
    """axxb.solve_poses holds X to the verdict of `axxb solve` (docs/trust.md): degenerate data
    at pose noise 0, 1e-5 and 1e-3 raise DataError naming the problem; force=True answers with
    verdict ok False; good data pass."""

    def refused(self, P, Q, reasons):
        with self.assertRaises(axxb.DataError) as cm:
            axxb.solve_poses(P, Q)
        msg = str(cm.exception)
        self.assertTrue(any(r in msg for r in reasons), msg)
        self.assertTrue(msg.startswith("not_determined") or msg.startswith("degenerate"), msg)

    def test_degenerate_corpus_refused(self):
        for noise in (0.0, 1e-5, 1e-3):
            P, Q = solve_verdict_poses("still", noise)
            self.refused(P, Q, ["excitation", "pure translations", "too little rotation"])
            P, Q = solve_verdict_poses("single_axis", noise)
            self.refused(P, Q, ["rotation_axes", "parallel"])
            P, Q = solve_verdict_poses("general", noise)
            mm = P.copy()
            mm[:, :3, 3] *= 1000
            self.refused(mm, Q, ["hand in mm, eye in m"])
            self.refused(P, np.stack([inv(q) for q in Q]), ["conventions: ", "fit_rotation"])

    def test_good_data_pass_and_force(self):
        P, Q = solve_verdict_poses("general", 1e-3)
        for method in ("park-martin", "andreff", "daniilidis", "ml"):
            r = axxb.solve_poses(P, Q, method=method, return_result=True)
            self.assertTrue(r["verdict"]["ok"], (method, r["verdict"]))
            self.assertEqual(r["covariance"].shape, (6, 6))
            self.assertIn("estimated_sigma_rotation", r["diagnostics"])
        P, Q = solve_verdict_poses("single_axis", 1e-3)
        r = axxb.solve_poses(P, Q, force=True, return_result=True)
        self.assertFalse(r["verdict"]["ok"])
        names = [c["name"] for c in r["verdict"]["checks"] if not c["ok"]]
        self.assertIn("rotation_axes", names)
        A, B = exact_motions(20, 1)
        r = axxb.solve(A, B, return_result=True)
        self.assertTrue(r["verdict"]["ok"], r["verdict"])


if __name__ == "__main__":
    unittest.main(argv=sys.argv, verbosity=2)
