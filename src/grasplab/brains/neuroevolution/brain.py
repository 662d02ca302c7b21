"""The neuroevolution brain: an evolved network drives the floating hand in a shared trial (§6.5).

One look, one pose, then execution: the hand rises out of the Kinect's view, the
camera takes the depth image, the click lands on a random pixel of the target (the
user's click of §6.1, drawn from the trial seed), the bounding box is placed as in
training, and the network outputs the 7-D pose. The hand then turns to that
orientation high above the pose, descends to the pre-grasp `approach_distance`
behind it, approaches along its palm normal, closes its tendons, and lifts — the
shared Monitor judges success exactly as for every other brain.

The closing is the one the network was evolved with (grasp_evaluation): the tendon
actuators get the closed posture as a step command, so all fingers close together in
~0.15 s (their servos' force limits bound the squeeze). A slow, staggered closing
lets the first finger to arrive push a sphere away before the others oppose it.
The hand holds the target, and lifts, when pads of two fingers press on it or when
the palm and one finger do (a ball held against the palm, a grasp the evolved
quality scores as force closure).

What the hand feels decides what comes next (§6.6's Touch and Verify, run by the brain
itself): a grasp that fails before the object is lifted -- the fingers close on nothing,
or the object slips out of them as the hand rises -- is tried again from a fresh look
(the hand opens, rises out of view, the supervisor clicks again), up to MAX_ATTEMPTS
looks. The final approach is guarded, as training's is (grasp_evaluation stops it at
first contact): a finger or the palm pressing harder than GUARD_FORCE stops the hand
where it is and it closes there. The descent to the pre-grasp is not: the carrier's
servo (kv = 300 N s/m) meets an obstacle at descent speed with ~kv·v at once, past any
threshold a 50 Hz brain could react to, so a guard there only abandons grasps that
push a neighbour aside and still succeed.
"""

from __future__ import annotations

from enum import Enum

import mujoco
import numpy as np

from grasplab.brains.neuroevolution.grasp_evaluation import PARK_LIFT
from grasplab.brains.neuroevolution.hand_pose import CarrierKinematics, HandPose
from grasplab.brains.neuroevolution.inputs import network_inputs
from grasplab.brains.neuroevolution.network import GraspNetwork
from grasplab.brains.neuroevolution.simulator import supervise
from grasplab.errors import PerceptionError, PoseOutOfWorkspaceError
from grasplab.tasks.result import FailureKind
from grasplab.tasks.trial import BrainStatus, TrialContext
from grasplab.world.cameras import RGBDCamera

CLOSE_TIMEOUT = 2.0  # s for the fingers to close on the object
PALM_TOUCH = "palm_touch"  # the palm pad's touch sensor (robot-prefixed in the model)
PALM_FORCE_THRESHOLD = 0.5  # N, as the hand controller's pad threshold
SQUEEZE = 0.3  # s of closing after the grasp is detected, before lifting
LIFT = 0.20  # m
MAX_ATTEMPTS = 3  # looks per trial: a first grasp and two retries fit the 25 s protocol
# N on any pad or the palm during the final approach: contact with the target. Free
# motion reads < 3 N; chosen well below the 150 N safety stop.
GUARD_FORCE = 30.0
LOST_AFTER = 0.2  # s without the holding condition during the lift: the object is gone


class Phase(str, Enum):
    PARK = "park"
    TURN = "turn"
    DESCEND = "descend"
    APPROACH = "approach"
    CLOSE = "close"
    LIFT = "lift"
    HOLD = "hold"


