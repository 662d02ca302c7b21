"""Hand control: named postures approached by first-order dynamics, and grasp detection.

Postures follow paper 000 eq. 10, θ̇ = −α_hand (θ − θ_target), applied to the finger
actuator targets, or, for a robot with a rated `hand_speed` (the 2F-85), move at that
speed; the finger servos' force limits then let the fingers stop on the object and
press with bounded force, as a real hand's current limit does.
"""

from __future__ import annotations

import mujoco
import numpy as np

from grasplab.world.robots import RobotHandle

GRASP_FORCE_THRESHOLD = 0.5  # N on a pad before it counts as touching


class HandController:
    def __init__(self, model: mujoco.MjModel, robot: RobotHandle, alpha: float = 6.0) -> None:
        self.model = model
        self.robot = robot
        self.alpha = alpha  # 1/s, eq. 10 rate
        self.target = np.array(robot.robot.hand_postures.open, dtype=float)
        self.posture_name = "open"

    def set_posture(self, name: str) -> None:
        self.target = np.array(self.robot.robot.hand_postures.get(name), dtype=float)
        self.posture_name = name

    def set_target(self, values: np.ndarray) -> None:
        self.target = np.asarray(values, dtype=float)
        self.posture_name = "custom"

    def update(self, data: mujoco.MjData, dt: float) -> None:
        ids = self.robot.hand_actuator_ids
        ctrl = data.ctrl[ids]
        speed = self.robot.robot.hand_speed
        if speed is None:
            data.ctrl[ids] = ctrl - min(1.0, self.alpha * dt) * (ctrl - self.target)
        else:  # a gripper that moves at its rated speed (2F-85: 150 mm/s)
            step = speed * dt  # np.clip's values without its overhead: this runs every physics step
            data.ctrl[ids] = ctrl + np.minimum(np.maximum(self.target - ctrl, -step), step)

    def at_target(self, data: mujoco.MjData, tol: float = 0.02) -> bool:
        return bool(np.max(np.abs(data.ctrl[self.robot.hand_actuator_ids] - self.target)) < tol)

    def touching_fingers(self, data: mujoco.MjData) -> int:
        """How many fingers have at least one pad pressing with more than the threshold."""
        forces = self.robot.touch(data)
        return int(sum(bool(np.any(forces[idx] > GRASP_FORCE_THRESHOLD))
                       for idx in self.robot.finger_sensor_groups.values() if idx.size))

    def grasp_detected(self, data: mujoco.MjData) -> bool:
        """The hand holds something: pads on two or more fingers press on it.

        For "stall" grippers (2F-85-like) this also requires the fingers to have stopped
        short of fully closed, the gripper's own object-detection rule.
        """
        if self.touching_fingers(data) < 2:
            return False
        if self.robot.robot.grasp_detector == "stall":
            opening = float(np.sum(self.robot.hand_qpos(data)))
            return opening > 0.002
        return True
