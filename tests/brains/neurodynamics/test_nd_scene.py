"""Scene representation (§2.3.1, §3.1): exploration visits every object; the cue selects."""

from __future__ import annotations

import numpy as np
from conftest import THREE_OBJECTS, cell_of, render_maps

from grasplab.brains.neurodynamics.scene import SceneInputs, add_scene
from grasplab.dft import Architecture, Simulator

DT = 0.02


def _scene_sim(grid, maps, seed: int = 0) -> tuple[Simulator, SceneInputs]:
    arch = Architecture("scene")
    add_scene(arch, grid)
    sim = Simulator(arch, dt=DT, seed=seed)
    inputs = SceneInputs(grid)
    inputs.set_maps(maps)
    return sim, inputs


def _step(sim: Simulator, inputs: SceneInputs) -> None:
    sim.set_input("scene/colour_input", inputs.colour())
    sim.set_input("scene/height_input", inputs.height(sim.output("scene/attention")))
    sim.step()


def _attended(sim: Simulator) -> np.ndarray | None:
    u = sim.activation("scene/attention")
    return np.array(np.unravel_index(np.argmax(u), u.shape)) if u.max() > 0 else None


def _nearest(cell: np.ndarray, grid, objects) -> str:
    return min(objects, key=lambda o: np.linalg.norm(cell - cell_of(grid, o[2])))[0]


def test_exploration_visits_every_object_and_memorises_its_height(three_object_maps, grid) -> None:
    _, maps = three_object_maps
    sim, inputs = _scene_sim(grid, maps)
    visits: list[str] = []
    for _ in range(int(8.0 / DT)):
        _step(sim, inputs)
        cell = _attended(sim)
        if cell is not None and (not visits or visits[-1] != _nearest(cell, grid, THREE_OBJECTS)):
            visits.append(_nearest(cell, grid, THREE_OBJECTS))
    assert set(visits) == {"cyl", "oblong", "square"}
    assert len(visits[:3]) == len(set(visits[:3]))  # inhibition of return: no object twice among the first three
    # Working memory: a sustained space-height peak at each object's place and height.
    memory = sim.activation("scene/space_height")
    for name, model, xy, _ in THREE_OBJECTS:
        ix, iy = np.round(cell_of(grid, xy)).astype(int)
        column = memory[ix - 2:ix + 3, iy - 2:iy + 3].max(axis=(0, 1))
        height = (np.argmax(column) + 0.5) * grid.height_cell
        assert column.max() > 0, name
        expected = 0.25 if model != "dft-oblong-cuboid" else 0.12
        assert abs(height - expected) <= grid.height_cell, name


def test_the_colour_cue_selects_the_object_of_that_colour(grid) -> None:
    objects = [("cyl", "dft-cylinder", (0.62, -0.12), 0.0), ("mug", "ycb-mug", (0.74, 0.12), 0.0)]
    _, maps = render_maps(objects)
    for seed in range(3):
        sim, inputs = _scene_sim(grid, maps, seed)
        inputs.cue_hue = 0.646  # blue
        inputs.set_maps(maps)
        sim.set_input("scene/cue_task", 2.5)
        for _ in range(int(2.0 / DT)):
            _step(sim, inputs)
        cell = _attended(sim)
        assert cell is not None and _nearest(cell, grid, objects) == "cyl"
        assert sim.output("scene/explore") < 0.1 and sim.output("scene/cue") > 0.9
        # Query mode: attention stays on the cued object (no CoS of memory formation).
        for _ in range(int(2.0 / DT)):
            _step(sim, inputs)
        assert _nearest(_attended(sim), grid, objects) == "cyl"


def test_an_absent_cue_colour_leaves_attention_empty(three_object_maps, grid) -> None:
    _, maps = three_object_maps
    sim, inputs = _scene_sim(grid, maps)
    inputs.cue_hue = 0.0  # red: none of the blue-topped objects matches
    inputs.set_maps(maps)
    sim.set_input("scene/cue_task", 2.5)
    for _ in range(int(2.0 / DT)):
        _step(sim, inputs)
    assert _attended(sim) is None


def test_a_spatial_cue_selects_the_object_at_that_place_among_same_coloured_ones(three_object_maps, grid) -> None:
    _, maps = three_object_maps  # three objects, all with blue tops: colour cannot tell them apart
    for name, _, xy, _ in THREE_OBJECTS:
        sim, inputs = _scene_sim(grid, maps)
        inputs.cue_xy = (xy[0] + 0.02, xy[1] - 0.02)  # pointed at roughly, 3 cm off
        inputs.set_maps(maps)
        sim.set_input("scene/cue_task", 2.5)
        for _ in range(int(2.0 / DT)):
            _step(sim, inputs)
        cell = _attended(sim)
        assert cell is not None and _nearest(cell, grid, THREE_OBJECTS) == name


def test_a_spatial_cue_on_an_empty_place_leaves_attention_empty(three_object_maps, grid) -> None:
    _, maps = three_object_maps
    sim, inputs = _scene_sim(grid, maps)
    far = max(((x, y) for x in np.linspace(0.45, 0.9, 10) for y in np.linspace(-0.25, 0.25, 10)),
              key=lambda p: min(np.hypot(p[0] - o[2][0], p[1] - o[2][1]) for o in THREE_OBJECTS))
    inputs.cue_xy = far
    inputs.set_maps(maps)
    sim.set_input("scene/cue_task", 2.5)
    for _ in range(int(2.0 / DT)):
        _step(sim, inputs)
    assert _attended(sim) is None
