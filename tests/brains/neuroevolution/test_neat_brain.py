"""The neuroevolution brain in the shared trial protocol: sense, pose, approach, close, lift."""

import math

import mujoco
import numpy as np
import pytest

from grasplab.brains.neuroevolution.brain import NeatBrain
from grasplab.brains.neuroevolution.grasp_evaluation import PARK_LIFT
from grasplab.brains.neuroevolution.inputs import InputConfig
from grasplab.brains.neuroevolution.network import GraspNetwork
from grasplab.brains.neuroevolution.outputs import OutputConfig
from grasplab.brains.neuroevolution.simulator import observe
from grasplab.brains.neuroevolution.training_scene import TARGET, SceneConfig
from grasplab.geometry import frame_from_z_and_x, mat_to_quat, quat_to_axis_angle
from grasplab.tasks.trial import run_trial
from grasplab.world.cameras import RGBDCamera
from grasplab.world.sim import World

INPUTS = InputConfig(bounding_box=True)
OUTPUTS = OutputConfig()


def constant_network(outputs: np.ndarray) -> GraspNetwork:
    """A network with no connections whose output biases give `outputs` (neat's sigmoid: 1/(1+e^(−5z)))."""
    o = np.clip(outputs, 1e-6, 1 - 1e-6)
    bias = np.log(o / (1 - o)) / 5.0
    nodes = {k: {"bias": float(b), "response": 1.0, "activation": "sigmoid", "aggregation": "sum"}
             for k, b in enumerate(bias)}
    return GraspNetwork(tuple(range(-1, -INPUTS.n_inputs - 1, -1)), tuple(range(7)), nodes, (), INPUTS, OUTPUTS, {})


def _box_origin_seen_from_parked_hand(world: World) -> tuple[float, float]:
    """The box's table point (Δx, Δy) the brain's camera sees with the hand parked up;
    the world is reset afterwards."""
    parked = world.robot.arm_qpos(world.data)
    parked[2] = PARK_LIFT
    world.robot.set_arm_qpos(world.data, parked)
    mujoco.mj_forward(world.model, world.data)
    camera = RGBDCamera(world.model, world.data, "kinect", shadows=False)
    dx, dy = observe(world, camera, world.object(TARGET).body_id, 0, INPUTS).origin_xy
    camera.close()
    world.reset()
    return dx, dy


@pytest.mark.sim
def test_a_network_pose_on_the_cylinder_is_grasped_and_lifted_under_the_shared_protocol():
    scene = SceneConfig(target="neat-cylinder")
    world = World(scene.spec())
    world.set_object_pose(TARGET, np.array([0.52, 0.05, world.rest_height(TARGET)]), np.array([1.0, 0, 0, 0]))
    mujoco.mj_forward(world.model, world.data)
    # The box's table point (Δx, Δy) as the brain will see it, from a parked hand.
    dx, dy = _box_origin_seen_from_parked_hand(world)
    world.set_object_pose(TARGET, np.array([0.52, 0.05, world.rest_height(TARGET)]), np.array([1.0, 0, 0, 0]))
    mujoco.mj_forward(world.model, world.data)
    # Outputs that invert outputs_to_pose for a side grasp: TCP 3 cm in front of the axis, palm toward +x.
    axis, angle = quat_to_axis_angle(mat_to_quat(frame_from_z_and_x(np.array([1.0, 0, 0]), np.array([0, 0.3, 1.0]))))
    o = np.r_[((0.49 - dx) / OUTPUTS.box_half_extent + 1) / 2, ((0.05 - dy) / OUTPUTS.box_half_extent + 1) / 2,
              (0.82 - OUTPUTS.z_range[0]) / (OUTPUTS.z_range[1] - OUTPUTS.z_range[0]), (axis + 1) / 2, angle / math.pi]
    result = run_trial(world, NeatBrain(constant_network(o)), TARGET)
    assert result.success, (result.failure, result.events[-3:])
    # the pose the brain computed from its own look (the box may sit a pixel apart: ~2 mm)
    np.testing.assert_allclose(result.metrics["neat_pose"][:3], [0.49, 0.05, 0.82], atol=5e-3)


@pytest.mark.sim
def test_a_pose_in_the_air_closes_on_nothing():
    world = World(SceneConfig(target="neat-cylinder").spec())
    world.set_object_pose(TARGET, np.array([0.5, 0.0, world.rest_height(TARGET)]), np.array([1.0, 0, 0, 0]))
    mujoco.mj_forward(world.model, world.data)
    result = run_trial(world, NeatBrain(constant_network(np.array([0.5, 0.5, 0.95, 1.0, 0.5, 0.5, 1.0]))), TARGET)
    assert not result.success and result.failure.value == "closed_on_nothing"


