"""Network outputs → a 7-D hand pose (§5.2.2, Fig. 6; §5.1.3 for the box offset).

Seven sigmoid outputs o ∈ [0, 1]: hand position (X, Y, Z), rotation axis (x, y, z)
and angle r. Position: X, Y span the workspace (margin added), Z spans the space
above the table; with a bounding box, X, Y span a square of half side
`box_half_extent` around the box's table point (Δx, Δy), the §5.1.3 offset. Axis:
2o − 1 per component, normalised; angle: r = π·o. The orientation is the TCP's in
the world frame (an identity rotation has the palm facing up).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from grasplab.brains.neuroevolution.hand_pose import HandPose
from grasplab.errors import NeatConfigError, PoseOutOfWorkspaceError

N_OUTPUTS = 7  # §5.2.2
_DEGENERATE_AXIS = 1e-6  # below this the rotation is taken as the identity


@dataclass(frozen=True)
class OutputConfig:
    x_range: tuple[float, float] = (0.30, 0.70)  # m, world x (the workspace ± 5 cm)
    y_range: tuple[float, float] = (-0.30, 0.30)  # m, world y
    z_range: tuple[float, float] = (0.75, 1.05)  # m, table top to 30 cm above it
    box_half_extent: float = 0.08  # m around the bounding box's table point

    def __post_init__(self) -> None:
        for name in ("x_range", "y_range", "z_range"):
            lo, hi = getattr(self, name)
            if not (math.isfinite(lo) and math.isfinite(hi) and lo < hi):
                raise NeatConfigError(f"output {name} must be finite (low, high), got {(lo, hi)}")
        if not self.box_half_extent > 0:
            raise NeatConfigError(f"output box_half_extent must be > 0, got {self.box_half_extent}")


def outputs_to_pose(outputs: np.ndarray, config: OutputConfig,
                    origin_xy: tuple[float, float] | None = None) -> HandPose:
    """Map 7 outputs in [0, 1] to a `HandPose` (box offset applied when given)."""
    o = np.asarray(outputs, dtype=float)
    if o.shape != (N_OUTPUTS,):
        raise PoseOutOfWorkspaceError(f"network gave {o.size} outputs, need {N_OUTPUTS}")
    if not np.all(np.isfinite(o)):
        raise PoseOutOfWorkspaceError(f"network output holds NaN or inf: {o.tolist()}")
    o = np.clip(o, 0.0, 1.0)
    if origin_xy is None:
        x = config.x_range[0] + o[0] * (config.x_range[1] - config.x_range[0])
        y = config.y_range[0] + o[1] * (config.y_range[1] - config.y_range[0])
    else:
        x = origin_xy[0] + (2.0 * o[0] - 1.0) * config.box_half_extent
        y = origin_xy[1] + (2.0 * o[1] - 1.0) * config.box_half_extent
    z = config.z_range[0] + o[2] * (config.z_range[1] - config.z_range[0])
    axis = 2.0 * o[3:6] - 1.0
    angle = math.pi * o[6]
    if np.linalg.norm(axis) < _DEGENERATE_AXIS:
        axis, angle = np.array([0.0, 0.0, 1.0]), 0.0
    return HandPose(np.array([x, y, z]), axis / np.linalg.norm(axis), float(angle))
