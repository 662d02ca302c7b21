"""`tradeoff-surface` (paper 002 §7.3, Fig. 23) at reduced size, and planning on it."""

import json
import os
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest
from typer.testing import CliRunner

import grasplab.realtime.surface  # noqa: F401  (registers the study)
from grasplab.brains.neuroevolution.ladder import Ladder, LadderEntry, load_ladder
from grasplab.brains.neuroevolution.network import GraspNetwork
from grasplab.errors import (
    CheckpointError,
    ConfigError,
    InfeasiblePlanError,
    InvalidValueError,
)
from grasplab.experiments import get_experiment, run_experiment
from grasplab.realtime.cli import app
from grasplab.realtime.planner import MANDATORY_MARGIN, TradeoffMap, plan_deadline
from grasplab.realtime.plots import write_study_plots
from grasplab.realtime.surface import chosen_entries, random_layout

FULL = os.environ.get("GRASPLAB_FULL") == "1"
NETWORK = Path(__file__).resolve().parents[2] / "results" / "neat-networks" / "neat-cylinder-bbox.json"


@pytest.fixture
def tiny_ladder(tmp_path):
    """Two rungs: an untrained network (no connections: a constant pose, the start of any
    evolution) at 0 s and the trained cylinder network at 10 min."""
    trained = GraspNetwork.load(NETWORK)
    untrained = replace(trained, connections=(),
                        nodes={k: v for k, v in trained.nodes.items() if k in trained.outputs})
    directory = tmp_path / "ladder"
    untrained.save(directory / "g0000.json")
    trained.save(directory / "g0019.json")
    Ladder("neat-cylinder", True, (
        LadderEntry("g0000", 0, 0.0, 0.0, directory / "g0000.json"),
        LadderEntry("g0019", 19, 600.0, 0.48, directory / "g0019.json"))).write(directory)
    return directory


def test_rt_surface_layouts_are_seeded_and_drop_off_elsewhere():
    a, b = (random_layout(np.random.default_rng(7)) for _ in range(2))
    assert np.allclose(a[0], b[0]) and a[1] == b[1]
    for seed in range(20):
        xy, _, dropoff = random_layout(np.random.default_rng(seed))
        assert 0.35 <= xy[0] <= 0.5 and -0.2 <= xy[1] <= 0.15
        assert np.linalg.norm(dropoff - xy) == pytest.approx(0.15)
        assert -0.2 - 1e-9 <= dropoff[1] <= 0.15 + 1e-9


def test_rt_surface_trials_cover_the_grid_with_paired_layouts(tiny_ladder):
    specs = get_experiment("tradeoff-surface").trials(
        None, 0, {"ladder": str(tiny_ladder), "times": [1, 5, 10], "trials_per_cell": 2})
    assert len(specs) == 2 * 3 * 2
    cells = {(s.condition["entry"], s.condition["completion_time"]) for s in specs}
    assert len(cells) == 6
    first = {s.seed for s in specs if s.condition["repeat"] == 1}
    assert len(first) == 1  # the r-th trial of every cell sees the same layout


def test_rt_surface_bad_options_are_refused(tiny_ladder, tmp_path):
    experiment = get_experiment("tradeoff-surface")
    with pytest.raises(InvalidValueError, match="outside 1–10 s"):
        experiment.trials(None, 0, {"ladder": str(tiny_ladder), "times": [0.5]})
    with pytest.raises(ConfigError, match="no entries"):
        experiment.trials(None, 0, {"ladder": str(tiny_ladder), "entries": ["g9999"]})
    with pytest.raises(ConfigError, match="trials_per_cell"):
        experiment.trials(None, 0, {"ladder": str(tiny_ladder), "trials_per_cell": 0})
    with pytest.raises(CheckpointError, match="cannot read ladder"):
        experiment.trials(None, 0, {"ladder": str(tmp_path / "none")})
    training = tmp_path / "training"
    ladder = load_ladder(tiny_ladder)
    Ladder(ladder.object_name, True, ladder.entries, complete=False).write(training)
    with pytest.raises(ConfigError, match="still training"):
        experiment.trials(None, 0, {"ladder": str(training)})


def test_rt_surface_entry_choice_keeps_the_ends():
    entries = tuple(LadderEntry(f"g{i:04d}", i, 60.0 * i, 0.0, Path(f"g{i}.json")) for i in range(9))
    ladder = Ladder("neat-cylinder", True, entries)
    assert [e.generation for e in chosen_entries(ladder, 3)] == [0, 4, 8]
    assert len(chosen_entries(ladder, None)) == 9 and len(chosen_entries(ladder, 20)) == 9


@pytest.mark.experiment
@pytest.mark.sim
def test_rt_surface_reduced_study_plot_and_deadline_plan(tiny_ladder, tmp_path):
    options = {"ladder": str(tiny_ladder)}
    if not FULL:
        options.update(times=[1, 4], trials_per_cell=1)
    out = tmp_path / "surface.json"
    result = run_experiment("tradeoff-surface", seed=0, out=out, options=options, progress=False)
    metrics = result.summary["metrics"]
    assert metrics["entries"] == ["g0000", "g0019"]
    assert len(metrics["cells"]) == 2 * len(metrics["completion_times"])
    assert all(0.0 <= c["success_rate"] <= 1.0 for c in metrics["cells"])
    trained = [t for t in result.trials if t.condition["entry"] == "g0019"]
    assert sum(t.success for t in trained) >= len(trained) / 2  # the trained net grasps
    for t in result.trials:
        assert t.success or t.failure is not None and t.metrics["detail"]
        assert 0 < t.metrics["mandatory_s"] < 5
    [png] = write_study_plots(result, tmp_path)  # `grasplab tradeoff-plots` draws Fig. 23
    assert png.stat().st_size > 10_000

    tradeoff = TradeoffMap.read(out)  # the surface result itself serves as the map
    assert len(tradeoff.entries) == len(metrics["cells"])
    assert tradeoff.mandatory_s == pytest.approx(MANDATORY_MARGIN * metrics["mandatory_s_max"])
    best = max(tradeoff.entries, key=lambda e: e.success_rate)
    plan = plan_deadline(tradeoff, best.success_rate, 20.0)
    assert plan.entry.success_rate >= best.success_rate and plan.total_s <= 20.0
    with pytest.raises(InfeasiblePlanError):
        plan_deadline(tradeoff, best.success_rate, tradeoff.mandatory_s + 0.5)  # T ≥ 1 s
    cli = CliRunner().invoke(app, ["plan-deadline", "--map", str(out), "--target",
                                   str(best.success_rate), "--deadline", "20"])
    assert cli.exit_code == 0 and "checkpoint g00" in cli.output


def test_rt_surface_map_refuses_other_files(tmp_path):
    path = tmp_path / "other.json"
    path.write_text(json.dumps({"schema": "grasplab.result/1", "experiment": "tradeoff-latency"}))
    with pytest.raises(ConfigError, match="not a grasplab tradeoff map or a tradeoff-surface result"):
        TradeoffMap.read(path)
