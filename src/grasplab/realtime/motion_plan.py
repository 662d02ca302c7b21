"""The five-state motion plan of paper 002 §7.3 on Dreamer under whole-body control.

"The grasping procedures were implemented under the designed motion planner, whose
sequence consists of five states ...: (1) starting from initial to grasp coordinates,
(2) grasp, (3) go to dropoff location, (4) place, and (5) go back to initial state. ...
A grasp was rated as successful if an object was grasped, lifted, and placed to another
location from the initial position."

Here each moving state is a chain of time-constrained ideal trajectories (§7.1's
`CartesianTrajectory`: straight line + slerp, minimum-jerk timing) streamed as goals to
the whole-body controller (eq. 11–14, posture task held at S*), every leg checked
against the joint limits before it starts:

1. **to grasp**, in the completion time T: S* → pre-grasp (`approach_distance` behind the
   grasp along the palm normal) in T − t_a, then along the palm normal to the grasp in
   t_a = max(0.5 s, `approach_share`·T). The approach stops at the first contact of the
   hand with the target — training's approach-to-contact (§5.1.1, grasp_evaluation) done
   by a compliant arm (a hand brushing the table slides on it). After T the goal is held until the hand is
   within `REACH_TOLERANCE` of it or `settle_s` has passed: "once the Mekahand is near
   the target object" (§6.6) the grasp starts.
2. **grasp**: the hand's own controller (§4: one controller for body and arm, another for
   the hand) closes the tendons; two fingers pressing for `squeeze_s` = grasped, none
   within `close_timeout_s` = closed on nothing.
3. **to drop-off**: lift `lift_height`, carry to above the drop-off, lower to
   `place_clearance` above where the object was grasped (legs of `lift_s`, `transit_s`,
   `lift_s`).
4. **place**: open the hand for `open_s`, retreat along −palm normal and up.
5. **back** to S* in `transit_s`.

Success (the thresholds of "grasped, lifted, and placed to another location"): the hand
detected the grasp in (2); the object rose at least `min_lift` above its rest height
while in the hand in (3); after (5) it stands (tilt ≤ `max_tilt_deg`) on the table out of
the hand, within `place_tolerance` of the drop-off and at least `min_displacement` from
where it started. A failure ends the plan at the state where it happened.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, field
from enum import Enum
from typing import Any

import mujoco
import numpy as np

from grasplab.control.hand import HandController
from grasplab.control.wbc import ControlLoop, WbcGains, WbcGoal, WbcModel, WbcStep
from grasplab.control.wbc.controller import BodyState, WholeBodyController
from grasplab.errors import InvalidValueError
from grasplab.geometry import tilt_from_vertical
from grasplab.realtime.network_grasp import DreamerGraspGoal
from grasplab.realtime.tracking import REACH_TOLERANCE
from grasplab.realtime.trajectory import CartesianTrajectory, check_joint_limits
from grasplab.tasks.result import FailureKind, TrialEvent
from grasplab.world.sim import World
from grasplab.world.touch import contact_force_between

COMPLETION_TIME_RANGE = (1.0, 10.0)  # s, §7.3: "ranging from 1 second to 10 seconds"
MIN_LEG_S = 0.5  # s, the shortest trajectory leg (CartesianTrajectory's range)
CHUNK_S = 0.01  # s between state checks (5 control ticks at 500 Hz)
TIP_DEG = 45.0  # tilt that counts as knocked over (the shared Monitor's)
HOLD_AFTER_LEG_S = 0.2  # s the last goal is held so hand and object come to rest before a verdict
# S*: Dreamer's initial state for §7.3 — torso upright, waist turned 0.2 rad to the right,
# hand 0.25 m right of the table centre line and 0.15 m above the table, palm down: out of
# the Kinect's view, so the depth image the network sees holds no arm (it was trained with
# the floating hand parked out of view). Body joints in BODY_JOINTS order.
READY_QPOS = (-0.2, 0.0, 0.0, -0.45, -0.25, 0.0, -1.35, -0.1, 0.2, 0.25)


class PlanState(str, Enum):
    TO_GRASP = "to_grasp"  # (1)
    GRASP = "grasp"  # (2)
    TO_DROPOFF = "to_dropoff"  # (3)
    PLACE = "place"  # (4)
    BACK = "back"  # (5)


@dataclass(frozen=True)
class MotionPlanConfig:
    completion_time: float  # s, T of state (1), §7.3: 1–10 s
    approach_distance: float = 0.10  # m, as in training (EvaluationConfig.approach_distance)
    approach_share: float = 0.25  # of T for the final approach along the palm normal
    settle_s: float = 1.0  # s the goal is held after T for the hand to come within reach
    close_timeout_s: float = 2.0  # s, as the neuroevolution brain's CLOSE_TIMEOUT
    squeeze_s: float = 0.3  # s of closing after the grasp is detected (as the brain's)
    lift_height: float = 0.10  # m, the shared Protocol's lift
    lift_s: float = 0.75  # s per vertical leg of (3)
    transit_s: float = 1.5  # s for the carry of (3) and the return (5)
    place_clearance: float = 0.01  # m above the grasp height where the object is released
    open_s: float = 0.6  # s for the hand to open
    retreat_s: float = 0.6  # s to back away after placing
    retreat_up: float = 0.05  # m
    min_lift: float = 0.05  # m: "lifted"
    place_tolerance: float = 0.05  # m from the drop-off: "placed"
    min_displacement: float = 0.10  # m from the initial position: "to another location"
    max_tilt_deg: float = 20.0  # standing after the place
    gains: WbcGains = field(default_factory=WbcGains)
    control_dt: float = 0.002  # s, 500 Hz

    def __post_init__(self) -> None:
        lo, hi = COMPLETION_TIME_RANGE
        if not (isinstance(self.completion_time, (int, float))
                and lo <= self.completion_time <= hi):
            raise InvalidValueError(f"completion time {self.completion_time!r} s is outside "
                                    f"{lo:g}–{hi:g} s (paper 002 §7.3)")
        for name in ("approach_distance", "lift_height", "lift_s", "transit_s", "open_s",
                     "retreat_s", "close_timeout_s", "min_lift", "place_tolerance"):
            v = getattr(self, name)
            if not (math.isfinite(v) and v > 0):
                raise InvalidValueError(f"motion plan {name} must be > 0, got {v!r}")
        if not 0.0 < self.approach_share < 1.0:
            raise InvalidValueError(f"approach_share must be in (0, 1), got {self.approach_share}")

    @property
    def approach_s(self) -> float:
        return max(MIN_LEG_S, self.approach_share * self.completion_time)


@dataclass
class PlanOutcome:
    """What the five states did: the verdict, where it ended, the figures of the run."""

    success: bool
    failure: FailureKind | None
    detail: str
    reached_state: PlanState  # the last state entered
    events: list[TrialEvent]
    metrics: dict[str, Any]


def ready_posture(world: World, wm: WbcModel) -> None:
    """Put the body at S* (READY_QPOS), at rest."""
    world.data.qpos[wm.qpos_adr] = READY_QPOS
    world.data.qvel[wm.dof_adr] = 0.0
    mujoco.mj_forward(world.model, world.data)


class _Path:
    """A chain of ideal trajectories, one goal pose per time."""

    def __init__(self, legs: list[CartesianTrajectory]) -> None:
        self.legs = legs
        self.duration = sum(leg.duration for leg in legs)

    def pose(self, t: float) -> tuple[np.ndarray, np.ndarray]:
        for leg in self.legs:
            if t <= leg.duration or leg is self.legs[-1]:
                tc = min(max(t, 0.0), leg.duration)
                return leg.position(tc), leg.orientation(tc)
            t -= leg.duration
        raise AssertionError("unreachable")


class FiveStatePlan:
    """Runs the five states in one world (Dreamer, one target object)."""

    def __init__(self, world: World, target: str, config: MotionPlanConfig) -> None:
        self.world, self.target, self.config = world, target, config
        self.wm = WbcModel.dreamer(world.model)
        self.controller = WholeBodyController(self.wm, config.gains, config.control_dt)
        self.loop = ControlLoop(world, self.controller)
        self.hand = HandController(world.model, world.robot)
        obj = world.object(target)
        self._robot_geoms = frozenset(world.robot.geom_ids.tolist())
        self._target_geoms = frozenset(obj.geom_ids.tolist())
        self._q_posture = np.array(READY_QPOS, dtype=float)
        self.events: list[TrialEvent] = []
        self.metrics: dict[str, Any] = {}
        self._ticks = 0
        self._saturated = 0
        self._coupling = 0.0

    # --- sensing -----------------------------------------------------------------------
    def _tcp(self) -> tuple[np.ndarray, np.ndarray]:
        return self.world.robot.tool_pose(self.world.data)

    def _in_hand(self) -> bool:
        w = self.world
        return contact_force_between(w.model, w.data, self._robot_geoms,
                                     self._target_geoms).count > 0

    def _object(self) -> tuple[np.ndarray, float]:
        p, q = self.world.object_pose(self.target)
        return p, float(np.degrees(tilt_from_vertical(q)))

    def _event(self, name: str, **detail: Any) -> None:
        self.events.append(TrialEvent(time=round(self.world.time, 4), name=name, detail=detail))

    # --- driving -----------------------------------------------------------------------
    def _record(self, t: float, state: BodyState, step: WbcStep) -> None:
        self._ticks += 1
        self._saturated += int(step.saturated)
        if self.wm.J_c.shape[0]:
            self._coupling = max(self._coupling, float(np.max(np.abs(self.wm.J_c @ state.q))))

    def _run(self, goal: Callable[[float], tuple[np.ndarray, np.ndarray]], duration: float,
             stop: Callable[[float], bool] | None = None) -> float:
        """Stream goal(t) for `duration` s (hand controller alongside); end early when
        stop(t) holds (checked every CHUNK_S). Returns the time run."""
        t = 0.0
        while t < duration - 1e-9:

            def goal_at(dt: float, base: float = t) -> WbcGoal:
                p, R = goal(base + dt)
                return WbcGoal(p, R, self._q_posture)

            step = min(CHUNK_S, duration - t)
            self.loop.run(step, goal_at, record=self._record)
            self.hand.update(self.world.data, step)
            t += step
            if stop is not None and stop(t):
                break
        return t

    def _follow(self, path: _Path, extra_s: float = 0.0,
                stop: Callable[[float], bool] | None = None) -> float:
        return self._run(path.pose, path.duration + extra_s, stop)

    def _hold_here(self, duration: float, stop: Callable[[float], bool] | None = None) -> float:
        p, R = self._tcp()
        return self._run(lambda t: (p, R), duration, stop)

    def _legs(self, waypoints: list[tuple[np.ndarray, np.ndarray, float]]) -> _Path:
        """Trajectory legs from the hand's pose now through `waypoints` (p, R, duration),
        each checked against the joint limits (TrajectoryLimitError before any motion)."""
        scratch = mujoco.MjData(self.world.model)
        scratch.qpos[:] = self.world.data.qpos
        p0, R0 = self._tcp()
        legs = []
        for p, R, duration in waypoints:
            leg = CartesianTrajectory(p0, R0, np.asarray(p, float), np.asarray(R, float), duration)
            scratch.qpos[self.wm.qpos_adr] = check_joint_limits(self.wm, scratch, leg)[-1]
            legs.append(leg)
            p0, R0 = leg.p_goal, leg.R_goal
        return _Path(legs)

    # --- the five states ---------------------------------------------------------------
    def run(self, goal: DreamerGraspGoal, dropoff_xy: np.ndarray) -> PlanOutcome:
        """From S* (the world's current state): the five states toward `goal`, placing the
        object at `dropoff_xy`."""
        c, w = self.config, self.world
        p_start, R_start = self._tcp()
        obj_start, _ = self._object()
        rest_z = float(obj_start[2])
        dropoff_xy = np.asarray(dropoff_xy, dtype=float)
        self.metrics.update(object_start=np.round(obj_start, 4).tolist(),
                            dropoff=np.round(dropoff_xy, 4).tolist(), turned=goal.turned,
                            grasp_goal=np.round(goal.p, 4).tolist())

        def fail(state: PlanState, kind: FailureKind, detail: str) -> PlanOutcome:
            self._event("failure", state=state.value, kind=kind.value, detail=detail)
            return self._outcome(False, kind, detail, state)

        # (1) to grasp, in T
        self._event(PlanState.TO_GRASP.value, completion_time=c.completion_time)
        T = c.completion_time
        path = self._legs([(goal.p_pregrasp, goal.R, T - c.approach_s),
                           (goal.p, goal.R, c.approach_s)])
        contact: list[bool] = []  # [True] once the approach touched the target
        at_deadline: list[float] = []  # hand–goal distance at t = T, if still moving then

        def touched_or_reached(t: float) -> bool:
            error = float(np.linalg.norm(self._tcp()[0] - goal.p))
            if t >= T - 1e-9 and not at_deadline:
                at_deadline.append(error)
            if t >= T - c.approach_s and self._in_hand():
                contact.append(True)
                return True
            return t >= T and error <= REACH_TOLERANCE

        ran = self._follow(path, c.settle_s, touched_or_reached)
        self.metrics.update(state1_s=round(ran, 3), approach_contact=bool(contact),
                            error_at_deadline=at_deadline[0] if at_deadline else None,
                            grasp_error=float(np.linalg.norm(self._tcp()[0] - goal.p)))
        # (2) grasp: the hand's own controller closes the tendons
        self._event(PlanState.GRASP.value, contact=bool(contact))
        self.hand.set_posture("closed")
        detected: list[float] = []

        def squeezed(t: float) -> bool:
            if self.hand.grasp_detected(w.data):
                if not detected:
                    detected.append(t)
                return t - detected[0] >= c.squeeze_s
            detected.clear()
            return False

        self._hold_here(c.close_timeout_s + c.squeeze_s, squeezed)
        _, tilt = self._object()
        if not detected:
            if tilt > TIP_DEG:
                return fail(PlanState.GRASP, FailureKind.TIPPED_OVER,
                            f"the target was knocked over (tilt {tilt:.0f}°)")
            return fail(PlanState.GRASP, FailureKind.CLOSED_ON_NOTHING,
                        f"{self.hand.touching_fingers(w.data)} finger(s) touching after closing")
        # (3) to drop-off: lift, carry, lower
        self._event(PlanState.TO_DROPOFF.value)
        p_grasp, R_grasp = self._tcp()
        obj_grasp, _ = self._object()
        offset_xy = p_grasp[:2] - obj_grasp[:2]  # keep where the hand holds the object
        up = np.array([0.0, 0.0, c.lift_height])
        p_place = np.array([*(dropoff_xy + offset_xy), p_grasp[2] + c.place_clearance])
        path = self._legs([(p_grasp + up, R_grasp, c.lift_s),
                           (p_place + up, R_grasp, c.transit_s),
                           (p_place, R_grasp, c.lift_s)])
        lift = [0.0]
        dropped = [False]

        def carrying(t: float) -> bool:
            p, _ = self._object()
            held = self._in_hand()
            if held:
                lift[0] = max(lift[0], float(p[2]) - rest_z)
            dropped[0] = not held and lift[0] >= 0.02 and float(p[2]) - rest_z < 0.02
            return dropped[0]

        self._follow(path, HOLD_AFTER_LEG_S, carrying)
        self.metrics["max_lift"] = round(lift[0], 4)
        if dropped[0]:
            return fail(PlanState.TO_DROPOFF, FailureKind.DROPPED, "fell out of the hand in transit")
        if lift[0] < c.min_lift:
            return fail(PlanState.TO_DROPOFF, FailureKind.NOT_LIFTED,
                        f"lifted only {lift[0] * 100:.1f} cm (< {c.min_lift * 100:.0f} cm)")
        # (4) place: open, back away
        self._event(PlanState.PLACE.value)
        self.hand.set_posture("open")
        self._hold_here(c.open_s)
        p_now, R_now = self._tcp()
        path = self._legs([(p_now - c.approach_distance * R_now[:, 2] + [0.0, 0.0, c.retreat_up],
                            R_now, c.retreat_s)])
        self._follow(path)
        # (5) back to S*
        self._event(PlanState.BACK.value)
        self._follow(self._legs([(p_start, R_start, c.transit_s)]), HOLD_AFTER_LEG_S)
        return self._judge_place(obj_start, rest_z, dropoff_xy, fail)

    def _judge_place(self, obj_start: np.ndarray, rest_z: float, dropoff_xy: np.ndarray,
                     fail: Callable[[PlanState, FailureKind, str], PlanOutcome]) -> PlanOutcome:
        c = self.config
        p, tilt = self._object()
        off = float(np.linalg.norm(p[:2] - dropoff_xy))
        moved = float(np.linalg.norm(p[:2] - obj_start[:2]))
        self.metrics.update(object_final=np.round(p, 4).tolist(), place_error=round(off, 4),
                            displacement=round(moved, 4), final_tilt_deg=round(tilt, 1))
        if self._in_hand():
            return fail(PlanState.BACK, FailureKind.TIMEOUT, "still in the hand after state 5")
        if tilt > c.max_tilt_deg or abs(float(p[2]) - rest_z) > 0.01:
            return fail(PlanState.PLACE, FailureKind.TIPPED_OVER,
                        f"not standing after the place (tilt {tilt:.0f}°)")
        if off > c.place_tolerance or moved < c.min_displacement:
            return fail(PlanState.PLACE, FailureKind.DROPPED,
                        f"ended {off * 100:.1f} cm from the drop-off, {moved * 100:.1f} cm "
                        "from where it started")
        detail = f"placed {off * 100:.1f} cm from the drop-off"
        self._event("success", detail=detail)
        return self._outcome(True, None, detail, PlanState.BACK)

    def _outcome(self, success: bool, failure: FailureKind | None, detail: str,
                 state: PlanState) -> PlanOutcome:
        self.metrics.update(coupling_residual=self._coupling,
                            saturated_fraction=self._saturated / max(1, self._ticks))
        return PlanOutcome(success, failure, detail, state, self.events, self.metrics)
