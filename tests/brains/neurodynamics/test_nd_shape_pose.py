"""Shape classification with concurrent pose estimation (§2.3.2, §3.2, Fig. 6).

Synthetic top-face patches of each template at several angles, shifted off-centre;
the loop must pick the right shape node and the pose fields must peak at the pose:
rotation within 5° (one field sample) modulo the shape's symmetry, shift within half
a patch cell (2.5 mm), scale within one scale sample (0.05).
"""

from __future__ import annotations

import numpy as np
import pytest
from scipy.ndimage import shift as image_shift

from grasplab.brains.neurodynamics.shape_pose import ShapePoseLoop, add_shape_pose
from grasplab.brains.neurodynamics.templates import SHAPES, TemplateBank, shape_image
from grasplab.dft import Architecture, Simulator

DT = 0.02
SYMMETRY = {"square": 90.0, "oblong": 180.0}


@pytest.fixture(scope="module")
def loop_and_arch() -> tuple[ShapePoseLoop, Architecture]:
    arch = Architecture("shape")
    add_shape_pose(arch)
    return ShapePoseLoop(), arch


def _step(loop: ShapePoseLoop, sim: Simulator) -> None:
    """One field step with the loop's image couplings computed from the current outputs."""
    outs = (np.array([float(sim.output(f"shape/{s}")) for s in SHAPES]), sim.output("shape/translation"),
            sim.output("shape/rotation"), sim.output("shape/scale"))
    for name, value in loop.inputs(*outs).items():
        sim.set_input(name, value)
    sim.step()


def _estimate(loop: ShapePoseLoop, sim: Simulator):
    return loop.estimate(np.array([float(sim.activation(f"shape/{s}")) for s in SHAPES]),
                         sim.output("shape/translation"), sim.activation("shape/rotation"),
                         sim.activation("shape/scale"))


def _run(loop: ShapePoseLoop, arch: Architecture, patch: np.ndarray, boost: float = 2.5, seconds: float = 2.5):
    sim = Simulator(arch, dt=DT, seed=0)
    loop.set_patch(patch)
    sim.set_input("shape/estimate_task", boost)
    for _ in range(int(seconds / DT)):
        _step(loop, sim)
    est = _estimate(loop, sim)
    return sim, est


def _n_peaks(u: np.ndarray) -> int:
    """Connected supra-threshold regions of a cyclic 1-D field."""
    on = u > 0
    return int(np.sum(on & ~np.roll(on, 1))) or int(on.all())


def _angle_error(a_deg: float, b_deg: float, period: float) -> float:
    d = (a_deg - b_deg) % period
    return min(d, period - d)


@pytest.mark.parametrize("shape,angle", [("circle", 0.0), ("square", 0.0), ("square", 30.0), ("square", 60.0),
                                         ("oblong", 0.0), ("oblong", 45.0), ("oblong", 90.0), ("oblong", 135.0)])
def test_shape_and_pose_converge(loop_and_arch, shape: str, angle: float) -> None:
    loop, arch = loop_and_arch
    offset = np.array([1.5, -1.0])  # patch cells
    patch = image_shift(shape_image(shape, np.radians(angle), 1.0), offset, order=1)
    sim, est = _run(loop, arch, patch)
    assert est.shape == shape
    assert np.linalg.norm(est.shift_cells - offset) <= 0.5
    assert abs(est.scale - 1.0) <= 0.05
    if shape != "circle":
        assert _angle_error(np.degrees(est.angle), angle, SYMMETRY[shape]) <= 5.0
    # Single-peak pose fields, one winning shape node.
    assert _n_peaks(sim.activation("shape/rotation")) == 1
    assert sum(float(sim.output(f"shape/{s}")) > 0.5 for s in SHAPES) == 1
    assert est.match > 0.95


def test_estimation_needs_its_boost(loop_and_arch) -> None:
    loop, arch = loop_and_arch
    sim, _ = _run(loop, arch, shape_image("oblong", 0.3, 1.0), boost=0.0, seconds=1.0)
    for name in ("shape/translation", "shape/rotation", "shape/scale"):
        assert float(sim.activation(name).max()) < 0.0, name
    assert all(float(sim.activation(f"shape/{s}")) < 0.0 for s in SHAPES)


def test_pose_tracks_a_turning_input(loop_and_arch) -> None:
    """Converged estimates stay coupled to the input (online updating, §3.2)."""
    loop, arch = loop_and_arch
    sim = Simulator(arch, dt=DT, seed=0)
    sim.set_input("shape/estimate_task", 2.5)
    angles = np.concatenate([np.full(100, 20.0), np.linspace(20.0, 65.0, 50), np.full(75, 65.0)])
    for a in angles:
        loop.set_patch(shape_image("oblong", np.radians(a), 1.0))
        _step(loop, sim)
    est = _estimate(loop, sim)
    assert est.shape == "oblong"
    assert _angle_error(np.degrees(est.angle), 65.0, 180.0) <= 5.0


def test_template_bank_is_unit_norm_and_rotates() -> None:
    bank = TemplateBank.build()
    norms = np.linalg.norm(bank.images, axis=-1)
    assert np.allclose(norms, 1.0, atol=1e-5)
    # The square repeats after 90°: template at 0° equals the one at 90° (18 samples of 5°).
    assert float(bank.images[1, 0, 4] @ bank.images[1, 18, 4]) > 0.999
    assert float(bank.images[2, 0, 4] @ bank.images[2, 18, 4]) < 0.5  # the oblong does not


def test_a_circle_top_drives_the_circle_node_harder_than_the_almost_as_good_square(loop_and_arch) -> None:
    """Before any shape node wins (uniform top-down weights, pose fields at rest) a 7 cm
    circle matches a slightly smaller square nearly as well; the better match must still
    get the larger input, or the decision is left to the field noise."""
    loop, _ = loop_and_arch
    n_rot, n_scale = loop.match.shape[1], loop.match.shape[2]
    loop.set_patch(shape_image("circle", 0.0, 1.0))
    inputs = loop.inputs(np.zeros(3, np.float32), np.zeros((13, 13), np.float32), np.zeros(n_rot, np.float32),
                         np.zeros(n_scale, np.float32))
    assert inputs["shape/square_input"] > 0.0  # a good match too ...
    assert inputs["shape/circle_input"] > inputs["shape/square_input"] + 0.5  # ... but the circle's is better
