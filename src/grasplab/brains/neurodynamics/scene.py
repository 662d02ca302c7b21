"""Scene representation (§2.3.1, §3.1, Fig. 3): salience, attention, height, memory, cue.

Fields over the table grid (x, y) and height (h):

* ``scene/colour``: colour-salience space field, multi-peak (local excitation and
  inhibition, no global inhibition): a self-stabilised peak wherever the sigmoided
  saturation (boosted at the cued hue) passes threshold.
* ``scene/attention``: single peak (strong global inhibition): selective attention.
* ``scene/height``: 1-D height field fed by the height map masked by attention.
* ``scene/space_height``: 3-D multi-peak working memory binding location to height.
* ``scene/height_query``: 3-D single peak; space-height memory ∩ attention cylinder.
* ``scene/space_memory``: multi-peak sustained memory of attended places; inhibits
  attention (inhibition of return).
* ``scene/memory_cos``: CoS of memory formation (peak in the height query while
  exploring) → inhibits attention, which releases the next shift of attention.
* ``scene/explore`` and ``scene/cue``: process nodes; the cue node's onset gives a
  short burst of inhibition to attention (``scene/cue_reset``) and switches memory
  CoS off (query mode keeps attention on the cued object).

The couplings that read the maps through the attention window (height histogram,
cue-weighted colour) are computed in `SceneInputs` from the current outputs.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from grasplab.brains.neurodynamics.grid import TableGrid
from grasplab.brains.neurodynamics.perception import TableMaps
from grasplab.dft import (
    Architecture,
    ArrayInput,
    Boost,
    ComponentProduct,
    Dimension,
    Field,
    Node,
    PeakDetector,
    gaussian_kernel,
    mexican_hat,
)

SATURATION_THRESHOLD = 0.35  # sigmoid centre on the saturation map (table ≈ 0.07, blue top ≈ 0.9)
SATURATION_SLOPE = 25.0  # 1/saturation
MIN_OBJECT_HEIGHT = 0.02  # m: lower cells are the table (Petsch & Burschka's height test)


@dataclass(frozen=True)
class SceneParameters:
    colour_gain: float = 6.0  # input 0..1 → activation; detection needs > |h| = 5 (§2.1)
    cue_gain: float = 4.0  # extra drive at the cued hue (§3.1: the cue "amplifies the specified colour")
    attention_gain: float = 6.5  # colour-field output → attention
    attention_inhibition: float = 0.5  # global inhibition (paper: 0.01 … 0.5), single-peak regime
    memory_to_attention: float = -2.5  # inhibition of return
    cos_to_attention: float = -12.0  # CoS of memory formation → attention (reverse detection)
    reset_to_attention: float = -12.0  # cue burst (§3.1)
    height_gain: float = 0.5  # per attended cell of a height bin
    height_boost: float = 3.0  # attention peak detector → height field
    space_height_gain: float = 3.0  # attention cylinder and height slice into the 3-D memory
    query_gain: float = 3.0
    hue_tolerance: float = 0.08  # hue distance that counts as the cued colour
    spatial_cue_width: float = 0.04  # m, σ of a spatial cue's window (objects here stand ≥ 10 cm apart)


def add_scene(arch: Architecture, grid: TableGrid, p: SceneParameters = SceneParameters()) -> None:
    x, y, h = Dimension("x", grid.nx), Dimension("y", grid.ny), Dimension("h", grid.n_height)
    space, space3 = (x, y), (x, y, h)
    arch.add(ArrayInput("scene/colour_input", space))
    arch.add(ArrayInput("scene/height_input", (h,)))
    arch.add(Boost("scene/cue_reset", 0.0))
    arch.add(Field("scene/colour", space, h=-5.0, kernel=mexican_hat(1.0, 1.5, 0.3, 4.0)))
    arch.add(Field("scene/attention", space, h=-5.0, noise=0.2,
                   kernel=gaussian_kernel(1.0, 2.0, global_inhibition=p.attention_inhibition)))
    arch.add(Field("scene/space_memory", space, h=-5.0, kernel=mexican_hat(2.5, 1.5, 0.5, 4.0)))
    # Weak excitation: with the attention boost alone (no height input) the peak decays, so
    # a height is never carried over from the previous object into the next binding.
    arch.add(Field("scene/height", (h,), h=-5.0, kernel=gaussian_kernel(0.5, 1.5, global_inhibition=0.5)))
    arch.add(Field("scene/space_height", space3, h=-5.0, kernel=mexican_hat(2.0, 1.2, 0.3, 3.0)))
    # Weak excitation: the query peak must fall when attention moves on (not a memory).
    arch.add(Field("scene/height_query", space3, h=-5.0,
                   kernel=gaussian_kernel(0.1, 1.5, global_inhibition=0.002)))
    arch.add(PeakDetector("scene/attention_peak", space, gain=1.0))
    arch.add(PeakDetector("scene/query_peak", space3, gain=1.0))
    # Exploration runs unless a cue is given; memory CoS needs both a query peak and it.
    arch.add(Node("scene/explore", h=-1.5, self_excitation=0.0))
    arch.add(Boost("scene/explore_task", 2.5))
    arch.add(Boost("scene/cue_task", 0.0))
    arch.add(Node("scene/cue", h=-1.5, self_excitation=2.0))
    arch.add(Node("scene/memory_cos", h=-2.5, self_excitation=1.0))

    arch.connect("scene/colour_input", "scene/colour", gain=p.colour_gain)
    arch.connect("scene/colour", "scene/attention", gain=p.attention_gain)
    # Inhibition of return acts while exploring only: a product with the explore node.
    arch.add(ComponentProduct("scene/return_inhibition", space))
    arch.connect("scene/space_memory", "scene/return_inhibition.a")
    arch.connect("scene/explore", "scene/return_inhibition.b", project="expand")
    arch.connect("scene/return_inhibition", "scene/attention", gain=p.memory_to_attention)
    arch.connect("scene/memory_cos", "scene/attention", gain=p.cos_to_attention, project="expand")
    arch.connect("scene/cue_reset", "scene/attention", gain=p.reset_to_attention, project="expand")
    arch.connect("scene/attention", "scene/space_memory", gain=6.0)
    arch.connect("scene/attention", "scene/attention_peak")
    arch.connect("scene/height_input", "scene/height", gain=p.height_gain)
    arch.connect("scene/attention_peak", "scene/height", gain=p.height_boost, project="expand")
    arch.connect("scene/attention", "scene/space_height", gain=p.space_height_gain, project="expand")
    arch.connect("scene/height", "scene/space_height", gain=p.space_height_gain, project="expand")
    arch.connect("scene/space_height", "scene/height_query", gain=p.query_gain)
    arch.connect("scene/attention", "scene/height_query", gain=p.query_gain, project="expand")
    arch.connect("scene/height_query", "scene/query_peak")
    arch.connect("scene/explore_task", "scene/explore")
    arch.connect("scene/cue_task", "scene/cue")
    arch.connect("scene/cue", "scene/explore", gain=-4.0)
    arch.connect("scene/query_peak", "scene/memory_cos", gain=1.0)
    arch.connect("scene/explore", "scene/memory_cos", gain=1.5)


def saturation_salience(saturation: np.ndarray) -> np.ndarray:
    """The sigmoided saturation map (§2.3.1) that drives the colour-salience field."""
    return (1.0 / (1.0 + np.exp(-SATURATION_SLOPE * (saturation - SATURATION_THRESHOLD)))).astype(np.float32)


def hue_match(hue: np.ndarray, cue_hue: float, tolerance: float) -> np.ndarray:
    d = np.abs(hue - cue_hue)
    return (np.minimum(d, 1.0 - d) < tolerance).astype(np.float32)


class SceneInputs:
    """The map-reading couplings of the scene fields, recomputed every field step."""

    def __init__(self, grid: TableGrid, p: SceneParameters = SceneParameters()) -> None:
        self.grid, self.p = grid, p
        self.cue_hue: float | None = None
        self.cue_xy: tuple[float, float] | None = None  # spatial cue, world m on the table
        self._colour = np.zeros((grid.nx, grid.ny), np.float32)
        self._height_bins = np.zeros((grid.nx, grid.ny), np.int64)
        self._object = np.zeros((grid.nx, grid.ny), np.float32)
        self._height = np.zeros((grid.nx, grid.ny), np.float32)

    def set_maps(self, maps: TableMaps) -> None:
        salience = saturation_salience(maps.saturation)
        salience *= maps.height > MIN_OBJECT_HEIGHT
        if self.cue_hue is not None:
            match = hue_match(maps.hue, self.cue_hue, self.p.hue_tolerance)
            # The cue masks the colour path (§3.1): only cued-colour salience drives attention.
            salience = salience * match * (1.0 + self.p.cue_gain / self.p.colour_gain)
        if self.cue_xy is not None:
            # A spatial cue ("the object there") weights the salience by a Gaussian
            # around the cued place, so only an object near it reaches threshold.
            salience = salience * self._spatial_window(self.cue_xy) * (1.0 + self.p.cue_gain / self.p.colour_gain)
        self._colour = salience
        bins = np.floor(maps.height / self.grid.height_cell).astype(np.int64)
        self._height_bins = np.clip(bins, 0, self.grid.n_height - 1)
        self._height = maps.height
        self._object = (maps.height > MIN_OBJECT_HEIGHT).astype(np.float32)

    def _spatial_window(self, xy: tuple[float, float]) -> np.ndarray:
        cx, cy = self.grid.to_cell(*xy)
        ix, iy = np.indices((self.grid.nx, self.grid.ny))
        sigma = self.p.spatial_cue_width / self.grid.cell
        return np.exp(-((ix - cx) ** 2 + (iy - cy) ** 2) / (2.0 * sigma**2)).astype(np.float32)

    def colour(self) -> np.ndarray:
        return self._colour

    def height(self, attention_out: np.ndarray) -> np.ndarray:
        """Histogram of heights under the attention window, of the cells within one
        height bin of the highest attended one: the top face, not the visible sides
        (many more cells of a tall object's sides than of its top face fall in view)."""
        attended = attention_out * self._object
        if float(attended.max(initial=0.0)) < 0.5:
            return np.zeros(self.grid.n_height, np.float32)
        top = float(self._height[attended >= 0.5].max())
        weights = (attended * (self._height >= top - self.grid.height_cell)).ravel()
        return np.bincount(self._height_bins.ravel(), weights=weights,
                           minlength=self.grid.n_height).astype(np.float32)