class NeatBrain:
    name = "neat"

    def __init__(self, network: GraspNetwork, *, seed: int = 0, period: float = 0.02,
                 approach_distance: float = 0.10, transit_height: float = 0.25) -> None:
        self.network, self.seed, self.period = network, seed, period
        self.approach_distance = approach_distance  # m, as in training (EvaluationConfig)
        self.transit_height = transit_height  # m above the pre-grasp while turning

    def reset(self, ctx: TrialContext) -> None:
        self.kinematics = CarrierKinematics(ctx.world.model, ctx.world.robot)
        m = ctx.world.model
        palm = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_SENSOR, ctx.world.robot.prefix + PALM_TOUCH)
        self.palm_adr = int(m.sensor_adr[palm]) if palm >= 0 else None  # a hand without a palm sensor
        self.phase: Phase | None = None
        self.phase_time = 0.0
        self.detected_at: float | None = None
        self.pose: HandPose | None = None
        self.q_grasp = np.zeros(6)
        self.attempt = 1
        self.lost_since: float | None = None
        self.park_q: np.ndarray | None = None
        self.rising = False  # a retry's rise before it moves back above the start

    def _enter(self, ctx: TrialContext, phase: Phase, **detail: object) -> None:
        self.phase, self.phase_time = phase, ctx.time
        ctx.event(phase.value, **detail)

    def _joints(self, pose: HandPose, back: float, up: float = 0.0) -> np.ndarray:
        p = pose.position - back * pose.rotation[:, 2] + np.array([0.0, 0.0, up])
        return self.kinematics.joints(HandPose(p, pose.axis, pose.angle), clamp_orientation=True)

    def _close(self, ctx: TrialContext) -> None:
        """Step command to the closed posture, as in training (grasp_evaluation.evaluate)."""
        ctx.hand.set_posture("closed")
        ctx.world.data.ctrl[ctx.world.robot.hand_actuator_ids] = ctx.hand.target

    def _holding(self, ctx: TrialContext) -> bool:
        d = ctx.world.data
        if ctx.hand.grasp_detected(d):
            return True
        palm = self.palm_adr is not None and d.sensordata[self.palm_adr] > PALM_FORCE_THRESHOLD
        return bool(palm and ctx.hand.touching_fingers(d) >= 1)

    def _pressed(self, ctx: TrialContext) -> float:
        """The largest force a finger pad or the palm feels now (N)."""
        d = ctx.world.data
        forces = ctx.world.robot.touch(d)
        palm = float(d.sensordata[self.palm_adr]) if self.palm_adr is not None else 0.0
        return max(float(np.max(forces, initial=0.0)), palm)

    def _park(self, ctx: TrialContext) -> None:
        """Rise out of the camera's view (the first look, and every retry's)."""
        d = ctx.world.data
        if self.park_q is None:  # above the start, where the hand hides nothing from the camera
            self.park_q = ctx.world.robot.arm_qpos(d)
            self.park_q[2] = PARK_LIFT
        else:  # rise first, so the open fingers do not sweep the table on the way back
            up = ctx.world.robot.arm_qpos(d)
            up[2] = max(up[2], PARK_LIFT)
            ctx.arm.move_to(d, up, duration=0.8)
            self.rising = True
        if not self.rising:
            ctx.arm.move_to(d, self.park_q)
        self._enter(ctx, Phase.PARK)

    def _retry(self, ctx: TrialContext, failure: FailureKind, why: str) -> BrainStatus:
        """Open, rise and look again; after the last look the failure stands."""
        if self.attempt >= MAX_ATTEMPTS:
            return ctx.fail(failure, f"{why} (look {self.attempt} of {MAX_ATTEMPTS})")
        ctx.event("retry", attempt=self.attempt + 1, why=why)
        self.attempt += 1
        ctx.metrics["attempts"] = self.attempt
        self.detected_at = self.lost_since = None
        ctx.hand.set_posture("open")
        ctx.world.data.ctrl[ctx.world.robot.hand_actuator_ids] = ctx.hand.target
        self._park(ctx)
        return BrainStatus.RUNNING

    def _sense(self, ctx: TrialContext) -> HandPose:
        w = ctx.world
        camera = RGBDCamera(w.model, w.data, "kinect", shadows=False)
        # Each look has its own click: a person clicking again does not hit the same pixel.
        click_seed = self.seed if self.attempt == 1 else int(
            np.random.SeedSequence([self.seed, self.attempt]).generate_state(1)[0])
        try:
            obs = supervise(w, camera, ctx.target, click_seed, self.network.input_config)
        finally:
            camera.close()
        pose = self.network.pose(network_inputs(obs, self.network.input_config), obs.origin_xy)
        ctx.metrics["neat_pose"] = [round(float(v), 5) for v in pose.as_vector()]
        return pose

    def update(self, ctx: TrialContext) -> BrainStatus:
        d = ctx.world.data
        try:
            if self.phase is None:
                self._park(ctx)
            elif self.phase is Phase.PARK and self.rising and ctx.arm.settled(d, tol=0.05):
                self.rising = False
                ctx.arm.move_to(d, self.park_q)
            elif self.phase is Phase.PARK and ctx.arm.settled(d):
                self.pose = self._sense(ctx)
                self.q_grasp = self._joints(self.pose, 0.0)
                ctx.arm.move_to(d, self._joints(self.pose, self.approach_distance, self.transit_height))
                self._enter(ctx, Phase.TURN)
            elif self.phase is Phase.TURN and ctx.arm.settled(d):
                assert self.pose is not None
                ctx.arm.move_to(d, self._joints(self.pose, self.approach_distance))
                self._enter(ctx, Phase.DESCEND)
            elif self.phase is Phase.DESCEND and ctx.arm.settled(d):
                ctx.arm.move_to(d, self.q_grasp, duration=1.0)
                self._enter(ctx, Phase.APPROACH)
            elif self.phase is Phase.APPROACH and self._pressed(ctx) > GUARD_FORCE:
                ctx.arm.move_to(d, ctx.world.robot.arm_qpos(d), duration=0.3)
                self._close(ctx)  # blocked: close where it stopped
                self._enter(ctx, Phase.CLOSE)
            elif self.phase is Phase.APPROACH and ctx.arm.trajectory is not None \
                    and ctx.arm.trajectory.done(d.time):
                self._close(ctx)  # a blocked approach closes where it stopped
                self._enter(ctx, Phase.CLOSE)
            elif self.phase is Phase.CLOSE:
                if self._holding(ctx):
                    self.detected_at = self.detected_at or ctx.time
                    if ctx.time - self.detected_at >= SQUEEZE:
                        lift = self.q_grasp.copy()
                        lift[2] += LIFT
                        ctx.arm.move_to(d, lift, duration=1.5)
                        self._enter(ctx, Phase.LIFT)
                elif ctx.time - self.phase_time > CLOSE_TIMEOUT:
                    return self._retry(ctx, FailureKind.CLOSED_ON_NOTHING,
                                       f"{ctx.hand.touching_fingers(d)} finger(s) touching after closing")
            elif self.phase in (Phase.LIFT, Phase.HOLD) and not self._holding(ctx):
                self.lost_since = self.lost_since if self.lost_since is not None else ctx.time
                if ctx.time - self.lost_since >= LOST_AFTER and self.attempt < MAX_ATTEMPTS:
                    return self._retry(ctx, FailureKind.DROPPED, "the object slipped out while lifting")
            elif self.phase is Phase.LIFT and ctx.arm.settled(d, tol=0.05):
                self._enter(ctx, Phase.HOLD)
            else:
                self.lost_since = None
        except PoseOutOfWorkspaceError as error:
            return ctx.fail(FailureKind.BRAIN_ERROR, f"network pose unusable: {error}")
        except PerceptionError as error:
            return ctx.fail(FailureKind.PERCEPTION, str(error))
        return BrainStatus.RUNNING
