"""The training-effort ladder: snapshots of the best-so-far network, resumable, and ladder.json."""

import json
import pickle
from dataclasses import replace

import pytest

from grasplab.brains.neuroevolution.evaluators import SerialEvaluator
from grasplab.brains.neuroevolution.evolution import (
    Evolution,
    EvolutionConfig,
    NeatParameters,
    Snapshot,
    SnapshotPolicy,
)
from grasplab.brains.neuroevolution.inputs import InputConfig
from grasplab.brains.neuroevolution.ladder import (
    LADDER_FILE,
    Ladder,
    LadderEntry,
    ladder_directory,
    load_ladder,
    train_ladder,
)
from grasplab.brains.neuroevolution.network import GraspNetwork
from grasplab.brains.neuroevolution.training_scene import SceneConfig
from grasplab.errors import CheckpointError, NeatConfigError

TINY = EvolutionConfig(scene=SceneConfig.with_default_others("neat-cylinder"), neat=NeatParameters(pop_size=8),
                       inputs=InputConfig(bounding_box=True), generations=5, trials=1, seed=3)


@pytest.fixture(scope="module")
def ladder_evaluator():
    with SerialEvaluator(TINY.simulator_spec()) as ev:
        yield ev


def test_neat_ladder_policy_keeps_generation_zero_then_every_k_or_every_interval():
    first = Snapshot("g0000", 0, 0.4, 1.0, 0.1, 0)
    by_generation = SnapshotPolicy(every_generations=3)
    assert by_generation.due(0, 0.4, None)
    assert not by_generation.due(2, 50.0, first) and by_generation.due(3, 50.0, first)
    by_time = SnapshotPolicy(every_s=10.0)
    assert not by_time.due(5, 9.9, first) and by_time.due(6, 10.1, first)
    assert not by_time.due(7, 19.0, Snapshot("g0006", 6, 10.1, 1.0, 0.1, 6))
    assert not SnapshotPolicy().due(100, 1e6, first)  # only generation 0 and explicit snapshots
    for bad in ({"every_generations": -1}, {"every_s": -1.0}, {"every_s": float("nan")}, {"every_s": float("inf")}):
        with pytest.raises(NeatConfigError):
            SnapshotPolicy(**bad)


@pytest.mark.sim
def test_neat_ladder_snapshots_survive_a_kill_and_match_a_straight_run(tmp_path, ladder_evaluator):
    policy = SnapshotPolicy(every_generations=2)
    straight = Evolution(TINY, tmp_path / "a", ladder_evaluator, policy)
    straight.run()
    assert [s.name for s in straight.snapshots] == ["g0000", "g0002", "g0004"]
    Evolution(TINY, tmp_path / "b", ladder_evaluator, policy).run(3)  # "killed" after generation 2
    resumed = Evolution(TINY, tmp_path / "b", ladder_evaluator, policy)
    assert [s.name for s in resumed.snapshots] == ["g0000", "g0002"]
    resumed.run()
    assert [(s.name, s.best_fitness, s.best_normalised) for s in resumed.snapshots] == \
        [(s.name, s.best_fitness, s.best_normalised) for s in straight.snapshots]
    times = [s.training_s for s in resumed.snapshots]
    assert times == sorted(times) and times[0] > 0
    for s in resumed.snapshots:  # each snapshot is the best-so-far network at its generation
        net = GraspNetwork.load(tmp_path / "b" / s.network_file)
        assert net.metadata["generation"] == s.generation and net.metadata["fitness"] == s.best_fitness
    fitness = [s.best_fitness for s in resumed.snapshots]
    assert fitness == sorted(fitness)  # best so far never falls
    assert resumed.snapshot() == resumed.snapshots[-1]  # generation 4 already kept: idempotent
    assert len(resumed.snapshots) == 3


@pytest.mark.sim
def test_neat_ladder_window_best_keeps_the_best_of_each_window(tmp_path, ladder_evaluator):
    policy = SnapshotPolicy(every_generations=2, keep="window-best")
    evolution = Evolution(TINY, tmp_path, ladder_evaluator, policy)
    evolution.run()
    best = [h.best_fitness for h in evolution.history]
    windows = [(0, 0), (1, 2), (3, 4)]
    for snap, (first, last) in zip(evolution.snapshots, windows, strict=True):
        assert snap.best_fitness == max(best[first:last + 1])
        assert first <= snap.genome_generation <= last and best[snap.genome_generation] == snap.best_fitness
        assert GraspNetwork.load(tmp_path / snap.network_file).metadata["genome_generation"] == snap.genome_generation
    with pytest.raises(CheckpointError, match="window-best"):
        Evolution(TINY, tmp_path, ladder_evaluator, SnapshotPolicy(every_generations=2))
    with pytest.raises(NeatConfigError):
        SnapshotPolicy(keep="newest")


