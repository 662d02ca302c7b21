"""A trained NEAT network as the imprecise-computation grasp's pose source (paper 002 §2.3, §5.3).

Mandatory part: the network's coarse 7-D pose from its 20×15 depth input ("rough
estimate of location from low-resolution images produces in time", §5.3), made a goal
for Dreamer's TCP by `network_grasp.dreamer_grasp_goal` (the pose, or the pose turned by
π about the palm normal, whichever the arm reaches); `grasp_task` adds its reach check.

Optional part: local search on the GraspIt!-style grasp quality (§2.4, §5.1.2). The
coarse pose is evaluated first, then seeded perturbations of the best pose so far, each
reach-checked on Dreamer before it is simulated with the neuroevolution package's grasp
evaluation of the floating Meka hand (place, approach to contact, close, epsilon). Only a
strictly better epsilon replaces the best, and every increment yields the best so far, so
the quality never decreases with the budget and the runtime's worker meets its stop flag
after every simulated grasp. The perturbations come from a fresh generator of the same
seed on every run, so on one scene a longer budget sees a superset of a shorter one's
candidates.

Sensing is not part of the computation: the Kinect is rendered and the network's input
observation (click, target extent, automatic bounding box; `simulator.observe`) taken when
the source is built, before any clock starts. The mandatory part's quality is GraspIt!'s
"no grasp" value −1: the network's pose is not yet measured.
"""

from __future__ import annotations

import threading
from collections.abc import Iterator
from dataclasses import dataclass

import numpy as np

from grasplab.brains.neuroevolution.grasp_evaluation import GraspEvaluator
from grasplab.brains.neuroevolution.hand_pose import HandPose
from grasplab.brains.neuroevolution.inputs import SceneObservation, network_inputs
from grasplab.brains.neuroevolution.network import GraspNetwork
from grasplab.brains.neuroevolution.simulator import observe
from grasplab.brains.neuroevolution.training_scene import SceneConfig, SceneLayout
from grasplab.control.wbc.model import WbcModel
from grasplab.errors import (
    InvalidValueError,
    PoseOutOfWorkspaceError,
    SimulationDivergedError,
    TrajectoryLimitError,
)
from grasplab.geometry import axis_angle_to_quat, mat_to_quat, quat_to_mat
from grasplab.realtime.grasp_pose import GraspObservation, reach_check
from grasplab.realtime.network_grasp import KINECT, dreamer_grasp_goal
from grasplab.world.cameras import RGBDCamera
from grasplab.world.sim import World

UNMEASURED_QUALITY = -1.0  # GraspIt!'s epsilon when not in force closure


@dataclass(frozen=True)
class LocalSearchConfig:
    position_sigma_m: float = 0.01  # per axis, around the best pose so far
    rotation_sigma_deg: float = 8.0  # per axis of a random rotation vector
    max_evaluations: int = 200  # the optional part is exhausted after this many candidates
    approach_distance: float = 0.10  # m, the pre-grasp of the coarse pose's reach check
    seed: int = 0

    def __post_init__(self) -> None:
        if not (self.position_sigma_m >= 0 and self.rotation_sigma_deg >= 0):
            raise InvalidValueError("local search sigmas must be ≥ 0, got "
                                    f"{self.position_sigma_m!r}, {self.rotation_sigma_deg!r}")
        if not (isinstance(self.max_evaluations, int) and self.max_evaluations >= 0):
            raise InvalidValueError(f"max_evaluations must be an integer ≥ 0, got {self.max_evaluations!r}")
        if not self.approach_distance > 0:
            raise InvalidValueError(f"approach_distance must be > 0, got {self.approach_distance!r}")


Estimate = tuple[np.ndarray, np.ndarray, np.ndarray, float]  # p, R, object_p, quality


