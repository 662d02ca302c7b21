"""Shape classification with concurrent pose estimation (§2.3.2, Fig. 4, Fig. 6).

After Faubel & Schöner (2009), simplified as in the paper: single-peak pose fields for
translation (2-D), rotation (1-D, cyclic over 180°) and scaling (1-D), and one decision
node per shape template competing through one shared inhibitory node that slows the
decision down so several candidates can build up first.

Each field step (`ShapePoseLoop.inputs`):

* top-down: the templates weighted by the shape nodes' outputs, in the pose the
  rotation and scale fields currently represent (their normalised outputs), form the
  expected image; its cross-correlation with the input patch over shifts drives the
  translation field;
* bottom-up: the input shifted by the translation estimate is matched (normalised
  cross-correlation) with every template at every rotation and scale — the cascade
  translation → rotation → scaling collapsed into one bank lookup; the match profile
  weighted by the other estimates and the shape weights drives each pose field, and
  the match weighted by all pose estimates drives each shape node.

Before any peak exists the weights are uniform: the expected image is the homogeneous
mixture of all shapes in all poses, which, centred, already cues translation (§3.2).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.ndimage import shift as image_shift
from scipy.signal import fftconvolve

from grasplab.brains.neurodynamics.templates import (
    N_ROTATIONS,
    PATCH_SIZE,
    SHAPES,
    TemplateBank,
)
from grasplab.dft import (
    Architecture,
    ArrayInput,
    Boost,
    Dimension,
    Field,
    Node,
    PeakDetector,
    gaussian_kernel,
)

SHIFT_RANGE = 6  # cells of the patch (±3 cm): the attention blob centres the input to ~1 cm
EPS = 1e-3  # weight of a pose or shape that has no activation yet (uniform start)


@dataclass(frozen=True)
class ShapePoseParameters:
    pose_gain: float = 4.0  # normalised match profile 0..1 → pose-field input (sub-threshold alone)
    shape_gain: float = 40.0  # match advantage over the mean → shape-node input …
    shape_input_limit: float = 3.5  # … clipped so that no shape node turns on without the boost
    shape_tau: float = 0.3  # s: the shape nodes are slower than the pose fields (§3.2)
    shape_self: float = 3.5  # self-excitation of a shape node: a decision survives brief mismatches
    shape_competition: float = -3.5  # direct mutual inhibition among the shape nodes
    shape_to_inhibitor: float = 2.0
    inhibitor_to_shape: float = -2.0  # the single inhibitory node that slows the decision (§2.3.2)
    estimate_boost: float = 3.5  # estimation boost into the pose fields and shape nodes


def add_shape_pose(arch: Architecture, p: ShapePoseParameters = ShapePoseParameters()) -> None:
    n_shift = 2 * SHIFT_RANGE + 1
    tx, ty = Dimension("tx", n_shift), Dimension("ty", n_shift)
    rot = Dimension("rot", N_ROTATIONS, cyclic=True)
    scale = Dimension("scale", 9)
    arch.add(Boost("shape/estimate_task", 0.0))
    arch.add(Node("shape/estimate", h=-1.5, self_excitation=1.0))
    arch.connect("shape/estimate_task", "shape/estimate")
    # Global inhibition sets the single-peak regime; the rotation field needs the most:
    # a square's input has equal twin peaks 90° apart.
    for name, dims, width, inhibition in (("translation", (tx, ty), 1.0, 0.3), ("rotation", (rot,), 1.5, 0.8),
                                          ("scale", (scale,), 1.0, 0.3)):
        arch.add(ArrayInput(f"shape/{name}_input", dims))
        arch.add(Field(f"shape/{name}", dims, h=-5.0,
                       kernel=gaussian_kernel(1.0, width, global_inhibition=inhibition)))
        arch.connect(f"shape/{name}_input", f"shape/{name}", gain=p.pose_gain)
        arch.connect("shape/estimate", f"shape/{name}", gain=p.estimate_boost, project="expand")
        arch.add(PeakDetector(f"shape/{name}_peak", dims))
        arch.connect(f"shape/{name}", f"shape/{name}_peak")
    arch.add(Node("shape/inhibitor", h=-0.5, tau=0.1))
    for s in SHAPES:
        arch.add(Boost(f"shape/{s}_input", 0.0))
        arch.add(Node(f"shape/{s}", h=-5.0, tau=p.shape_tau, self_excitation=p.shape_self))
        arch.connect(f"shape/{s}_input", f"shape/{s}")
        arch.connect("shape/estimate", f"shape/{s}", gain=p.estimate_boost)
        arch.connect(f"shape/{s}", "shape/inhibitor", gain=p.shape_to_inhibitor)
        arch.connect("shape/inhibitor", f"shape/{s}", gain=p.inhibitor_to_shape)
    for s in SHAPES:
        for other in SHAPES:
            if other != s:
                arch.connect(f"shape/{other}", f"shape/{s}", gain=p.shape_competition)


def _weights(out: np.ndarray) -> np.ndarray:
    w = out.astype(np.float64) + EPS
    return w / w.sum()


def _profile(values: np.ndarray) -> np.ndarray:
    """A match profile scaled to 0..1 over its range (the contrast the field sees)."""
    lo, hi = float(values.min()), float(values.max())
    return ((values - lo) / max(hi - lo, 1e-6)).astype(np.float32)


@dataclass
class PoseEstimate:
    shape: str
    shape_activations: np.ndarray  # the shape nodes' activations
    shift_cells: np.ndarray  # (2,) patch cells, object centre relative to the patch centre
    angle: float  # rad in [0, π)
    scale: float
    match: float  # normalised cross-correlation of input and chosen template, 0..1


class ShapePoseLoop:
    """The image couplings of the estimation fields (numpy, recomputed every step)."""

    def __init__(self, p: ShapePoseParameters = ShapePoseParameters()) -> None:
        self.p = p
        self.bank = TemplateBank.build()
        n_s, n_r, n_c, n = self.bank.images.shape
        self._flat = self.bank.images.reshape(n_s * n_r * n_c, n)
        self.patch = np.zeros((PATCH_SIZE, PATCH_SIZE), np.float32)
        self.match = np.zeros((n_s, n_r, n_c), np.float32)
        self.expected = np.zeros((PATCH_SIZE, PATCH_SIZE), np.float32)
        self.centred = np.zeros_like(self.patch)

    def set_patch(self, patch: np.ndarray) -> None:
        self.patch = patch.astype(np.float32)

    def inputs(self, shape_out: np.ndarray, translation_out: np.ndarray, rotation_out: np.ndarray,
               scale_out: np.ndarray) -> dict[str, np.ndarray | float]:
        w_s, w_r, w_c = _weights(shape_out), _weights(rotation_out), _weights(scale_out)
        n_s, n_r, n_c = self.match.shape
        # Top-down expected image → translation input.
        weights = (w_s[:, None, None] * w_r[None, :, None] * w_c[None, None, :]).astype(np.float32)
        self.expected = (weights.ravel() @ self._flat).reshape(PATCH_SIZE, PATCH_SIZE)
        corr = fftconvolve(self.patch, self.expected[::-1, ::-1], mode="same")
        mid = PATCH_SIZE // 2
        window = corr[mid - SHIFT_RANGE:mid + SHIFT_RANGE + 1, mid - SHIFT_RANGE:mid + SHIFT_RANGE + 1]
        # Bottom-up: centre the input by the translation estimate, match every template.
        shift = self.shift_estimate(translation_out)
        self.centred = image_shift(self.patch, -shift, order=1, mode="constant").astype(np.float32)
        norm = float(np.linalg.norm(self.centred))
        if norm > 1e-6:
            self.match = (self._flat @ (self.centred.ravel() / norm)).reshape(n_s, n_r, n_c)
        else:
            self.match[:] = 0.0
        m = self.match
        rotation = np.einsum("s,src,c->r", w_s, m, w_c)
        scale = np.einsum("s,src,r->c", w_s, m, w_r)
        shape = np.einsum("src,r,c->s", m, w_r, w_c)
        result: dict[str, np.ndarray | float] = {
            "shape/translation_input": _profile(window) if norm > 1e-6 else np.zeros_like(window, np.float32),
            "shape/rotation_input": _profile(rotation) if norm > 1e-6 else np.zeros(n_r, np.float32),
            "shape/scale_input": _profile(scale) if norm > 1e-6 else np.zeros(n_c, np.float32),
        }
        advantage = np.clip((shape - shape.mean()) * self.p.shape_gain, -self.p.shape_input_limit,
                            self.p.shape_input_limit)
        # Two good matches both saturate the clipped advantage (a 7 cm circle matches a
        # 6.3 cm square almost as well as the circle): each node also loses what it
        # trails the best rival by, so the better match keeps the larger input.
        rival = np.array([np.max(np.delete(shape, i)) for i in range(len(shape))])
        advantage = advantage + self.p.shape_gain * np.minimum(0.0, shape - rival)
        for s, a in zip(SHAPES, advantage):
            result[f"shape/{s}_input"] = float(a)
        return result

    @staticmethod
    def shift_estimate(translation_out: np.ndarray) -> np.ndarray:
        w = translation_out.astype(np.float64)
        if w.sum() < 1e-3:
            return np.zeros(2)
        idx = np.indices(w.shape).reshape(2, -1) - SHIFT_RANGE
        return (idx @ w.ravel()) / w.sum()

    def estimate(self, shape_activation: np.ndarray, translation_out: np.ndarray, rotation_activation: np.ndarray,
                 scale_activation: np.ndarray) -> PoseEstimate:
        """The current read-out: the most active shape node, peak positions of the pose
        fields (from activations, whose maximum is sharp where the saturated output is flat)."""
        i = int(np.argmax(shape_activation))
        r = _circular_peak(rotation_activation, N_ROTATIONS)
        c = int(np.argmax(scale_activation))
        k = round(r) % N_ROTATIONS
        return PoseEstimate(SHAPES[i], shape_activation.copy(), self.shift_estimate(translation_out),
                            float(r * np.pi / N_ROTATIONS), float(self.bank.scales[c]),
                            float(self.match[i, k, c]))


def _circular_peak(activation: np.ndarray, n: int, half_window: int = 2) -> float:
    """Peak position (fractional index) of a cyclic field: the centroid of the positive
    activation within ±half_window of the maximum (a square's 90° twin is ignored)."""
    k = int(np.argmax(activation))
    offsets = np.arange(-half_window, half_window + 1)
    w = np.maximum(activation[(k + offsets) % n].astype(np.float64) - activation.min(), 0.0)
    if w.sum() < 1e-6:
        return float(k)
    return float((k + offsets @ w / w.sum()) % n)
