// axxb/io/setup.h: the two mounting setups of a hand-eye calibration, as one transformation of
// the solver's inputs and outputs (docs/setups.md has the frame pictures and the derivation).
//
// The solver always solves Q = W P X (A X = X B with A = P_i^-1 P_j, B = Q_i^-1 Q_j). In both
// setups the user passes the same two logs:
//   hand log  T_base_gripper  (the robot's forward kinematics, "gripper2base" in OpenCV)
//   eye log   T_target_camera (the camera's pose in the frame of the target / marker it sees;
//             the inverse of what solvePnP returns, T_camera_target)
//
//   eye-in-hand (camera on the gripper, target fixed in the world):
//     T_target_camera = T_target_base T_base_gripper T_gripper_camera
//     so P = T_base_gripper, Q = T_target_camera, X = T_gripper_camera, W = T_target_base.
//   eye-to-hand (camera fixed in the world, marker on the gripper):
//     T_marker_camera = T_marker_gripper T_gripper_base T_base_camera
//     so P = T_base_gripper^-1, Q = T_marker_camera, X = T_base_camera, W = T_marker_gripper;
//     the motions become A = P_i^-1 P_j = T_base_gripper_i T_base_gripper_j^-1 (motions seen in
//     the base frame instead of the gripper frame).
// Only the hand log changes (it is inverted), and the answer is relabelled: X is the transform
// the user publishes in both setups (gripper -> camera, or base -> camera), and the constant on
// the other side is the target's pose (T_target_base, or T_gripper_marker = W^-1).
#pragma once

#include <string>
#include <vector>

#include "axxb/lie/core.h"
#include "axxb/lie/se3.h"

namespace axxb::io {

/// Where the camera is mounted.
enum class Setup {
  kEyeInHand,  ///< camera on the gripper, target fixed in the world
  kEyeToHand,  ///< camera fixed in the world, marker on the gripper
};

/// "eye-in-hand" or "eye-to-hand".
inline const char* to_string(Setup s) {
  return s == Setup::kEyeInHand ? "eye-in-hand" : "eye-to-hand";
}

/// Parses "eye-in-hand" or "eye-to-hand". Throws InvalidArgument naming the accepted values.
inline Setup parse_setup(const std::string& name) {
  if (name == "eye-in-hand") return Setup::kEyeInHand;
  if (name == "eye-to-hand") return Setup::kEyeToHand;
  throw InvalidArgument("setup must be 'eye-in-hand' or 'eye-to-hand', got '" + name + "'");
}

/// The hand log as the solver needs it, from T_base_gripper poses: unchanged for eye-in-hand,
/// every pose inverted (T_gripper_base) for eye-to-hand. The eye log never changes.
inline void hand_log_for_solver(Setup s, std::vector<lie::Se3d>* base_gripper) {
  if (s == Setup::kEyeInHand) return;
  for (lie::Se3d& H : *base_gripper) H = H.inverse();
}

/// The transforms a user of `setup` publishes, from the solver's X and W (Q = W P X).
struct SetupTransforms {
  /// eye-in-hand: T_gripper_camera (= X); eye-to-hand: T_base_camera (= X).
  lie::Se3d camera;
  /// eye-in-hand: T_target_base (= W); eye-to-hand: T_gripper_marker (= W^-1).
  lie::Se3d target;
  /// Frame names of the two transforms, parent first: {"gripper", "camera"} and
  /// {"target", "base"}, or {"base", "camera"} and {"gripper", "marker"}.
  const char* camera_parent;
  const char* camera_child;
  const char* target_parent;
  const char* target_child;
};

/// Relabels the solver's answer for `setup` (see the file comment).
inline SetupTransforms setup_transforms(Setup s, const lie::Se3d& X, const lie::Se3d& W) {
  if (s == Setup::kEyeInHand) return {X, W, "gripper", "camera", "target", "base"};
  return {X, W.inverse(), "base", "camera", "gripper", "marker"};
}

}  // namespace axxb::io