class NetworkPoseSource:
    """`GraspPoseSource` of a NEAT `GraspNetwork` on Dreamer, refined by local search."""

    def __init__(self, network: GraspNetwork, network_obs: SceneObservation, wm: WbcModel,
                 world: World, evaluator: GraspEvaluator, layout: SceneLayout,
                 search: LocalSearchConfig | None = None, name: str = "network") -> None:
        self.network = network
        self.network_obs = network_obs
        self.wm = wm
        self.world = world
        self.evaluator = evaluator
        self.layout = layout
        self.search = search or LocalSearchConfig()
        self.name = name
        # One evaluator world: an increment cut by a deadline still finishes in the
        # background, and the next run's worker must not simulate in it meanwhile.
        self._evaluating = threading.Lock()

    @classmethod
    def sense(cls, world: World, network: GraspNetwork, target: str, click_seed: int,
              search: LocalSearchConfig | None = None, name: str = "network") -> NetworkPoseSource:
        """Render the Kinect in Dreamer's `world` and set up the floating-hand evaluator
        with the target at its place and yaw there (the network's training scene, target only)."""
        handle = world.object(target)
        with RGBDCamera(world.model, world.data, KINECT, shadows=False) as camera:
            network_obs = observe(world, camera, handle.body_id, click_seed, network.input_config)
        p, q = world.object_pose(target)
        R = quat_to_mat(q)
        layout = SceneLayout(xy=np.array([p[:2]]), yaw=np.array([np.arctan2(R[1, 0], R[0, 0])]),
                             click_seed=click_seed)
        evaluator = GraspEvaluator(SceneConfig(target=handle.model.name))
        return cls(network, network_obs, WbcModel.dreamer(world.model), world, evaluator, layout,
                   search, name)

    def network_pose(self) -> HandPose:
        """The network's 7-D output for the sensed input (floating hand's TCP pose)."""
        return self.network.pose(network_inputs(self.network_obs, self.network.input_config),
                                 self.network_obs.origin_xy)

    def _object_p(self, obs: GraspObservation) -> np.ndarray:
        # Where the network was told to look: the bounding box's table point (Δx, Δy).
        return np.array([*self.network_obs.origin_xy, obs.table_z])

    def coarse(self, obs: GraspObservation) -> Estimate:
        pose = self.network_pose()
        try:
            goal = dreamer_grasp_goal(self.wm, self.world.data, pose, self.search.approach_distance)
            p, R = goal.p, goal.R
        except TrajectoryLimitError:  # grasp_task's reach check marks it unreachable
            p, R = pose.position.copy(), pose.rotation
        return p, R, self._object_p(obs), UNMEASURED_QUALITY

    def _epsilon(self, p: np.ndarray, R: np.ndarray) -> float | None:
        """Simulated grasp quality at (p, R); None when the floating hand cannot take it."""
        with self._evaluating:
            try:
                outcome = self.evaluator.evaluate(self.layout, HandPose.from_quaternion(p, mat_to_quat(R)))
            except (PoseOutOfWorkspaceError, SimulationDivergedError):
                return None
        return outcome.epsilon

    def _perturbed(self, rng: np.random.Generator, p: np.ndarray, R: np.ndarray
                   ) -> tuple[np.ndarray, np.ndarray]:
        s = self.search
        rotvec = rng.normal(0.0, np.radians(s.rotation_sigma_deg), 3)
        angle = float(np.linalg.norm(rotvec))
        turn = quat_to_mat(axis_angle_to_quat(rotvec / angle, angle)) if angle > 1e-12 else np.eye(3)
        return p + rng.normal(0.0, s.position_sigma_m, 3), R @ turn  # turned in the TCP frame

    def refinements(self, obs: GraspObservation) -> Iterator[Estimate]:
        p, R, object_p, _ = self.coarse(obs)  # the interface hands over only `obs` (≈ 15 ms again)
        epsilon = self._epsilon(p, R)
        best = (p, R, UNMEASURED_QUALITY if epsilon is None else max(epsilon, UNMEASURED_QUALITY))
        yield best[0], best[1], object_p, best[2]
        rng = np.random.default_rng(self.search.seed)
        for _ in range(self.search.max_evaluations):
            p_new, R_new = self._perturbed(rng, best[0], best[1])
            if reach_check(self.wm, self.world.data, p_new, R_new):
                epsilon = self._epsilon(p_new, R_new)
                if epsilon is not None and epsilon > best[2]:
                    best = (p_new, R_new, epsilon)
            yield best[0], best[1], object_p, best[2]