@pytest.mark.sim
def test_neat_ladder_restores_a_checkpoint_written_before_snapshots(tmp_path, ladder_evaluator):
    Evolution(TINY, tmp_path, ladder_evaluator).run(1)
    path = tmp_path / "checkpoint.pkl"
    state = pickle.loads(path.read_bytes())
    del state["snapshots"]
    path.write_bytes(pickle.dumps(state))
    evolution = Evolution(TINY, tmp_path, ladder_evaluator, SnapshotPolicy(every_generations=1))
    assert evolution.snapshots == []
    evolution.run(2)
    assert [s.generation for s in evolution.snapshots] == [1]


@pytest.mark.sim
def test_neat_ladder_trains_to_a_budget_resumes_and_round_trips(tmp_path, ladder_evaluator):
    directory = ladder_directory(tmp_path, "neat-cylinder", bbox=True)
    assert directory.name == "neat-cylinder-bbox"
    policy = SnapshotPolicy(every_generations=2)
    ladder, _ = train_ladder(TINY, directory, ladder_evaluator, training_s=1e6, policy=policy,
                                     max_generations=3)
    assert [e.name for e in ladder.entries] == ["g0000", "g0002"] and ladder.complete
    ladder, _ = train_ladder(TINY, directory, ladder_evaluator, training_s=1e6, policy=policy,
                                     max_generations=6)  # continues the same run
    assert [e.generation for e in ladder.entries] == [0, 2, 4, 5]  # the last generation is always kept
    loaded = load_ladder(directory)
    assert loaded == ladder and loaded.object_name == "neat-cylinder" and loaded.bbox
    doc = json.loads((directory / LADDER_FILE).read_text())
    assert doc["schema"] == "grasplab.neat-ladder/1" and doc["entries"][1]["network"] == "g0002.json"
    assert loaded.entries[-1].network().metadata["generation"] == 5
    assert loaded.entry_at(loaded.entries[1].training_s + 1e-9).name == "g0002"
    with pytest.raises(CheckpointError, match="starts at"):
        loaded.entry_at(0.0)
    short, _ = train_ladder(TINY, directory, ladder_evaluator, training_s=1e-3, policy=policy)
    assert short.entries == ladder.entries  # already past the budget: nothing more trained
    with pytest.raises(NeatConfigError):
        train_ladder(TINY, directory, ladder_evaluator, training_s=0.0, policy=policy)


@pytest.mark.sim
def test_neat_ladder_write_copies_networks_and_load_reports_damage(tmp_path, ladder_evaluator):
    source = tmp_path / "run"
    evolution = Evolution(TINY, source, ladder_evaluator, SnapshotPolicy(every_generations=1))
    evolution.run(2)
    entries = tuple(LadderEntry(s.name, s.generation, s.training_s, s.best_normalised, source / s.network_file)
                    for s in evolution.snapshots)
    out = tmp_path / "elsewhere"
    Ladder("neat-cylinder", True, entries).write(out)
    assert load_ladder(out).entries[1].network_path == out / "g0001.json"
    with pytest.raises(CheckpointError, match="cannot read ladder"):
        load_ladder(tmp_path / "nothing")
    (out / "g0001.json").unlink()
    with pytest.raises(CheckpointError, match="g0001.json"):
        load_ladder(out)
    (out / LADDER_FILE).write_text("{not json")
    with pytest.raises(CheckpointError, match="not valid JSON"):
        load_ladder(out)
    (out / LADDER_FILE).write_text(json.dumps({"schema": "grasplab.neat-ladder/1", "object": "x"}))
    with pytest.raises(CheckpointError, match="malformed"):
        load_ladder(out)
    (out / LADDER_FILE).write_text(json.dumps({"schema": "other"}))
    with pytest.raises(CheckpointError, match="not a NEAT ladder"):
        load_ladder(out)
    with pytest.raises(CheckpointError, match="sorted"):
        Ladder("neat-cylinder", True, (replace(entries[0], training_s=1e9), entries[1]))
    with pytest.raises(CheckpointError, match="no entries"):
        Ladder("neat-cylinder", True, ())