@pytest.mark.sim
def test_a_sphere_closed_on_as_in_training_is_lifted_not_pushed_away():
    """The evolved sphere pose of results/neat-networks (palm beside the ball, fingers over it):
    closed with training's step command the ball ends between the palm and the fingers and
    is lifted; the slow eq.-10 closing used to let the first finger roll it off the table."""
    scene = SceneConfig(target="neat-sphere-4cm")
    world = World(scene.spec())
    centre = np.array([0.546, 0.094, world.rest_height(TARGET)])

    def place() -> None:
        world.set_object_pose(TARGET, centre, np.array([1.0, 0, 0, 0]))
        mujoco.mj_forward(world.model, world.data)

    place()
    dx, dy = _box_origin_seen_from_parked_hand(world)
    place()
    p = centre + np.array([0.011, -0.039, -0.005])
    axis, angle = np.array([0.67337, 0.72929, 0.1213]), 3.14154
    axis = axis / np.linalg.norm(axis)
    o = np.r_[((p[0] - dx) / OUTPUTS.box_half_extent + 1) / 2, ((p[1] - dy) / OUTPUTS.box_half_extent + 1) / 2,
              (p[2] - OUTPUTS.z_range[0]) / (OUTPUTS.z_range[1] - OUTPUTS.z_range[0]), (axis + 1) / 2, angle / math.pi]
    result = run_trial(world, NeatBrain(constant_network(o)), TARGET)
    assert result.success, (result.failure, result.events[-3:])


@pytest.mark.sim
def test_a_grasp_that_closes_on_nothing_is_retried_from_a_fresh_look():
    """The experimenter pushes the cylinder 10 cm away once the hand is on its way down: the
    first close finds nothing, the brain opens, rises, looks again and grasps it where it is."""
    from grasplab.world.experimenter import Experimenter, Perturbation

    world = World(SceneConfig(target="neat-cylinder").spec())
    start = np.array([0.52, 0.05, world.rest_height(TARGET)])
    world.set_object_pose(TARGET, start, np.array([1.0, 0, 0, 0]))
    mujoco.mj_forward(world.model, world.data)
    dx, dy = _box_origin_seen_from_parked_hand(world)
    world.set_object_pose(TARGET, start, np.array([1.0, 0, 0, 0]))
    mujoco.mj_forward(world.model, world.data)
    # The side grasp of the first test, relative to the box the brain sees.
    axis, angle = quat_to_axis_angle(mat_to_quat(frame_from_z_and_x(np.array([1.0, 0, 0]), np.array([0, 0.3, 1.0]))))
    o = np.r_[((0.49 - dx) / OUTPUTS.box_half_extent + 1) / 2, ((0.05 - dy) / OUTPUTS.box_half_extent + 1) / 2,
              (0.82 - OUTPUTS.z_range[0]) / (OUTPUTS.z_range[1] - OUTPUTS.z_range[0]), (axis + 1) / 2, angle / math.pi]
    shift = Perturbation(TARGET, "shift", delta=(0.10, 0.0, 0.0), duration=0.6, on_event="descend")
    result = run_trial(world, NeatBrain(constant_network(o)), TARGET, experimenter=Experimenter([shift]))
    names = [e.name for e in result.events]
    assert "retry" in names and names.count("park") == 2, names
    retry = result.events[names.index("retry")]
    assert retry.detail["why"] == "0 finger(s) touching after closing" and result.metrics["attempts"] == 2
    assert result.success, (result.failure, result.events[-3:])
    # grasped where the object went, from the second look (the first close nudged it on
    # by about a centimetre)
    x, y = result.metrics["neat_pose"][:2]
    assert 0.49 + 0.10 <= x <= 0.49 + 0.10 + 0.02 and abs(y - 0.05) < 6e-3


def test_a_target_outside_the_view_is_a_perception_failure_not_a_crash():
    """A ball that rolled off after a failed grasp: the supervisor has nothing to click on."""
    from grasplab.errors import PerceptionError

    world = World(SceneConfig(target="neat-sphere-4cm").spec())
    world.set_object_pose(TARGET, np.array([3.0, 3.0, 1.0]), np.array([1.0, 0, 0, 0]))
    mujoco.mj_forward(world.model, world.data)
    camera = RGBDCamera(world.model, world.data, "kinect", shadows=False)
    try:
        with pytest.raises(PerceptionError, match="outside the Kinect's view"):
            observe(world, camera, world.object(TARGET).body_id, 0, InputConfig(bounding_box=False))
    finally:
        camera.close()
