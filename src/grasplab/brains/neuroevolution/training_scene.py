"""Training scenes: a table, a target and other objects at randomised poses (§6.1, §6.3).

§6.3: "four target objects plus a dining table", the depth sensor focusing on one
target. A `SceneLayout` is one randomisation of the objects' positions and yaw
(§6.1: "the position and orientation of the objects for each evaluation are
randomized"); `shuffle` (Fig. 8's cmd_shuffle) draws the layouts of one generation.
The objects themselves never change, so a simulator keeps one compiled world and
only moves them.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from grasplab.errors import NeatConfigError
from grasplab.tasks.scenes import WORKSPACES, table_scene
from grasplab.world.objects import get_object
from grasplab.world.scene import ObjectPlacement, SceneSpec

TARGET = "target"
# §6.3's scene: the target among a cylinder, a cube, a sphere and a mug.
DEFAULT_OTHERS = ("neat-cylinder", "neat-cube-6cm", "neat-sphere-4cm", "neat-mug")
MIN_GAP = 0.03  # m between the bounding circles of two objects, so the hand fits between
HAND = "meka-floating"


@dataclass(frozen=True)
class SceneConfig:
    """What is on the table and where objects may go."""

    target: str = "neat-cylinder"
    others: tuple[str, ...] = ()  # catalogue keys; () = only the target
    robot: str = HAND
    x_range: tuple[float, float] = WORKSPACES[HAND].x  # m, world x of object centres
    y_range: tuple[float, float] = WORKSPACES[HAND].y
    yaw_range_deg: tuple[float, float] = (0.0, 360.0)

    def __post_init__(self) -> None:
        for key in (self.target, *self.others):
            get_object(key)  # unknown object → UnknownObjectError naming it
        for name, (lo, hi) in (("x_range", self.x_range), ("y_range", self.y_range)):
            if not lo <= hi:
                raise NeatConfigError(f"scene {name} must be (low, high), got {(lo, hi)}")

    @classmethod
    def with_default_others(cls, target: str, **kwargs: object) -> SceneConfig:
        """The §6.3 scene: `target` plus the other three of cylinder, cube, sphere, mug."""
        others = tuple(o for o in DEFAULT_OTHERS if o != target)[:3]
        return cls(target=target, others=others, **kwargs)  # type: ignore[arg-type]

    @property
    def names(self) -> tuple[str, ...]:
        return (TARGET, *(f"other{i}" for i in range(len(self.others))))

    @property
    def models(self) -> tuple[str, ...]:
        return (self.target, *self.others)

    def spec(self) -> SceneSpec:
        """The scene with every object at a placeholder spot (layouts move them)."""
        placements = [ObjectPlacement(name=n, model=m, position=(0.5 + 0.2 * i, 0.5))
                      for i, (n, m) in enumerate(zip(self.names, self.models))]
        return table_scene(self.robot, placements, name=f"neat-{self.target}")


@dataclass(frozen=True)
class SceneLayout:
    """One randomised scene: each object's xy (m) and yaw (rad), the target first."""

    xy: np.ndarray  # (n_objects, 2)
    yaw: np.ndarray  # (n_objects,)
    click_seed: int  # picks the click point on the target (§6.1)
    index: int = 0
    meta: dict[str, float] = field(default_factory=dict)


def footprint_radius(model: str) -> float:
    """Radius (m) of the circle about the body origin that covers the object's footprint."""
    lo, hi = (np.asarray(b) for b in get_object(model).bounds)
    return float(np.max(np.hypot(*np.meshgrid([lo[0], hi[0]], [lo[1], hi[1]]))))


def _spread(lo_hi: tuple[float, float], fraction: float) -> tuple[float, float]:
    """The central `fraction` of a range."""
    if fraction == 1.0:
        return lo_hi  # exactly, so full-spread layouts do not depend on rounding
    centre, half = (lo_hi[0] + lo_hi[1]) / 2.0, (lo_hi[1] - lo_hi[0]) / 2.0
    return centre - fraction * half, centre + fraction * half


def random_layout(config: SceneConfig, rng: np.random.Generator, index: int = 0,
                  max_tries: int = 200, target_spread: float = 1.0) -> SceneLayout:
    """Objects at uniform random non-overlapping positions and yaws in the workspace;
    the target's centre within the central `target_spread` of each range."""
    if not 0.0 < target_spread <= 1.0:
        raise NeatConfigError(f"target_spread must be in (0, 1], got {target_spread}")
    radii = [footprint_radius(m) for m in config.models]
    target_ranges = (_spread(config.x_range, target_spread), _spread(config.y_range, target_spread))
    xy: list[np.ndarray] = []
    for k, r in enumerate(radii):
        x_range, y_range = target_ranges if k == 0 else (config.x_range, config.y_range)
        for _ in range(max_tries):
            p = np.array([rng.uniform(*x_range), rng.uniform(*y_range)])
            if all(np.linalg.norm(p - q) >= r + rq + MIN_GAP for q, rq in zip(xy, radii)):
                xy.append(p)
                break
        else:
            raise NeatConfigError(f"cannot place {len(radii)} objects apart in the workspace "
                                  f"x {config.x_range}, y {config.y_range}")
    yaw = np.radians(rng.uniform(*config.yaw_range_deg, size=len(radii)))
    return SceneLayout(xy=np.array(xy), yaw=yaw, click_seed=int(rng.integers(2**31)), index=index)


def shuffle(config: SceneConfig, seed: int, n_scenes: int, target_spread: float = 1.0) -> list[SceneLayout]:
    """Fig. 8's cmd_shuffle: the `n_scenes` layouts of one generation, from one seed."""
    rng = np.random.default_rng(seed)
    return [random_layout(config, rng, i, target_spread=target_spread) for i in range(n_scenes)]
