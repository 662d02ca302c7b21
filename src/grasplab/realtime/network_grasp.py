"""A trained NEAT network's grasp pose, handed to Dreamer (paper 002 Fig. 1, §6.6, §7.3).

Fig. 1 and §6.6: the Kinect's depth array goes into the evolved network, whose outputs
"are interpreted as coordinates and orientation of the hand for grasping the object"
and are sent to Dreamer. The network input is built exactly as in training and in the
neuroevolution brain (`simulator.observe` + `inputs.network_inputs`: the depth patch,
inside the automatic bounding box for a bbox network, the click and the object scale).

The network was trained on the floating Meka hand (grasplab.world.robots.floating): its
output is world_T_tcp of that hand's `tcp` site. Dreamer carries the same hand model
(`meka.hand_body_xml`, the same `tcp` site, which is also the whole-body controller's
hand task point) in the same shared world, seen by the same Kinect, so world_T_tcp
transfers unchanged. What changes is who has to reach it: the floating hand reaches any
orientation, Dreamer's right arm does not. The Meka hand closes along its y axis
(fingers at +y, thumb at −y), so the pose turned by π about the palm normal closes on
the same line with thumb and fingers swapped. `dreamer_grasp_goal` takes the network's
pose when the arm can reach it (pre-grasp and grasp within the joint limits), else the
turned pose, else reports the pose unreachable (TrajectoryLimitError).
"""

from __future__ import annotations

from dataclasses import dataclass

import mujoco
import numpy as np

from grasplab.brains.neuroevolution.hand_pose import HandPose
from grasplab.brains.neuroevolution.inputs import network_inputs
from grasplab.brains.neuroevolution.network import GraspNetwork
from grasplab.brains.neuroevolution.simulator import observe
from grasplab.control.wbc.model import WbcModel
from grasplab.errors import RobotModelError, TrajectoryLimitError
from grasplab.realtime.trajectory import CartesianTrajectory, check_joint_limits
from grasplab.world.cameras import RGBDCamera
from grasplab.world.sim import World

KINECT = "kinect"  # the shared scenes' Kinect (grasplab.tasks.scenes.KINECT)
TURN_ABOUT_PALM_NORMAL = np.diag([-1.0, -1.0, 1.0])  # R_z(π) in the TCP frame
REACH_CHECK_S = 2.0  # s: the timing of the path checked (the limits do not depend on it)


@dataclass(frozen=True)
class DreamerGraspGoal:
    """Where Dreamer's TCP goes: the grasp pose and the pre-grasp behind it."""

    p: np.ndarray  # world_p_tcp at the grasp
    R: np.ndarray  # world_R_tcp
    p_pregrasp: np.ndarray  # `approach_distance` back along the palm normal (−z of the TCP)
    turned: bool  # True: the network's pose turned by π about the palm normal
    network_pose: HandPose


def sense_network_pose(world: World, network: GraspNetwork, target: str,
                       click_seed: int) -> HandPose:
    """Render the Kinect, build the network's input as in training and run the network."""
    camera = RGBDCamera(world.model, world.data, KINECT, shadows=False)
    try:
        obs = observe(world, camera, world.object(target).body_id, click_seed,
                      network.input_config)
    finally:
        camera.close()
    return network.pose(network_inputs(obs, network.input_config), obs.origin_xy)


def _reachable(wm: WbcModel, data: mujoco.MjData, p_pre: np.ndarray, p: np.ndarray,
               R: np.ndarray) -> bool:
    """Both legs of state (1), now → pre-grasp → grasp, within the joint limits."""
    scratch = mujoco.MjData(wm.model)
    scratch.qpos[:] = data.qpos
    mujoco.mj_kinematics(wm.model, scratch)
    try:
        p_now = scratch.site_xpos[wm.site_id].copy()
        R_now = scratch.site_xmat[wm.site_id].reshape(3, 3).copy()
        path = check_joint_limits(wm, scratch, CartesianTrajectory(p_now, R_now, p_pre, R,
                                                                   REACH_CHECK_S))
        scratch.qpos[wm.qpos_adr] = path[-1]
        check_joint_limits(wm, scratch, CartesianTrajectory(p_pre, R, p, R, REACH_CHECK_S))
    except TrajectoryLimitError:
        return False
    return True


def dreamer_grasp_goal(wm: WbcModel, data: mujoco.MjData, pose: HandPose,
                       approach_distance: float) -> DreamerGraspGoal:
    """The network's floating-hand pose as a goal for Dreamer's TCP (see module doc)."""
    site = mujoco.mj_id2name(wm.model, mujoco.mjtObj.mjOBJ_SITE, wm.site_id) or ""
    if not site.endswith("tcp"):
        raise RobotModelError(f"the network's pose is of the Meka hand's tcp site; the "
                              f"controller's hand task point is {site!r}")
    for turned, R in ((False, pose.rotation), (True, pose.rotation @ TURN_ABOUT_PALM_NORMAL)):
        p_pre = pose.position - approach_distance * R[:, 2]
        if _reachable(wm, data, p_pre, pose.position, R):
            return DreamerGraspGoal(pose.position.copy(), R, p_pre, turned, pose)
    raise TrajectoryLimitError(
        f"network pose p = {np.round(pose.position, 3).tolist()}, palm normal "
        f"{np.round(pose.rotation[:, 2], 2).tolist()} is beyond Dreamer's joint limits, "
        "also turned by π about the palm normal")
