"""Perception and a short detect–plan–execute grasp in the simulated world (ur5e-2f85)."""

import numpy as np
import pytest

from grasplab.brains.demonstration.executor import LfdBrain
from grasplab.brains.demonstration.perception import SensorNoise, WristCamera, detect
from grasplab.brains.demonstration.recording import arm_ik, place_arm
from grasplab.brains.demonstration.scene_layout import TEST_POSITIONS, group_of, start_pose
from grasplab.geometry import quat_angle
from grasplab.tasks.result import FailureKind
from grasplab.tasks.scenes import table_scene
from grasplab.tasks.trial import run_trial
from grasplab.world.scene import ObjectPlacement
from grasplab.world.sim import World

pytestmark = pytest.mark.sim
PAPER = ["ycb-mug", "ycb-bowl", "ycb-cracker-box", "ycb-bleach-bottle"]


def world_with(model: str, position: str, yaw: float) -> World:
    w = World(table_scene("ur5e-2f85", [ObjectPlacement(name="target", model=model,
                                                        position=TEST_POSITIONS[position], yaw_deg=yaw)]))
    place_arm(w, arm_ik(w), *start_pose(group_of(position)))
    return w


@pytest.mark.parametrize("model, yaw", [("ycb-mug", 120.0), ("ycb-cracker-box", 30.0), ("ycb-bowl", 0.0)])
def test_wrist_camera_detects_and_poses(model, yaw):
    w = world_with(model, "left1", yaw)
    cam = WristCamera(w)
    try:
        found = detect(cam.capture(), PAPER, np.array(w.scene.robot.position), SensorNoise(),
                       np.random.default_rng(0))
    finally:
        cam.close()
    assert found and found[0].object_name == model
    p, q = w.object_pose("target")
    assert np.linalg.norm(found[0].world_p[:2] - p[:2]) < 0.01
    if model == "ycb-mug":  # the handle fixes the mug's yaw
        assert np.degrees(quat_angle(found[0].world_q, q)) < 10.0


def test_short_execution_grasps_the_mug(mug_models):
    _root, models = mug_models
    w = world_with("ycb-mug", "right2", 60.0)
    brain = LfdBrain({"ycb-mug": models}, known=PAPER, seed=0)
    try:
        result = run_trial(w, brain, "target", trial_id="lfd-short")
    finally:
        brain.close()
    names = [e.name for e in result.events]
    assert {"close_up", "plan", "track", "close", "lift", "success"} <= set(names)
    assert result.success, (result.failure, result.events[-1].detail)
    assert result.lift_height >= 0.10


def test_object_without_models_is_a_named_failure(mug_models):
    _, models = mug_models
    w = world_with("ycb-bowl", "left0", 0.0)
    brain = LfdBrain({"ycb-mug": models}, known=PAPER, seed=0)
    try:
        result = run_trial(w, brain, "target")
    finally:
        brain.close()
    assert result.failure is FailureKind.PERCEPTION
    assert result.events[-1].detail["detail"] == ("detected 'ycb-bowl', but no models are trained for it "
                                                  "(trained: ycb-mug)")


def test_unreachable_predicted_grasp_is_a_named_failure(mug_models, monkeypatch):
    _, models = mug_models
    far = np.array([0.0, -1.6, 0.05, 0.0, 1.0, 0.0, 0.0])  # 1.6 m from the base: out of the UR5e's reach
    monkeypatch.setattr(models, "predict_grasp", lambda pose: far)
    w = world_with("ycb-mug", "left0", 0.0)
    brain = LfdBrain({"ycb-mug": models}, known=PAPER, seed=0)
    try:
        result = run_trial(w, brain, "target")
    finally:
        brain.close()
    assert result.failure is FailureKind.SINGULARITY
    assert "predicted grasp of ycb-mug is unreachable" in result.events[-1].detail["detail"]


def test_clear_table_removes_the_mug(mug_models):
    from grasplab.brains.demonstration.clearing import clear_table
    _, models = mug_models
    w = World(table_scene("ur5e-2f85", [ObjectPlacement(name="mug", model="ycb-mug",
                                                        position=TEST_POSITIONS["right1"], yaw_deg=200.0)]))
    outcome = clear_table(w, LfdBrain({"ycb-mug": models}, known=PAPER, seed=1))
    assert [a.success for a in outcome.attempts] == [True] and outcome.remaining == []
    assert w.object_pose("mug")[0][2] < w.scene.table.height  # in the bin beside the table
