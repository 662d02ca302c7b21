"""The five-state motion plan of paper 002 §7.3 on Dreamer (whole-body control)."""

from pathlib import Path

import mujoco
import numpy as np
import pytest

from grasplab.brains.neuroevolution.hand_pose import HandPose
from grasplab.brains.neuroevolution.network import GraspNetwork
from grasplab.errors import InvalidValueError, TrajectoryLimitError
from grasplab.realtime.motion_plan import (
    READY_QPOS,
    FiveStatePlan,
    MotionPlanConfig,
    PlanState,
    ready_posture,
)
from grasplab.realtime.network_grasp import dreamer_grasp_goal
from grasplab.realtime.surface import TARGET, _world, plan_trial
from grasplab.tasks.result import FailureKind

NETWORK = Path(__file__).resolve().parents[2] / "results" / "neat-networks" / "neat-cylinder-bbox.json"


def _ready_world(xy=(0.42, 0.0)):
    world = _world("neat-cylinder")
    world.reset()
    world.set_object_pose(TARGET, np.array([*xy, world.rest_height(TARGET)]), np.array([1.0, 0, 0, 0]))
    plan = FiveStatePlan(world, TARGET, MotionPlanConfig(2.0))
    ready_posture(world, plan.wm)
    return world, plan


def test_rt_plan_completion_time_must_be_within_the_papers_range():
    with pytest.raises(InvalidValueError, match="outside 1–10 s"):
        MotionPlanConfig(0.5)
    with pytest.raises(InvalidValueError, match="outside 1–10 s"):
        MotionPlanConfig(12.0)
    assert MotionPlanConfig(1.0).approach_s == 0.5 and MotionPlanConfig(8.0).approach_s == 2.0


@pytest.mark.sim
def test_rt_plan_ready_posture_obeys_the_torso_coupling():
    world, plan = _ready_world()
    q = plan.wm.q(world.data)
    assert np.allclose(q, READY_QPOS) and np.allclose(plan.wm.J_c @ q, 0.0)


@pytest.mark.sim
def test_rt_network_pose_is_turned_when_only_the_turned_pose_is_reachable():
    world, plan = _ready_world()
    # Palm facing +y, fingers toward the robot (−x): the forearm would have to come from
    # the front; turned by π about the palm normal the fingers point away — reachable.
    R = np.column_stack([[0.0, 0.0, -1.0], [-1.0, 0.0, 0.0], [0.0, 1.0, 0.0]])
    quat = np.zeros(4)
    mujoco.mju_mat2Quat(quat, R.reshape(-1))
    pose = HandPose.from_quaternion(np.array([0.41, -0.04, 0.82]), quat)
    goal = dreamer_grasp_goal(plan.wm, world.data, pose, 0.10)
    assert goal.turned
    assert np.allclose(goal.R[:, 2], R[:, 2]) and np.allclose(goal.R[:, 1], -R[:, 1])
    assert np.allclose(goal.p_pregrasp, goal.p - 0.10 * goal.R[:, 2])
    far = HandPose(np.array([1.3, 0.0, 0.82]), np.array([0.0, 0.0, 1.0]), 0.0)
    with pytest.raises(TrajectoryLimitError, match="beyond Dreamer's joint limits"):
        dreamer_grasp_goal(plan.wm, world.data, far, 0.10)


@pytest.mark.sim
def test_rt_five_states_grasp_lift_place_and_return():
    world = _world("neat-cylinder")
    result = plan_trial(world, GraspNetwork.load(NETWORK), MotionPlanConfig(2.0), seed=3)
    names = [e.name for e in result.events]
    assert names == [s.value for s in PlanState] + ["success"], result.metrics["detail"]
    m = result.metrics
    assert result.success and m["max_lift"] >= 0.05
    assert m["place_error"] <= 0.05 and m["displacement"] >= 0.10 and m["final_tilt_deg"] < 20
    assert m["coupling_residual"] < 1e-3  # eq. 2 holds through the whole plan
    p_start = world.robot.tool_pose(world.data)[0]  # back at S* (state 5)
    world.reset()
    ready_posture(world, FiveStatePlan(world, TARGET, MotionPlanConfig(2.0)).wm)
    assert np.linalg.norm(p_start - world.robot.tool_pose(world.data)[0]) < 0.03


@pytest.mark.sim
def test_rt_a_grasp_above_the_object_closes_on_nothing_and_ends_the_plan():
    world, plan = _ready_world()
    # Palm down 12 cm above the cylinder's top: the fingers close on air.
    down = HandPose.from_quaternion(np.array([0.42, 0.0, 0.75 + 0.12 + 0.12]), np.array([0.0, 1.0, 0.0, 0.0]))
    goal = dreamer_grasp_goal(plan.wm, world.data, down, 0.10)
    outcome = plan.run(goal, np.array([0.42, -0.15]))
    assert not outcome.success and outcome.failure is FailureKind.CLOSED_ON_NOTHING
    assert outcome.reached_state is PlanState.GRASP
    assert [e.name for e in outcome.events] == ["to_grasp", "grasp", "failure"]
