"""One simulated grasp at a 7-D pose: GraspIt!'s role in paper 002 (§5.1.1, §5.1.2).

GraspIt! places the hand at the network's pose, approaches, closes the fingers and
measures the grasp. Here, on a floating hand in MuJoCo:

1. **place** – objects at the scene layout, the hand open at the pose backed off
   `approach_distance` along −z of the TCP (out of the palm);
2. **approach** – kinematically along +z toward the pose in `approach_step`
   increments, stopping before the first step at which a hand geom penetrates
   anything (object, other object, table): GraspIt!'s approach-to-contact. Where it
   stops is the hand's position after interacting with the environment, S (§5.2.3);
3. **close** – real physics for `close_time`: the tendon actuators curl each finger's
   joints in unison (the Meka hand's rubber tendons, §5.1.1) while the carrier holds
   the hand; the object may move;
4. **measure** – grasplab.quality on the hand–target contacts (epsilon, GraspIt!'s
   −1 when not in force closure), S (the TCP after closing), the distances Dist_t,
   Dist_o of Algorithm 1, and the palm angles θ1, θ2 of eq. 15. The angles are taken
   at the end of the approach, before closing, with V2 from the palm centre (Fig. 7's
   caption): the open thumb lies in the palm plane, so θ1 + θ2 = 90° exactly when the
   palm faces the object (or leans toward the thumb), which is what f4 rewards (after
   closing, the curled thumb would shift θ1 by an amount set by the object's size);
5. optionally **lift** – the carrier rises `lift_height` and the target must follow.

A closing is skipped (an exact shortcut: nothing can change) when the target lies
beyond the open hand's reach from the TCP.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import mujoco
import numpy as np

from grasplab.brains.neuroevolution.hand_pose import CarrierKinematics, HandPose
from grasplab.brains.neuroevolution.training_scene import (
    TARGET,
    SceneConfig,
    SceneLayout,
)
from grasplab.errors import NeatConfigError, SimulationDivergedError
from grasplab.geometry import yaw_quat
from grasplab.quality import GraspQuality, evaluate_mujoco_grasp
from grasplab.quality.contacts import object_max_radius
from grasplab.world.sim import World

PENETRATION = 0.002  # m of hand–anything overlap that stops the approach
PARK_LIFT = 0.5  # m the carrier rises to take the hand out of the Kinect's view


@dataclass(frozen=True)
class EvaluationConfig:
    approach_distance: float = 0.10  # m behind the pose where the approach starts
    approach_step: float = 0.005  # m per kinematic approach increment
    close_time: float = 0.20  # s of physics closing (the Meka tendons close in ~0.15 s)
    timestep: float = 0.002  # s, physics step during closing (the shared world's)
    hand_reach: float = 0.16  # m from the TCP within which the closing fingers can touch
    lift_height: float = 0.0  # m; > 0 runs the physics lift test
    lift_time: float = 0.4  # s for the lift
    n_edges: int = 8  # friction-cone edges (GraspIt!'s default)

    def __post_init__(self) -> None:
        for name in ("approach_distance", "approach_step", "close_time", "timestep", "hand_reach"):
            if not getattr(self, name) > 0 or not math.isfinite(getattr(self, name)):
                raise NeatConfigError(f"evaluation {name} must be > 0, got {getattr(self, name)}")
        if self.lift_height < 0 or self.lift_time <= 0:
            raise NeatConfigError("evaluation lift_height must be >= 0 and lift_time > 0")


@dataclass(frozen=True)
class GraspOutcome:
    """Everything Algorithm 1 needs from one grasp (positions in the world frame, m)."""

    quality: GraspQuality
    predicted: np.ndarray  # P: the network's hand position
    final: np.ndarray  # S: the TCP after approach and closing
    target: np.ndarray  # O: the selected object's centre of mass at the layout
    others: np.ndarray  # (k, 3) A_j: the other objects' centres of mass at the layout
    theta1_deg: float  # eq. 15: angle(palm centre → thumb tip, palm centre → target centre), open hand
    theta2_deg: float  # eq. 15: angle(palm centre → target centre, palm normal), open hand
    blocked: bool  # the approach stopped short of P
    closed: bool  # physics closing ran (False: target out of reach, or blocked at the start)
    lifted: bool | None  # lift test result; None when not run
    failure: str = ""  # why the grasp could not be simulated (diverged physics); "" if it was

    @property
    def epsilon(self) -> float:
        return self.quality.epsilon

    @property
    def theta_deg(self) -> float:
        return self.theta1_deg + self.theta2_deg

    @property
    def dist_target(self) -> float:
        return float(np.linalg.norm(self.target - self.final))

    @property
    def dist_other(self) -> float:
        if len(self.others) == 0:
            return math.inf
        return float(np.min(np.linalg.norm(self.others - self.final, axis=1)))


NO_GRASP = GraspQuality(epsilon=-1.0, volume=0.0, force_closure=False, n_contacts=0, status="no_contact")


def failed_outcome(pose: HandPose, reason: str) -> GraspOutcome:
    """The record of a grasp that could not be simulated; fitness scores it 0."""
    nan3 = np.full(3, np.nan)
    return GraspOutcome(quality=NO_GRASP, predicted=pose.position.copy(), final=nan3, target=nan3,
                        others=np.zeros((0, 3)), theta1_deg=math.nan, theta2_deg=math.nan,
                        blocked=False, closed=False, lifted=None, failure=reason)


def _angle_deg(a: np.ndarray, b: np.ndarray) -> float:
    na, nb = np.linalg.norm(a), np.linalg.norm(b)
    if na < 1e-12 or nb < 1e-12:
        return 90.0  # an undefined direction: as far from any window edge as possible
    return math.degrees(math.acos(float(np.clip(np.dot(a, b) / (na * nb), -1.0, 1.0))))


class GraspEvaluator:
    """Evaluates grasps in one loaded world, reused across evaluations."""

    def __init__(self, scene: SceneConfig, config: EvaluationConfig | None = None) -> None:
        self.scene = scene
        self.config = config or EvaluationConfig()
        self.world = World(scene.spec())
        self.world.model.opt.timestep = self.config.timestep
        m, robot = self.world.model, self.world.robot
        self.kinematics = CarrierKinematics(m, robot)
        self.hand_geoms = robot.geom_ids
        self._hand_geom_set = {int(g) for g in robot.geom_ids}
        self.object_ids = [self.world.object(n).body_id for n in scene.names]
        self.target_id = self.world.object(TARGET).body_id
        self.target_radius = object_max_radius(m, self.world.data, self.target_id)
        self.palm_site = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_SITE, "robot/palm_site")
        fingers = robot.finger_geom_ids
        self.thumb_tip_geom = int((fingers["thumb"] if "thumb" in fingers else next(iter(fingers.values())))[-1])
        self.palm_frame_site = self.palm_site if self.palm_site >= 0 else robot.tool_site_id
        self._closed = np.array(robot.robot.hand_postures.closed)

    # -- scene ------------------------------------------------------------
    def arrange(self, layout: SceneLayout) -> None:
        """Reset the world with the objects at `layout` (hand at home, open)."""
        w = self.world
        w.reset()
        for name, xy, yaw in zip(self.scene.names, layout.xy, layout.yaw):
            w.set_object_pose(name, np.array([xy[0], xy[1], w.rest_height(name)]),
                              yaw_quat(math.degrees(float(yaw))))
        mujoco.mj_forward(w.model, w.data)

    def park_hand(self) -> None:
        """Raise the hand out of the Kinect's view (where the brain parks it too)."""
        q = np.zeros(6)
        q[2] = PARK_LIFT
        self._set_carrier(q)
        mujoco.mj_forward(self.world.model, self.world.data)

    def _object_centres(self) -> np.ndarray:
        return self.world.data.xipos[self.object_ids].copy()

    # -- approach ---------------------------------------------------------
    def _set_carrier(self, q: np.ndarray) -> None:
        d, robot = self.world.data, self.world.robot
        d.qpos[robot.arm_qpos_adr] = q
        d.qvel[robot.arm_dof_adr] = 0.0
        d.ctrl[robot.arm_actuator_ids] = q

    def _penetrating(self) -> bool:
        m, d = self.world.model, self.world.data
        mujoco.mj_kinematics(m, d)
        mujoco.mj_collision(m, d)
        for i in range(d.ncon):
            c = d.contact[i]
            if c.dist < -PENETRATION and (c.geom1 in self._hand_geom_set or c.geom2 in self._hand_geom_set):
                return True
        return False

    def _approach(self, pose: HandPose) -> tuple[np.ndarray, bool, bool]:
        """Carrier joints where the approach ends, whether it stopped short, whether it
        was blocked at its very first step."""
        cfg = self.config
        z = pose.rotation[:, 2]
        n = max(1, math.ceil(cfg.approach_distance / cfg.approach_step))
        q_last = None
        for k in range(n + 1):
            back = cfg.approach_distance * (1.0 - k / n)
            q = self.kinematics.joints(HandPose(pose.position - back * z, pose.axis, pose.angle),
                                       clamp_orientation=True)
            self._set_carrier(q)
            if self._penetrating():
                if q_last is None:
                    return q, True, True
                self._set_carrier(q_last)
                return q_last, True, False
            q_last = q
        assert q_last is not None
        return q_last, False, False

    # -- evaluation -------------------------------------------------------
    def evaluate(self, layout: SceneLayout, pose: HandPose) -> GraspOutcome:
        """Place, approach, close, measure (and lift if configured) at `pose`."""
        cfg, w = self.config, self.world
        m, d = w.model, w.data
        self.arrange(layout)
        centres = self._object_centres()
        self.kinematics.joints(pose, clamp_orientation=True)  # outside the workspace → error now
        q, blocked, blocked_at_start = self._approach(pose)
        mujoco.mj_forward(m, d)
        theta1, theta2 = self._palm_angles(centres[0])
        tcp = d.site_xpos[w.robot.tool_site_id]
        in_reach = np.linalg.norm(centres[0] - tcp) <= cfg.hand_reach + self.target_radius
        closed = bool(in_reach and not blocked_at_start)
        lifted = None
        if closed:
            d.ctrl[w.robot.hand_actuator_ids] = self._closed
            self._step(round(cfg.close_time / cfg.timestep))
            quality = evaluate_mujoco_grasp(m, d, self.target_id, self.hand_geoms,
                                            max_radius=self.target_radius, n_edges=cfg.n_edges)
        else:
            quality = NO_GRASP
        final = d.site_xpos[w.robot.tool_site_id].copy()
        if cfg.lift_height > 0:
            lifted = bool(closed and self._lift(q))
        return GraspOutcome(quality=quality, predicted=pose.position.copy(), final=final,
                            target=centres[0], others=centres[1:], theta1_deg=theta1,
                            theta2_deg=theta2, blocked=blocked, closed=bool(closed), lifted=lifted)

    def _palm_angles(self, target_centre: np.ndarray) -> tuple[float, float]:
        """Eq. 15 on the open hand: θ1 = ∠(palm → thumb tip, palm → target),
        θ2 = ∠(palm → target, palm normal)."""
        d = self.world.data
        palm = d.site_xpos[self.palm_frame_site]
        normal = d.site_xmat[self.world.robot.tool_site_id].reshape(3, 3)[:, 2]
        v2 = target_centre - palm
        return _angle_deg(d.geom_xpos[self.thumb_tip_geom] - palm, v2), _angle_deg(v2, normal)

    def _step(self, n: int) -> None:
        m, d = self.world.model, self.world.data
        mujoco.mj_step(m, d, nstep=n)
        if d.warning[mujoco.mjtWarning.mjWARN_BADQACC].number > 0 or not np.all(np.isfinite(d.qpos)):
            raise SimulationDivergedError("physics diverged during a grasp evaluation")

    def _lift(self, q: np.ndarray) -> bool:
        """Raise the carrier `lift_height`; success when the target rose with the hand."""
        cfg, w = self.config, self.world
        d, robot = w.data, w.robot
        z0 = float(d.xipos[self.target_id][2])
        n = round(cfg.lift_time / cfg.timestep)
        chunk = max(1, n // 20)
        for k in range(1, n // chunk + 1):
            target = q.copy()
            target[2] += cfg.lift_height * min(1.0, k * chunk / (0.75 * n))
            d.ctrl[robot.arm_actuator_ids] = target
            self._step(chunk)
        return float(d.xipos[self.target_id][2]) - z0 >= 0.5 * cfg.lift_height
