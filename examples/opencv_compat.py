"""axxb's cv2-compatible functions on data/usda_ds1, given exactly what OpenCV's own test gives
cv2.calibrateHandEye and cv2.calibrateRobotWorldHandEye (docs/coming_from_opencv.md).

Run from the source tree: PYTHONPATH=build/python /usr/bin/python3 examples/opencv_compat.py
(ctest runs it as example.opencv_compat when the Python module is built).
"""

import os

import numpy as np

import axxb

DATA = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "data", "usda_ds1", "raw")


def inv(H):
    Hi = np.eye(4)
    Hi[:3, :3] = H[:3, :3].T
    Hi[:3, 3] = -H[:3, :3].T @ H[:3, 3]
    return Hi


# robot_cali.txt: "88", then 88 4x4 matrices T_gripper_base (base2gripper), millimetres.
nums = np.loadtxt(os.path.join(DATA, "robot_cali.txt"), skiprows=1).reshape(-1, 4, 4)
base2gripper = nums
gripper2base = np.array([inv(H) for H in base2gripper])
# cali.txt: per image, name, K (9), R (9), t (3), distortion (8); [R|t] = T_cam_target.
rows = [line.split()[1:] for line in open(os.path.join(DATA, "cali.txt")).read().splitlines()[1:]]
R_target2cam = np.array([np.array(r[9:18], float).reshape(3, 3) for r in rows])
t_target2cam = np.array([np.array(r[18:21], float).reshape(3, 1) for r in rows])

# cv2.calibrateHandEye(R_gripper2base, t_gripper2base, R_target2cam, t_target2cam, method)
R, t = axxb.calibrate_hand_eye(gripper2base[:, :3, :3], gripper2base[:, :3, 3:],
                               R_target2cam, t_target2cam)
print("R_cam2gripper =\n", np.round(R, 6), "\nt_cam2gripper [mm] =", np.round(t.ravel(), 2))

res = axxb.calibrate_hand_eye(gripper2base[:, :3, :3], gripper2base[:, :3, 3:],
                              R_target2cam, t_target2cam, method="park", return_result=True)
print("park-martin: t_cam2gripper [mm] =", np.round(res["t"].ravel(), 2),
      " median pair residual %.2f mm" % np.median(res["residuals"]["translation"]))

# cv2.calibrateRobotWorldHandEye(R_world2cam, t_world2cam, R_base2gripper, t_base2gripper)
R_b2w, t_b2w, R_g2c, t_g2c = axxb.calibrate_robot_world_hand_eye(
    R_target2cam, t_target2cam, base2gripper[:, :3, :3], base2gripper[:, :3, 3:])
print("t_base2world [mm] =", np.round(t_b2w.ravel(), 1),
      " t_gripper2cam [mm] =", np.round(t_g2c.ravel(), 2))

# The classic mistake, cam2target passed as target2cam, is refused with the argument to invert.
cam2target = np.array([inv(np.vstack([np.hstack([R_, t_]), [0, 0, 0, 1]]))
                       for R_, t_ in zip(R_target2cam, t_target2cam)])
try:
    axxb.calibrate_hand_eye(gripper2base[:, :3, :3], gripper2base[:, :3, 3:],
                            cam2target[:, :3, :3], cam2target[:, :3, 3:])
except axxb.DataError as e:
    print("refused:", str(e)[:90], "...")
