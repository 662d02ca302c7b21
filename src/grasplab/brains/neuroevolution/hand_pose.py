"""The 7-D hand pose of paper 002 and where the floating hand's carrier joints put it.

§5.2.2: a network outputs a hand position (X, Y, Z) and an orientation in axis-angle
form (axis x, y, z and angle r). §5.1.1: GraspIt! stores rotations as quaternions and
the implementation converts them to axis-angle; `HandPose.from_quaternion` /
`quaternion` are that conversion. The pose is the pose of the hand's tool site
("tcp": z out of the palm) in the world frame.

`CarrierKinematics` solves the floating hand's six virtual joints (slides x, y, z,
hinges yaw, pitch, roll; grasplab.world.robots.floating) for a TCP pose in closed
form, so a pose is set kinematically with no IK iterations.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import mujoco
import numpy as np

from grasplab.errors import PoseOutOfWorkspaceError
from grasplab.geometry import axis_angle_to_quat, quat_to_axis_angle, quat_to_mat
from grasplab.world.robots import RobotHandle

# A clamped pitch stays this far inside the hinge's stop: the trial Monitor's safety
# stop fires 0.5° from a joint limit, so a pose clamped onto the stop itself was
# trained on but failed every test as "joint pitch at its limit".
PITCH_CLAMP_MARGIN = math.radians(1.0)


@dataclass(frozen=True)
class HandPose:
    """world_p_tcp (m) and the TCP orientation as a unit axis and an angle (rad)."""

    position: np.ndarray
    axis: np.ndarray
    angle: float

    def __post_init__(self) -> None:
        values = np.concatenate([self.position, self.axis, [self.angle]])
        if values.shape != (7,) or not np.all(np.isfinite(values)):
            raise PoseOutOfWorkspaceError(f"hand pose must be 7 finite numbers, got {values.tolist()}")
        if np.linalg.norm(self.axis) < 1e-9:
            raise PoseOutOfWorkspaceError("hand pose axis has zero length")

    @classmethod
    def from_quaternion(cls, position: np.ndarray, quat: np.ndarray) -> HandPose:
        """§5.1.1: GraspIt!'s quaternion (w, x, y, z) → axis-angle."""
        axis, angle = quat_to_axis_angle(np.asarray(quat, dtype=float))
        return cls(np.asarray(position, dtype=float), axis, float(angle))

    @property
    def quaternion(self) -> np.ndarray:
        return axis_angle_to_quat(self.axis, self.angle)

    @property
    def rotation(self) -> np.ndarray:
        return quat_to_mat(self.quaternion)

    def as_vector(self) -> np.ndarray:
        """The 7 numbers (X, Y, Z, x, y, z, r) of Fig. 6."""
        return np.concatenate([self.position, self.axis / np.linalg.norm(self.axis), [self.angle]])


def _euler_zyx(R: np.ndarray) -> tuple[float, float, float]:
    """yaw, pitch, roll with R = Rz(yaw) Ry(pitch) Rx(roll), pitch in [-π/2, π/2]."""
    pitch = math.asin(float(np.clip(-R[2, 0], -1.0, 1.0)))
    if abs(math.cos(pitch)) < 1e-9:  # gimbal lock: roll folds into yaw
        return math.atan2(-R[0, 1], R[1, 1]), pitch, 0.0
    return math.atan2(R[1, 0], R[0, 0]), pitch, math.atan2(R[2, 1], R[2, 2])


def _rot_zyx(yaw: float, pitch: float, roll: float) -> np.ndarray:
    cy, sy, cp, sp, cr, sr = (math.cos(yaw), math.sin(yaw), math.cos(pitch), math.sin(pitch),
                              math.cos(roll), math.sin(roll))
    return np.array([[cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr],
                     [sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr],
                     [-sp, cp * sr, cp * cr]])


class CarrierKinematics:
    """Closed-form carrier joints for a floating hand's TCP pose.

    world_T_tcp(q) = Trans(base + q_xyz) · Rz(yaw) Ry(pitch) Rx(roll) · base_T_tcp(0):
    the slides translate the hinge centre, the hinges turn about it.
    """

    def __init__(self, model: mujoco.MjModel, robot: RobotHandle) -> None:
        if not robot.robot.floating:
            raise PoseOutOfWorkspaceError(f"robot {robot.robot.name!r} is not a floating hand")
        data = mujoco.MjData(model)
        data.qpos[robot.arm_qpos_adr] = 0.0
        mujoco.mj_kinematics(model, data)
        self.base = data.xpos[robot.base_body_id].copy()
        p0, R0 = robot.tool_pose(data)
        self.base_p_tcp0 = p0 - self.base
        self.R_tcp0 = R0
        self.limits = robot.arm_limits.copy()

    def joints(self, pose: HandPose, *, clamp_orientation: bool = False) -> np.ndarray:
        """Carrier joint values (x, y, z, yaw, pitch, roll) putting the TCP at `pose`.

        A position outside the slides' range raises PoseOutOfWorkspaceError. The pitch
        hinge stops at ±1.5 rad (86°); an orientation beyond it raises, or with
        `clamp_orientation` is turned to 1° inside the stop (at most 5.1° away; also any
        pitch within that last degree).
        """
        yaw, pitch, roll = _euler_zyx(pose.rotation @ self.R_tcp0.T)
        lo, hi = self.limits[4]
        if not clamp_orientation and not lo <= pitch <= hi:
            raise PoseOutOfWorkspaceError(
                f"hand orientation needs carrier pitch {math.degrees(pitch):.1f}°, "
                f"beyond the hinge's ±{math.degrees(hi):.1f}°")
        if clamp_orientation:
            pitch = float(np.clip(pitch, lo + PITCH_CLAMP_MARGIN, hi - PITCH_CLAMP_MARGIN))
        R_carrier = _rot_zyx(yaw, pitch, roll)
        xyz = pose.position - self.base - R_carrier @ self.base_p_tcp0
        for axis, value, (lo, hi) in zip("xyz", xyz, self.limits[:3]):
            if not lo <= value <= hi:
                raise PoseOutOfWorkspaceError(
                    f"hand position {np.round(pose.position, 3).tolist()} needs carrier slide "
                    f"{axis} = {value:.3f} m, outside [{lo:.2f}, {hi:.2f}]")
        return np.concatenate([xyz, [yaw, pitch, roll]])

    def pose(self, q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """world_p_tcp, world_R_tcp for carrier joints q (the forward map)."""
        R_carrier = _rot_zyx(*q[3:6])
        return self.base + q[:3] + R_carrier @ self.base_p_tcp0, R_carrier @ self.R_tcp0
