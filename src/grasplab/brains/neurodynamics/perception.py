"""Perception front-end (§2.3.1): Kinect RGB-D → table plane → height and colour maps.

The paper finds the largest plane in the RGB-D cloud with PCL and takes it as the
table; here a seeded RANSAC (`grasplab.perception.plane`, bit-reproducible where
Open3D's threaded one is not) does the same on a random subsample. Every point
then gets its height above that plane and its colour (saturation, hue); binning the
points into the `TableGrid` by their projection on the plane gives, per cell, the
height and colour of the highest point (what a camera sees from above: the top surface).
A finer patch of the same maps around the attended location feeds shape classification.

Self-filtering: pixels on the robot's own links (from the camera's segmentation pass,
the simulated counterpart of rendering the robot model at its measured joint angles,
as ROS's robot_self_filter does) are left out of the maps, so the hand reaching for an
object is never taken for part of it; their points are kept apart in
`TableMaps.robot_points` so the brain knows where its body hides the scene.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy import ndimage

from grasplab.brains.neurodynamics.grid import TableGrid
from grasplab.errors import PerceptionError
from grasplab.perception.plane import ransac_plane
from grasplab.perception.pointcloud import depth_to_world_cloud
from grasplab.world.cameras import RGBDFrame

RANSAC_POINTS = 4000  # points the plane is fitted to (a subsample keeps it a few ms)
RANSAC_DISTANCE = 0.008  # m inlier band; Kinect v1 depth noise at 1 m is a few mm
RANSAC_ITERATIONS = 200
MIN_TABLE_FRACTION = 0.2  # of the subsample: fewer inliers means the table is not in view
MAX_TILT = np.radians(20.0)  # a "table" steeper than this is a wall, not the table
PATCH_CELL = 0.005  # m, shape-input patch resolution (twice the table grid's)


@dataclass
class TableMaps:
    """Per-cell maps over the table grid (nx × ny), all float32."""

    height: np.ndarray  # m above the table plane of the highest point; 0 where unseen
    saturation: np.ndarray  # HSV saturation of that point, 0..1
    hue: np.ndarray  # HSV hue of that point, 0..1 (0 where unseen)
    seen: np.ndarray  # bool: some point fell into the cell
    plane: np.ndarray  # (a, b, c, d) with a x + b y + c z + d = 0, normal up
    points: np.ndarray  # (n, 3) points above the plane band, world frame (for patches)
    point_height: np.ndarray  # (n,)
    point_saturation: np.ndarray  # (n,)
    point_hue: np.ndarray  # (n,)
    robot_points: np.ndarray  # (m, 3) world points of the robot's own pixels (self-filtered out)


def rgb_to_hue_saturation(rgb: np.ndarray, from_bytes: bool | None = None) -> tuple[np.ndarray, np.ndarray]:
    """HSV hue (0..1) and saturation (0..1) of uint8 or 0..1 RGB rows. `from_bytes`: whether
    the values are 0..255; by default, whether any exceeds 1 (a caller converting part of a
    frame decides it from the whole frame)."""
    c = np.asarray(rgb, dtype=np.float32)
    if from_bytes is None:
        from_bytes = bool(c.max(initial=0.0) > 1.0)
    if from_bytes:
        c = c / 255.0
    r, g, b = c[..., 0], c[..., 1], c[..., 2]
    # Channel max and min element-wise: the same values as a reduction over the last
    # axis of length 3, several times faster.
    mx, mn = np.maximum(np.maximum(r, g), b), np.minimum(np.minimum(r, g), b)
    delta = mx - mn
    sat = np.where(mx > 1e-6, delta / np.maximum(mx, 1e-6), 0.0)
    safe = np.maximum(delta, 1e-6)
    hue = np.where(mx == r, ((g - b) / safe) % 6.0,
                   np.where(mx == g, (b - r) / safe + 2.0, (r - g) / safe + 4.0)) / 6.0
    hue = np.where(delta > 1e-6, hue, 0.0)
    return hue.astype(np.float32), sat.astype(np.float32)


def fit_table_plane(points: np.ndarray, rng: np.random.Generator) -> np.ndarray:
    """The largest plane (seeded RANSAC + least-squares refit) as (a, b, c, d) with an
    upward unit normal."""
    if len(points) < 3 * 50:
        raise PerceptionError(f"table plane: only {len(points)} depth points in view")
    sample = points[rng.choice(len(points), size=min(RANSAC_POINTS, len(points)), replace=False)]
    fit = ransac_plane(sample, RANSAC_DISTANCE, RANSAC_ITERATIONS, rng)
    plane = fit.plane if fit.plane[2] >= 0 else -fit.plane
    if len(fit.inliers) < MIN_TABLE_FRACTION * len(sample):
        raise PerceptionError(f"table plane: largest plane holds only {len(fit.inliers)} of "
                              f"{len(sample)} points; the camera does not see the table")
    if np.arccos(min(1.0, plane[2])) > MAX_TILT:
        raise PerceptionError(f"table plane: largest plane is tilted "
                              f"{np.degrees(np.arccos(plane[2])):.0f}° from horizontal")
    return plane


class TablePerception:
    """Turns Kinect frames into `TableMaps` on `grid`."""

    def __init__(self, grid: TableGrid, seed: int = 0) -> None:
        self.grid = grid
        self.rng = np.random.default_rng(seed)

    def maps(self, frame: RGBDFrame, robot_pixels: np.ndarray | None = None) -> TableMaps:
        """Maps of `frame`; `robot_pixels` (H × W bool) marks the robot's own pixels."""
        scene_pixels = None
        robot_points = np.zeros((0, 3))
        if robot_pixels is not None:
            if robot_pixels.shape != frame.depth.shape:
                raise PerceptionError(f"robot pixel mask {robot_pixels.shape} does not match the "
                                      f"depth image {frame.depth.shape}")
            scene_pixels = ~robot_pixels
            robot_points = depth_to_world_cloud(frame.depth, frame.intrinsics, frame.world_T_camera,
                                                mask=robot_pixels).points
        cloud = depth_to_world_cloud(frame.depth, frame.intrinsics, frame.world_T_camera, rgb=frame.rgb,
                                     mask=scene_pixels)
        points = cloud.points
        plane = fit_table_plane(points, self.rng)
        height = points @ plane[:3] + plane[3]
        g = self.grid
        # Project on the plane; for a near-level table this is (to < 1 mm) world xy.
        foot = points - height[:, None] * plane[:3]
        ix, iy, inside = g.cells(foot)
        keep = inside & (height > -RANSAC_DISTANCE)
        # Colour only for the points on the grid (about a sixth of the view).
        colors = cloud.colors
        hue, sat = rgb_to_hue_saturation(colors[keep], from_bytes=bool(colors.max(initial=0) > 1))
        kept_height = height[keep]
        order = np.argsort(kept_height, kind="stable")  # ascending: the top point is written last
        flat = (ix[keep] * g.ny + iy[keep])[order]
        h_map = np.zeros(g.nx * g.ny, np.float32)
        s_map = np.zeros(g.nx * g.ny, np.float32)
        u_map = np.zeros(g.nx * g.ny, np.float32)
        seen = np.zeros(g.nx * g.ny, bool)
        h_map[flat] = np.maximum(kept_height[order], 0.0)
        s_map[flat] = sat[order]
        u_map[flat] = hue[order]
        seen[flat] = True
        above = keep & (height > RANSAC_DISTANCE)
        above_kept = kept_height > RANSAC_DISTANCE  # `above` among the kept points
        shape = (g.nx, g.ny)
        return TableMaps(h_map.reshape(shape), s_map.reshape(shape), u_map.reshape(shape),
                         seen.reshape(shape), plane, foot[above], height[above].astype(np.float32),
                         sat[above_kept], hue[above_kept], robot_points)


