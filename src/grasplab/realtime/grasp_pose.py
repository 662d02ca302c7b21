"""The grasp as an imprecise computation (paper 002 §5.3): a pluggable pose source.

Mandatory: a coarse grasp pose from the pose source (the NEAT network's 7-D output
in the paper: "rough estimate of location from low-resolution images produces in
time") and a reach check (the body can get there within its joint limits).
Optional: the source's refinements ("accurate location from high-resolution images
takes longer time"), each reach-checked too.

`GraspPoseSource` is the interface the neuroevolution brain's network plugs into
(`grasplab.realtime.network_pose_source.NetworkPoseSource`). `DepthCentroidStandIn` is
the other source: it is NOT the paper's network but the privileged grasp planner (grasplab.brains.grasp_planning) fed with an
object position measured from the Kinect depth image — a 20×15 patch around the
supervisor's click (the network's input size, §5.2.2) for the coarse pose, then the
same window at 2× and 4× the resolution, then the object's top face only (the
catalogue model's known height removes the bias of side-wall pixels).
"""

from __future__ import annotations

from collections.abc import Iterator
from dataclasses import dataclass
from typing import Protocol

import mujoco
import numpy as np

from grasplab.brains.grasp_planning import parallel_gripper_grasp
from grasplab.control.wbc.model import WbcModel
from grasplab.errors import PerceptionError, TrajectoryLimitError
from grasplab.perception.pointcloud import CAMERA_T_OPTICAL
from grasplab.realtime.anytime import AnytimeTask, Candidate
from grasplab.realtime.trajectory import CartesianTrajectory, check_joint_limits
from grasplab.world.cameras import RGBDFrame
from grasplab.world.objects import ObjectModel

PATCH_SHAPE = (15, 20)  # rows, columns: the network's depth input (§5.2.2)
WINDOW_PX = (120, 160)  # rows, columns of the image window around the click


@dataclass(frozen=True)
class GraspObservation:
    """What the supervisor's side has when the grasp is requested."""

    frame: RGBDFrame  # Kinect depth
    click: tuple[int, int]  # (row, column) the supervisor clicked on the object
    object_model: ObjectModel  # the clicked object's catalogue entry
    table_z: float


@dataclass(frozen=True)
class GraspPose:
    p: np.ndarray  # world_p_tcp at the grasp
    R: np.ndarray  # world_R_tcp
    object_p: np.ndarray  # the object position it was planned for
    reachable: bool


class GraspPoseSource(Protocol):
    """Where a grasp pose comes from (the NEAT network plugs in here)."""

    name: str

    def coarse(self, obs: GraspObservation) -> tuple[np.ndarray, np.ndarray, np.ndarray, float]:
        """(p, R, object_p, quality) fast enough for the mandatory part."""
        ...

    def refinements(self, obs: GraspObservation) -> Iterator[tuple[np.ndarray, np.ndarray, np.ndarray, float]]:
        """Better (p, R, object_p, quality), one per increment, until exhausted."""
        ...


