"""The GraspIt! role on the floating Meka hand: placement, approach, close, quality, S, θ."""

import math

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from grasplab.brains.neuroevolution.grasp_evaluation import (
    EvaluationConfig,
    GraspEvaluator,
)
from grasplab.brains.neuroevolution.hand_pose import HandPose
from grasplab.brains.neuroevolution.training_scene import (
    SceneConfig,
    SceneLayout,
    shuffle,
)
from grasplab.errors import NeatConfigError, PoseOutOfWorkspaceError
from grasplab.geometry import frame_from_z_and_x, mat_to_quat

LAYOUT = SceneLayout(xy=np.array([[0.5, 0.0], [0.4, 0.2], [0.6, -0.2], [0.4, -0.2]]), yaw=np.zeros(4), click_seed=1)


@pytest.fixture(scope="module")
def evaluator():
    return GraspEvaluator(SceneConfig.with_default_others("neat-cylinder"), EvaluationConfig(lift_height=0.1))


def side_pose(x_tcp: float, z: float = 0.82) -> HandPose:
    R = frame_from_z_and_x(np.array([1.0, 0, 0]), np.array([0, 0.3, 1.0]))  # palm toward +x
    return HandPose.from_quaternion(np.array([x_tcp, 0.0, z]), mat_to_quat(R))


@pytest.mark.sim
def test_a_side_grasp_of_the_cylinder_is_force_closure_and_lifts(evaluator):
    o = evaluator.evaluate(LAYOUT, side_pose(0.49))
    assert o.quality.status == "force_closure" and o.epsilon > 0.2
    assert o.lifted is True
    assert o.dist_target < 0.05  # S ends at the cylinder
    assert not math.isinf(o.dist_other)


def test_a_pose_in_free_space_closes_on_nothing(evaluator):
    o = evaluator.evaluate(LAYOUT, HandPose(np.array([0.62, 0.1, 1.0]), np.array([1.0, 0, 0]), math.pi))
    assert o.quality.status == "no_contact" and o.epsilon == -1.0 and not o.closed
    np.testing.assert_allclose(o.final, o.predicted, atol=1e-9)  # S = P: nothing blocked the approach
    assert not o.blocked and o.lifted is False


def test_an_obstacle_stops_the_approach_short_of_the_pose(evaluator):
    pose = HandPose(np.array([0.5, 0.0, 0.79]), np.array([1.0, 0, 0]), math.pi)  # palm down, TCP inside the cylinder
    o = evaluator.evaluate(LAYOUT, pose)
    assert o.blocked
    assert o.final[2] > 0.79 + 0.02  # the palm met the cylinder's top (z 0.87) on the way down
    # palm down above the target: V2 (hand → target) is along the palm normal, θ2 ≈ 0
    assert o.theta2_deg < 10.0


def _palm_toward_target(evaluator, tilt_deg: float = 0.0, axis: int = 0) -> HandPose:
    """A pose whose palm centre lies 15 cm from the target's centre, the palm normal
    turned `tilt_deg` away from it about the hand's x (0) or y (1, the thumb's) axis."""
    evaluator.arrange(LAYOUT)
    centre = evaluator.world.data.xipos[evaluator.target_id].copy()
    # palm toward +x, 10° down: a horizontal palm would sit past the carrier's pitch stop
    face = frame_from_z_and_x(np.array([math.cos(0.17), 0, -math.sin(0.17)]), np.array([0, 0, 1.0]))
    R = face @ Rotation.from_rotvec(math.radians(tilt_deg) * np.eye(3)[axis]).as_matrix()
    palm = centre - 0.15 * face[:, 2]
    d = evaluator.world.data
    tcp_in_palm = (d.site_xmat[evaluator.palm_site].reshape(3, 3).T
                   @ (d.site_xpos[evaluator.world.robot.tool_site_id] - d.site_xpos[evaluator.palm_site]))
    return HandPose.from_quaternion(palm + R @ tcp_in_palm, mat_to_quat(R))


