"""Network inputs: the down-scaled depth patch, the click and the object scale (§5.1.3, §5.2.2, §6.1).

§6.1: the 640×480 Kinect depth array is sampled to 20×15 (40×30 and 80×60 were also
tried), converted to grey intensities normalised to [0, 1]. §5.1.3: optionally only
the pixels inside a bounding box around the target are used (automatic in
simulation: a fixed-size box centred on the target's image position; in the panel a
user draws it), and the network's position output is then offset by the box's
position Δx, Δy. Fig. 6: the input also holds the click (a, b) on the target; here
its coordinates in the patch, in [0, 1]. Two object-scale inputs (the target's image
extent relative to the patch) complete the 304 inputs of a 20×15 patch.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from grasplab.errors import NeatConfigError, PerceptionError

RESOLUTIONS = ((20, 15), (40, 30), (80, 60))  # §6.1 (columns, rows)
N_EXTRA_INPUTS = 4  # click a, b; object scale width, height
CLICK_INPUTS = slice(-N_EXTRA_INPUTS, -N_EXTRA_INPUTS + 2)  # where (a, b) sit in the input vector


@dataclass(frozen=True)
class InputConfig:
    resolution: tuple[int, int] = (20, 15)  # §6.1: 20×15
    bounding_box: bool = False  # §5.1.3
    box_size: tuple[int, int] = (160, 120)  # px; §5.1.3: "all the computed bounding boxes have the same size"
    depth_range: tuple[float, float] = (0.8, 2.0)  # m mapped to [0, 1]; no return = 1 (far)
    # Without a box: X, Y relative to the clicked point (its depth pixel back-projected),
    # as the box's are relative to the box (§5.1.3). Paper 002 §6.6.3 on the real robot:
    # "The depth data at that point is used to calculate the approximate position of the
    # object to be grasped." False: X, Y span the whole workspace.
    click_origin: bool = False

    def __post_init__(self) -> None:
        if tuple(self.resolution) not in RESOLUTIONS:
            raise NeatConfigError(f"input resolution {self.resolution} is not one of §6.1's {RESOLUTIONS}")
        near, far = self.depth_range
        if not 0 <= near < far:
            raise NeatConfigError(f"input depth_range must be 0 <= near < far, got {self.depth_range}")
        if self.click_origin and self.bounding_box:
            raise NeatConfigError("click_origin is for networks without a bounding box (the box sets the origin)")
        bw, bh = self.box_size
        if bw % self.resolution[0] or bh % self.resolution[1] or bw <= 0 or bh <= 0:
            raise NeatConfigError(f"bounding box {self.box_size} px must be a positive multiple of "
                                  f"the resolution {self.resolution}")

    @property
    def n_inputs(self) -> int:
        return self.resolution[0] * self.resolution[1] + N_EXTRA_INPUTS


@dataclass(frozen=True)
class SceneObservation:
    """What Fig. 8's cmd_get_info returns for one scene, plus the target's image data
    that the click and the automatic bounding box are drawn from."""

    depth: np.ndarray  # (H, W) float32 z-depth, m, 0 = no return
    click: tuple[int, int]  # (u, v) pixel on the target (§6.1: a random target point)
    target_extent: tuple[int, int, int, int]  # u0, v0, u1, v1 of the target's pixels (inclusive)
    target_centre_px: tuple[float, float]  # the target centre projected into the image
    box: tuple[int, int, int, int]  # u0, v0, width, height of the automatic bounding box
    # world xy the X, Y outputs are relative to: with a box, where the box centre's ray
    # meets the table (Δx, Δy); without, the clicked point
    origin_xy: tuple[float, float]


def bounding_box(centre_px: tuple[float, float], image_size: tuple[int, int],
                 box_size: tuple[int, int]) -> tuple[int, int, int, int]:
    """A `box_size` box centred on `centre_px`, shifted to lie inside the image."""
    (w, h), (bw, bh) = image_size, box_size
    if bw > w or bh > h:
        raise NeatConfigError(f"bounding box {box_size} px is larger than the image {image_size}")
    u0 = int(np.clip(round(centre_px[0] - bw / 2), 0, w - bw))
    v0 = int(np.clip(round(centre_px[1] - bh / 2), 0, h - bh))
    return u0, v0, bw, bh


def depth_patch(depth: np.ndarray, region: tuple[int, int, int, int], resolution: tuple[int, int],
                depth_range: tuple[float, float]) -> np.ndarray:
    """Block-mean down-scaling of `region` (u0, v0, w, h) to `resolution`, in [0, 1]."""
    u0, v0, w, h = region
    cols, rows = resolution
    if w % cols or h % rows:
        raise NeatConfigError(f"region {w}x{h} px does not divide into {cols}x{rows} blocks")
    crop = np.asarray(depth, dtype=np.float64)[v0:v0 + h, u0:u0 + w]
    if crop.shape != (h, w):
        raise PerceptionError(f"region {region} lies outside the {depth.shape[1]}x{depth.shape[0]} depth image")
    near, far = depth_range
    grey = np.where(crop > 0, (crop - near) / (far - near), 1.0)
    grey = np.clip(grey, 0.0, 1.0)
    return grey.reshape(rows, h // rows, cols, w // cols).mean(axis=(1, 3))


def network_inputs(obs: SceneObservation, config: InputConfig) -> np.ndarray:
    """The input vector: patch (row-major), click (a, b), object scale (w, h)."""
    if not np.all(np.isfinite(obs.depth)):
        raise PerceptionError("depth image holds NaN or inf")
    height, width = obs.depth.shape
    region = obs.box if config.bounding_box else (0, 0, width, height)
    patch = depth_patch(obs.depth, region, config.resolution, config.depth_range)
    u0, v0, w, h = region
    a = np.clip((obs.click[0] - u0) / w, 0.0, 1.0)
    b = np.clip((obs.click[1] - v0) / h, 0.0, 1.0)
    eu0, ev0, eu1, ev1 = obs.target_extent
    scale_w = np.clip((eu1 - eu0 + 1) / w, 0.0, 1.0) if eu1 >= eu0 else 0.0
    scale_h = np.clip((ev1 - ev0 + 1) / h, 0.0, 1.0) if ev1 >= ev0 else 0.0
    return np.concatenate([patch.ravel(), [a, b, scale_w, scale_h]])