class DepthCentroidStandIn:
    """Stand-in pose source: depth-measured object position → privileged grasp planner."""

    name = "stand-in:depth-centroid+grasp-planner"

    def __init__(self, R_current: np.ndarray) -> None:
        self.R_current = R_current

    def _points(self, obs: GraspObservation, stride: int) -> np.ndarray:
        """World points of the object near the click, from every `stride`-th pixel of the
        window: above the table, below the object's known top and within its radius of
        the clicked surface point (the arm, also in view, is neither)."""
        frame = obs.frame
        h, w = WINDOW_PX
        r0 = int(np.clip(obs.click[0] - h // 2, 0, frame.depth.shape[0] - h))
        c0 = int(np.clip(obs.click[1] - w // 2, 0, frame.depth.shape[1] - w))
        rows, cols = np.mgrid[r0:r0 + h:stride, c0:c0 + w:stride]
        rows = np.append(rows.ravel(), obs.click[0])  # the clicked pixel last
        cols = np.append(cols.ravel(), obs.click[1])
        z = frame.depth[rows, cols].astype(float)
        if z[-1] <= 0:
            raise PerceptionError(f"{self.name}: no depth at the clicked pixel {obs.click}")
        k = frame.intrinsics
        optical = np.column_stack([(cols - k.cx) / k.fx * z, (rows - k.cy) / k.fy * z, z,
                                   np.ones(len(z))])
        world = (frame.world_T_camera @ CAMERA_T_OPTICAL @ optical.T).T[:, :3]
        clicked, world, z = world[-1], world[:-1], z[:-1]
        model = obs.object_model
        keep = ((z > 0) & (world[:, 2] > obs.table_z + 0.01)
                & (world[:, 2] < obs.table_z + model.height + 0.02)
                & (np.linalg.norm(world[:, :2] - clicked[:2], axis=1) < 1.5 * model.max_radius + 0.01))
        return world[keep]

    def _pose(self, obs: GraspObservation, points: np.ndarray, stage: str
              ) -> tuple[np.ndarray, np.ndarray, np.ndarray, float]:
        if len(points) == 0:
            raise PerceptionError(f"{self.name}: no object pixels near click {obs.click} ({stage})")
        model = obs.object_model
        p_obj = np.array([*points[:, :2].mean(axis=0), obs.table_z + model.bottom_offset])
        plan = parallel_gripper_grasp(model, p_obj, np.array([1.0, 0, 0, 0]), obs.table_z,
                                      self.R_current)
        return plan.world_p_grasp, plan.world_R_grasp, p_obj, float(len(points))

    def coarse(self, obs: GraspObservation) -> tuple[np.ndarray, np.ndarray, np.ndarray, float]:
        stride = WINDOW_PX[0] // PATCH_SHAPE[0]
        p, R, p_obj, n = self._pose(obs, self._points(obs, stride), "coarse 20×15")
        return p, R, p_obj, 1.0 - 1.0 / np.sqrt(1.0 + n)

    def refinements(self, obs: GraspObservation) -> Iterator[tuple[np.ndarray, np.ndarray, np.ndarray, float]]:
        base = WINDOW_PX[0] // PATCH_SHAPE[0]
        for stride in (base // 2, base // 4):  # 40×30, 80×60 pixels
            p, R, p_obj, n = self._pose(obs, self._points(obs, stride), f"stride {stride}")
            yield p, R, p_obj, 1.0 - 1.0 / np.sqrt(1.0 + n)
        points = self._points(obs, 1)
        top = obs.table_z + obs.object_model.height
        face = points[points[:, 2] > top - 0.006]  # the top face: no side-wall bias
        p, R, p_obj, _ = self._pose(obs, face if len(face) else points, "top face")
        yield p, R, p_obj, 2.0  # above any centroid's score: shape-aware beats more pixels


def reach_check(wm: WbcModel, data: mujoco.MjData, p: np.ndarray, R: np.ndarray) -> bool:
    """Can the body put the hand at (p, R) within its joint limits (a 1 s path from now)?"""
    p_now = data.site_xpos[wm.site_id].copy()
    R_now = data.site_xmat[wm.site_id].reshape(3, 3).copy()
    try:
        check_joint_limits(wm, data, CartesianTrajectory(p_now, R_now, p, R, 1.0), n_waypoints=2)
    except TrajectoryLimitError:
        return False
    return True


def grasp_task(source: GraspPoseSource, obs: GraspObservation, wm: WbcModel, data: mujoco.MjData,
               mandatory_wcet_s: float) -> AnytimeTask[GraspPose]:
    """The grasp as mandatory (coarse pose + reach check) and optional (refinements) parts.

    An unreachable pose scores below every reachable one, so the runtime prefers any
    reachable refinement to the coarse pose."""

    def candidate(stage: str, p: np.ndarray, R: np.ndarray, p_obj: np.ndarray,
                  quality: float) -> Candidate[GraspPose]:
        ok = reach_check(wm, data, p, R)
        return Candidate(GraspPose(p, R, p_obj, ok), quality if ok else quality - 10.0, stage)

    def mandatory() -> Candidate[GraspPose]:
        return candidate("mandatory:coarse", *source.coarse(obs))

    def optional(first: Candidate[GraspPose]) -> Iterator[Candidate[GraspPose]]:
        for i, estimate in enumerate(source.refinements(obs)):
            yield candidate(f"optional:{i + 1}", *estimate)

    return AnytimeTask(mandatory, optional, mandatory_wcet_s)