@pytest.mark.sim
@pytest.mark.parametrize(("tilt", "axis"), [(0.0, 0), (20.0, 1), (20.0, 0), (-20.0, 0)])
def test_palm_angles_are_those_of_the_open_hand(evaluator, tilt, axis):
    """Eq. 15 on the open hand, where the angles follow from rigid geometry: V2 is the
    palm normal turned back by the tilt, V1 the open thumb (in the palm plane). The
    fingers close afterwards, and that must not change them."""
    o = evaluator.evaluate(LAYOUT, _palm_toward_target(evaluator, tilt, axis))
    assert o.closed  # the fingers did curl
    evaluator.arrange(LAYOUT)  # the hand open again, to read the thumb in the palm frame
    evaluator.park_hand()
    d = evaluator.world.data
    R_palm = d.site_xmat[evaluator.palm_site].reshape(3, 3)
    v1 = R_palm.T @ (d.geom_xpos[evaluator.thumb_tip_geom] - d.site_xpos[evaluator.palm_site])
    assert abs(v1[2]) < 1e-9  # the open thumb lies in the palm plane
    v2 = Rotation.from_rotvec(-math.radians(tilt) * np.eye(3)[axis]).apply([0.0, 0.0, 1.0])
    theta1 = math.degrees(math.acos(v1 @ v2 / np.linalg.norm(v1)))
    assert o.theta2_deg == pytest.approx(abs(tilt), abs=0.3)
    assert o.theta1_deg == pytest.approx(theta1, abs=0.3)
    # facing the target or leaning toward the thumb: Fig. 7's θ ≈ 90°; otherwise outside the window
    assert (85.0 <= o.theta_deg <= 95.0) == (tilt == 0.0 or (axis == 0 and tilt < 0))


def test_same_layout_and_pose_give_the_same_outcome(evaluator):
    layout = shuffle(evaluator.scene, 7, 1)[0]
    pose = HandPose(np.r_[layout.xy[0] - [0.01, 0.0], 0.82], np.array([0, 0, 1.0]), 0.3)
    a, b = evaluator.evaluate(layout, pose), evaluator.evaluate(layout, pose)
    assert a.epsilon == b.epsilon and np.array_equal(a.final, b.final)


def test_bad_poses_and_configs_raise(evaluator):
    with pytest.raises(PoseOutOfWorkspaceError):
        evaluator.evaluate(LAYOUT, HandPose(np.array([3.0, 0.0, 0.9]), np.array([1.0, 0, 0]), 1.0))
    with pytest.raises(NeatConfigError, match="close_time"):
        EvaluationConfig(close_time=0.0)


def test_shuffle_places_objects_apart_deterministically():
    cfg = SceneConfig.with_default_others("neat-mug")
    a, b = shuffle(cfg, 3, 5), shuffle(cfg, 3, 5)
    assert all(np.array_equal(x.xy, y.xy) for x, y in zip(a, b))
    for layout in a:
        d = np.linalg.norm(layout.xy[:, None] - layout.xy[None], axis=-1)
        assert np.min(d[np.triu_indices(4, 1)]) > 0.08
        assert np.all((layout.xy[:, 0] >= 0.35) & (layout.xy[:, 0] <= 0.65))


def test_a_target_spread_narrows_only_the_targets_placement():
    cfg = SceneConfig.with_default_others("neat-cylinder")
    narrow = shuffle(cfg, 3, 40, target_spread=0.1)
    targets = np.array([layout.xy[0] for layout in narrow])
    assert np.all(np.abs(targets[:, 0] - 0.5) <= 0.015 + 1e-12)  # x 0.35–0.65 → the central 3 cm
    assert np.all(np.abs(targets[:, 1]) <= 0.025 + 1e-12)  # y ±0.25 → ±2.5 cm
    others = np.concatenate([layout.xy[1:] for layout in narrow])
    assert np.ptp(others[:, 1]) > 0.3  # the other objects still use the whole table
    full = shuffle(cfg, 3, 5, target_spread=1.0)
    assert all(np.array_equal(x.xy, y.xy) for x, y in zip(full, shuffle(cfg, 3, 5)))
    with pytest.raises(NeatConfigError, match="target_spread"):
        shuffle(cfg, 3, 1, target_spread=0.0)


@pytest.mark.sim
@pytest.mark.parametrize(("robot", "tcp_z"), [("2f85-floating", 0.78), ("sdh-floating", 0.86)])
def test_the_other_floating_hands_grasp_the_cube_from_above(robot, tcp_z):
    evaluator = GraspEvaluator(SceneConfig(target="neat-cube-6cm", robot=robot))
    layout = SceneLayout(xy=np.array([[0.5, 0.0]]), yaw=np.zeros(1), click_seed=1)
    o = evaluator.evaluate(layout, HandPose(np.array([0.5, 0.0, tcp_z]), np.array([1.0, 0, 0]), math.pi))
    assert o.quality.force_closure and o.epsilon > 0.1