def top_patch(maps: TableMaps, center_xy: np.ndarray, size: int, cue_hue: float | None,
              hue_tolerance: float = 0.08) -> np.ndarray:
    """A size × size patch at PATCH_CELL resolution centred on `center_xy`: the largest
    saturation per cell among points above the table, restricted to the cued hue if one
    is set (the object's blue top face: the base shape the templates match, §2.3.2)."""
    p = maps.points
    rel = (p[:, :2] - center_xy[None, :]) / PATCH_CELL + size / 2.0
    ix, iy = np.floor(rel[:, 0]).astype(np.int64), np.floor(rel[:, 1]).astype(np.int64)
    ok = (ix >= 0) & (ix < size) & (iy >= 0) & (iy < size)
    value = maps.point_saturation.copy()
    if cue_hue is not None:
        d = np.abs(maps.point_hue - cue_hue)
        value = value * (np.minimum(d, 1.0 - d) < hue_tolerance)
    patch = np.zeros(size * size, np.float32)
    np.maximum.at(patch, ix[ok] * size + iy[ok], value[ok])
    return _central_blob(patch.reshape(size, size))


def _central_blob(patch: np.ndarray) -> np.ndarray:
    """Only the connected top face nearest the window's centre: a neighbouring object's
    top reaching into the window corner is not part of the attended shape."""
    labels, n = ndimage.label(patch > 0.0)
    if n <= 1:
        return patch
    cells = np.argwhere(labels > 0)
    centre = (np.array(patch.shape) - 1) / 2.0
    nearest = labels[tuple(cells[np.argmin(np.sum((cells - centre) ** 2, axis=1))])]
    return np.where(labels == nearest, patch, 0.0).astype(np.float32)
