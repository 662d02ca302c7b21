"""tradeoff-training-effort (§7.2, Fig. 21): options, trial listing, a reduced run and its plot."""

import pytest

from grasplab.brains.neuroevolution.ladder import load_ladder
from grasplab.errors import ConfigError, UnknownObjectError
from grasplab.experiments.registry import get_experiment
from grasplab.experiments.runner import run_experiment
from grasplab.realtime.plots import write_study_plots
from grasplab.realtime.training_effort import REDUCED, object_seed


def test_rt_training_effort_lists_one_trial_per_object_with_stable_seeds(monkeypatch):
    monkeypatch.delenv("GRASPLAB_FULL", raising=False)
    experiment = get_experiment("tradeoff-training-effort")
    specs = experiment.trials(None, 0, {})
    assert [s.trial_id for s in specs] == ["neat-cylinder-bbox", "neat-cube-6cm-bbox", "neat-sphere-4cm-bbox",
                                           "neat-mug-bbox"]
    assert specs[0].condition["ladders"] is None  # a reduced run never touches the shared ladders
    alone = experiment.trials(None, 0, {"objects": "neat-mug"})
    assert alone[0].seed == specs[3].seed == object_seed(0, "neat-mug")  # resumable whatever the list
    assert experiment.trials(1, 0, {"training_s": 30, "tests_per_entry": 7})[0].condition["tests_per_entry"] == 7
    monkeypatch.setenv("GRASPLAB_FULL", "1")
    full = experiment.trials(None, 0, {})[0].condition
    assert (full["population"], full["trials_per_network"]) == (150, 5)  # §6.1, §6.2
    assert full["ladders"].endswith("results/neat-ladders")


@pytest.mark.parametrize("options", [{"training_s": 0}, {"tests_per_entry": 2.5}, {"population": 1},
                                     {"snapshot_every_s": "often"}, {"objects": []}])
def test_rt_training_effort_rejects_bad_sizes(options):
    with pytest.raises(ConfigError):
        get_experiment("tradeoff-training-effort").trials(None, 0, options)


def test_rt_training_effort_rejects_an_unknown_object():
    with pytest.raises(UnknownObjectError):
        get_experiment("tradeoff-training-effort").trials(None, 0, {"objects": "neat-teapot"})


@pytest.mark.sim
@pytest.mark.experiment
def test_rt_training_effort_reduced_run_writes_ladder_curves_and_plot(tmp_path, monkeypatch):
    monkeypatch.delenv("GRASPLAB_FULL", raising=False)
    result = run_experiment("tradeoff-training-effort", trials=1, out=tmp_path / "effort.json", progress=False,
                            options={"ladders": str(tmp_path / "ladders")})
    trial = result.trials[0]
    rows = trial.metrics["entries"]
    ladder = load_ladder(tmp_path / "ladders" / "neat-cylinder-bbox")
    assert ladder.complete and [r["name"] for r in rows] == [e.name for e in ladder.entries]
    assert len(rows) >= 2 and rows[0]["generation"] == 0
    assert all(r["tests"] == REDUCED["tests_per_entry"] and 0 <= r["success_rate"] <= 1 for r in rows)
    assert [r["training_s"] for r in rows] == sorted(r["training_s"] for r in rows)
    history = trial.metrics["history"]
    assert len(history["elapsed_s"]) == trial.metrics["generations"] == rows[-1]["generation"] + 1
    assert trial.metrics["distinct_networks"] == sum(r["same_network_as"] is None for r in rows)
    summary = result.summary["metrics"]["by_object"]["neat-cylinder"]
    assert summary["entries"] == len(rows) and summary["final_success_rate"] == rows[-1]["success_rate"]
    [png] = write_study_plots(result, tmp_path)
    assert png.name == "tradeoff-training-effort.png" and png.stat().st_size > 10_000
