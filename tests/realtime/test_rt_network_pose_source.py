"""The grasp as an imprecise computation with a trained NEAT network as the pose source."""

from pathlib import Path

import numpy as np
import pytest

from grasplab.brains.neuroevolution.network import GraspNetwork
from grasplab.control.wbc.model import WbcModel
from grasplab.errors import DeadlineError
from grasplab.realtime.anytime import run_anytime
from grasplab.realtime.grasp_pose import GraspObservation, grasp_task
from grasplab.realtime.motion_plan import ready_posture
from grasplab.realtime.network_grasp import dreamer_grasp_goal, sense_network_pose
from grasplab.realtime.network_pose_source import (
    UNMEASURED_QUALITY,
    LocalSearchConfig,
    NetworkPoseSource,
)
from grasplab.tasks.scenes import table_scene
from grasplab.world.cameras import RGBDCamera
from grasplab.world.scene import ObjectPlacement
from grasplab.world.sim import World

NETWORK = Path(__file__).parents[2] / "results/neat-networks/neat-cylinder-bbox.json"
CLICK_SEED = 7
WCET_S = 0.1  # declared mandatory worst case: ~15 ms measured, generous for a loaded CI box


@pytest.fixture(scope="module")
def setup():
    network = GraspNetwork.load(NETWORK)
    world = World(table_scene("dreamer", [ObjectPlacement(name="target", model="neat-cylinder",
                                                          position=(0.42, 0.0), yaw_deg=30.0)]))
    world.step(50)
    ready_posture(world, WbcModel.dreamer(world.model))  # the arm out of the Kinect's view
    source = NetworkPoseSource.sense(world, network, "target", CLICK_SEED,
                                     LocalSearchConfig(max_evaluations=40, seed=3))
    with RGBDCamera(world.model, world.data, "kinect", shadows=False) as camera:
        frame = camera.capture()
    obs = GraspObservation(frame, (240, 320), world.object("target").model, world.scene.table.height)
    return network, world, source, grasp_task(source, obs, source.wm, world.data, WCET_S)


@pytest.mark.render
@pytest.mark.sim
def test_rt_network_source_mandatory_pose_is_the_networks(setup):
    network, world, source, task = setup
    expected = dreamer_grasp_goal(source.wm, world.data,
                                  sense_network_pose(world, network, "target", CLICK_SEED), 0.10)
    first = task.mandatory()
    np.testing.assert_allclose(first.value.p, expected.p, atol=1e-12)
    np.testing.assert_allclose(first.value.R, expected.R, atol=1e-12)
    assert first.stage == "mandatory:coarse" and first.value.reachable
    assert first.quality == UNMEASURED_QUALITY


@pytest.mark.render
@pytest.mark.sim
def test_rt_network_source_quality_never_decreases_with_budget(setup):
    _, _, _, task = setup
    results = [run_anytime(task, WCET_S + 0.01 + budget) for budget in (0.0, 0.05, 0.2, 0.6)]
    qualities = [r.best.quality for r in results]
    assert qualities == sorted(qualities)  # (deadline misses are the runtime's tests' and the study's)
    assert qualities[-1] > UNMEASURED_QUALITY  # the search measured a grasp in 0.6 s
    assert results[-1].best.value.reachable


@pytest.mark.render
@pytest.mark.sim
def test_rt_network_source_refuses_a_deadline_shorter_than_the_mandatory_part(setup):
    _, _, _, task = setup
    with pytest.raises(DeadlineError, match="shorter than the mandatory part"):
        run_anytime(task, WCET_S / 2)
