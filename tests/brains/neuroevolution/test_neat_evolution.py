"""NEAT evolution: improvement in a short run, exact resume, checkpoint safety, network export."""

import itertools
import pickle
from dataclasses import replace

import neat
import numpy as np
import pytest

from grasplab.brains.neuroevolution.evaluators import SerialEvaluator
from grasplab.brains.neuroevolution.evolution import (
    Evolution,
    EvolutionConfig,
    NeatParameters,
    neat_config,
    read_checkpoint,
)
from grasplab.brains.neuroevolution.inputs import InputConfig
from grasplab.brains.neuroevolution.network import GraspNetwork
from grasplab.brains.neuroevolution.training_scene import SceneConfig
from grasplab.errors import CheckpointError, NeatConfigError

# A fixed task (the same two scenes every generation) so that, with elitism, the best
# fitness can only rise: the CI evolution's improvement is then a clean signal.
SMALL = EvolutionConfig(scene=SceneConfig.with_default_others("neat-cylinder"), neat=NeatParameters(pop_size=24),
                        inputs=InputConfig(bounding_box=True), generations=8, trials=2, seed=7, fixed_scenes=True)


@pytest.fixture(scope="module")
def evaluator():
    with SerialEvaluator(SMALL.simulator_spec()) as ev:
        yield ev


def test_neat_config_carries_the_paper_parameters():
    cfg = neat_config(EvolutionConfig())
    g = cfg.genome_config
    assert cfg.pop_size == 150 and g.num_inputs == 304 and g.num_outputs == 7 and g.num_hidden == 1
    assert g.feed_forward and g.initial_connection == "full_nodirect"  # §6.2: no recurrence; §6.4 topology
    assert (g.node_add_prob, g.conn_add_prob) == (0.2, 0.3)
    assert g.compatibility_weight_coefficient == 2.0 and g.compatibility_disjoint_coefficient == 1.0
    assert cfg.reproduction_config.survival_threshold == 0.2 and cfg.stagnation_config.max_stagnation == 15


def test_click_wired_genomes_add_click_to_position_connections_only():
    plain = neat_config(EvolutionConfig(neat=NeatParameters(pop_size=2)))
    wired = neat_config(EvolutionConfig(neat=NeatParameters(pop_size=2, click_to_position=True)))
    g_plain = neat.Population(plain).population
    g_wired = neat.Population(wired).population
    extra = {k for g in g_wired.values() for k in g.connections} - {k for g in g_plain.values() for k in g.connections}
    a, b = wired.genome_config.input_keys[300], wired.genome_config.input_keys[301]  # after the 20×15 patch
    assert extra == {(a, 0), (a, 1), (b, 0), (b, 1)}  # click (a, b) → X, Y


@pytest.mark.sim
def test_short_evolution_improves_and_resume_continues_exactly(tmp_path, evaluator):
    straight = Evolution(SMALL, tmp_path / "a", evaluator).run()
    best = [h.best_fitness for h in straight]
    mean = [h.mean_fitness for h in straight]
    assert all(b1 >= b0 for b0, b1 in itertools.pairwise(best))  # elitism on a fixed task
    assert straight[-1].best_normalised > straight[0].best_normalised + 0.2  # it learned to grasp
    assert straight[-1].best_components[0] > 0.1  # ... with real grasp quality (f1)
    assert np.mean(mean[4:]) > mean[0]
    Evolution(SMALL, tmp_path / "b", evaluator).run(3)  # "killed" after generation 2
    resumed = Evolution(SMALL, tmp_path / "b", evaluator).run()
    assert [h.mean_fitness for h in resumed] == mean  # bit-identical continuation
    net = GraspNetwork.load(tmp_path / "b" / "best_network.json")
    assert len(net.inputs) == 304 and net.metadata["target"] == "neat-cylinder"


@pytest.mark.sim
def test_the_curriculum_widens_the_target_spread_and_survives_a_resume(tmp_path, evaluator):
    staged = replace(SMALL, generations=5, curriculum=(0.1, 1.0), curriculum_threshold=0.01,
                     curriculum_window=2)  # any genome reaches 0.01: the stage moves on after 2 generations
    straight = Evolution(staged, tmp_path / "a", evaluator).run()
    assert [h.target_spread for h in straight] == [0.1, 0.1, 1.0, 1.0, 1.0]
    Evolution(staged, tmp_path / "b", evaluator).run(3)  # "killed" in the second stage
    resumed = Evolution(staged, tmp_path / "b", evaluator).run()
    assert [(h.target_spread, h.mean_fitness) for h in resumed] == [(h.target_spread, h.mean_fitness) for h in straight]
    with pytest.raises(NeatConfigError, match="curriculum"):
        replace(SMALL, curriculum=(0.5, 0.2))


def test_exported_network_computes_what_neat_computes(tmp_path):
    cfg = neat_config(SMALL)
    pop = neat.Population(cfg, seed=5)
    genome = next(iter(pop.population.values()))
    for _ in range(5):
        genome.mutate(cfg.genome_config)
    x = np.random.default_rng(0).uniform(size=304)
    ours = GraspNetwork.from_genome(genome, cfg, SMALL.inputs, SMALL.outputs)
    loaded = GraspNetwork.load(ours.save(tmp_path / "net.json"))
    reference = neat.nn.FeedForwardNetwork.create(genome, cfg).activate(x.tolist())
    np.testing.assert_allclose(loaded.activate(x), reference, rtol=0, atol=1e-12)


def test_corrupt_foreign_and_mismatched_checkpoints_are_refused(tmp_path, evaluator):
    d = tmp_path / "run"
    d.mkdir()
    (d / "checkpoint.pkl").write_bytes(b"\x80\x05garbage")
    with pytest.raises(CheckpointError, match="corrupt"):
        Evolution(SMALL, d, evaluator)
    (d / "checkpoint.pkl").write_bytes(pickle.dumps({"something": "else"}))
    with pytest.raises(CheckpointError, match="not a grasplab NEAT checkpoint"):
        read_checkpoint(d / "checkpoint.pkl")
    (d / "checkpoint.pkl").write_bytes(pickle.dumps({"format": "grasplab-neat-checkpoint", "version": 1}))
    with pytest.raises(CheckpointError, match="version-1"):  # fitness with the closed hand's θ
        read_checkpoint(d / "checkpoint.pkl")
    (d / "checkpoint.pkl").unlink()
    Evolution(SMALL, d, evaluator).run(1)
    other = EvolutionConfig(**{**SMALL.__dict__, "seed": 99})
    with pytest.raises(CheckpointError, match="another configuration"):
        Evolution(other, d, evaluator)
    assert not list(d.glob("*.tmp"))  # atomic writes leave no temp files


def test_bad_neat_parameters_and_config_keys_raise():
    with pytest.raises(NeatConfigError, match="survival_threshold"):
        NeatParameters(survival_threshold=1.5)
    with pytest.raises(NeatConfigError, match="unknown"):
        EvolutionConfig.from_dict({"population": 5})
    round_trip = EvolutionConfig.from_dict(SMALL.to_dict())
    assert round_trip.fingerprint() == SMALL.fingerprint()
