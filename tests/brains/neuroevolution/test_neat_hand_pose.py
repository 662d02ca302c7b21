"""7-D pose ↔ floating-hand carrier joints (§5.1.1, §5.2.2) and the output mapping."""

import math

import mujoco
import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from grasplab.brains.neuroevolution.hand_pose import CarrierKinematics, HandPose
from grasplab.brains.neuroevolution.outputs import OutputConfig, outputs_to_pose
from grasplab.errors import NeatConfigError, PoseOutOfWorkspaceError
from grasplab.geometry import axis_angle_to_quat, mat_to_quat, quat_to_mat
from grasplab.tasks.scenes import table_scene
from grasplab.world.sim import World


@pytest.fixture(scope="module")
def meka():
    world = World(table_scene("meka-floating", []))
    return world, CarrierKinematics(world.model, world.robot)


@settings(max_examples=40, deadline=None)
@given(x=st.floats(0.3, 0.7), y=st.floats(-0.3, 0.3), z=st.floats(0.75, 1.1),
       axis=st.tuples(*[st.floats(-1, 1)] * 3).filter(lambda a: np.linalg.norm(a) > 0.1),
       angle=st.floats(0, math.pi))
def test_carrier_joints_put_the_tcp_at_the_pose_in_mujoco(meka, x, y, z, axis, angle):
    world, kin = meka
    pose = HandPose(np.array([x, y, z]), np.array(axis), angle)
    try:
        q = kin.joints(pose)
    except PoseOutOfWorkspaceError:  # only orientations past the pitch stop are refused
        R = pose.rotation @ kin.R_tcp0.T
        assert abs(math.asin(np.clip(-R[2, 0], -1, 1))) > 1.5 - 1e-9
        return
    world.data.qpos[world.robot.arm_qpos_adr] = q
    mujoco.mj_kinematics(world.model, world.data)
    p, R = world.robot.tool_pose(world.data)
    np.testing.assert_allclose(p, pose.position, atol=1e-9)
    np.testing.assert_allclose(R, pose.rotation, atol=1e-9)


def test_quaternion_to_axis_angle_round_trip():
    q = axis_angle_to_quat(np.array([1.0, 2.0, -0.5]), 2.0)
    pose = HandPose.from_quaternion(np.zeros(3), q)
    np.testing.assert_allclose(pose.axis, np.array([1.0, 2.0, -0.5]) / np.linalg.norm([1.0, 2.0, -0.5]))
    assert pose.angle == pytest.approx(2.0)
    np.testing.assert_allclose(pose.rotation, quat_to_mat(q), atol=1e-12)


def test_pitch_stop_is_refused_or_clamped(meka):
    _, kin = meka
    # palm down turned 90° about world y: needs carrier pitch 90°, past the ±1.5 rad stop
    turn = HandPose(np.array([0.5, 0.0, 0.85]), np.array([0.0, 1.0, 0.0]), -math.pi / 2)
    pose = HandPose.from_quaternion(turn.position, mat_to_quat(turn.rotation @ kin.R_tcp0))
    with pytest.raises(PoseOutOfWorkspaceError, match="pitch"):
        kin.joints(pose)
    q = kin.joints(pose, clamp_orientation=True)
    assert abs(q[4]) == pytest.approx(1.5 - math.radians(1.0))  # 1° inside: clear of the Monitor's 0.5° stop


def test_bad_poses_raise_clear_errors(meka):
    _, kin = meka
    with pytest.raises(PoseOutOfWorkspaceError, match="finite"):
        HandPose(np.array([0.5, np.nan, 0.9]), np.array([0, 0, 1.0]), 0.0)
    with pytest.raises(PoseOutOfWorkspaceError, match="slide x"):
        kin.joints(HandPose(np.array([2.5, 0.0, 0.9]), np.array([1.0, 0, 0]), math.pi))


def test_outputs_map_onto_the_workspace_and_the_box():
    cfg = OutputConfig()
    lo = outputs_to_pose(np.array([0, 0, 0, 1, 0.5, 0.5, 1.0]), cfg)
    np.testing.assert_allclose(lo.position, [0.30, -0.30, 0.75])
    np.testing.assert_allclose(lo.axis, [1, 0, 0])
    assert lo.angle == pytest.approx(math.pi)
    hi = outputs_to_pose(np.array([1, 1, 1, 0.5, 0.5, 0.0, 0.5]), cfg)
    np.testing.assert_allclose(hi.position, [0.70, 0.30, 1.05])
    np.testing.assert_allclose(hi.axis, [0, 0, -1])
    boxed = outputs_to_pose(np.array([0.5, 1.0, 0.5, 1, 1, 1, 0.0]), cfg, origin_xy=(0.42, -0.1))
    np.testing.assert_allclose(boxed.position[:2], [0.42, -0.1 + 0.08])  # §5.1.3 offset Δx, Δy
    centred = outputs_to_pose(np.full(7, 0.5), cfg)  # zero axis → identity rotation
    assert centred.angle == 0.0


def test_nan_outputs_and_bad_output_configs_raise():
    with pytest.raises(PoseOutOfWorkspaceError, match="NaN"):
        outputs_to_pose(np.array([0.5, np.nan, 0.5, 0.5, 0.5, 0.5, 0.5]), OutputConfig())
    with pytest.raises(PoseOutOfWorkspaceError, match="7"):
        outputs_to_pose(np.zeros(6), OutputConfig())
    with pytest.raises(NeatConfigError, match="z_range"):
        OutputConfig(z_range=(1.0, 0.5))
