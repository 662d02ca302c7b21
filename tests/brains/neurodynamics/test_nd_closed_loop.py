"""Closed loop in simulation: camera → fields → ECUs → attractor dynamics → physics."""

from __future__ import annotations

import pytest

from grasplab.brains.neurodynamics.brain import (
    NeuralDynamicsBrain,
    NeuralDynamicsConfig,
)
from grasplab.brains.neurodynamics.setup import neurodynamics_scene
from grasplab.tasks.monitor import Protocol
from grasplab.tasks.result import FailureKind
from grasplab.tasks.trial import run_trial
from grasplab.world.experimenter import Experimenter, Perturbation
from grasplab.world.scene import ObjectPlacement
from grasplab.world.sim import World


def _world(objects: list[ObjectPlacement], trunk_deg: float = -45.0) -> World:
    return World(neurodynamics_scene(objects, trunk_deg=trunk_deg))


def _first(result, name: str) -> float:
    return next(e.time for e in result.events if e.name == name)


def test_the_brain_grasps_and_lifts_the_cylinder() -> None:
    world = _world([ObjectPlacement(name="target", model="dft-cylinder", position=(0.68, 0.10))])
    brain = NeuralDynamicsBrain(NeuralDynamicsConfig(seed=1))
    result = run_trial(world, brain, "target", protocol=Protocol(time_limit=14.0))
    brain.close()
    assert result.success, (result.failure, [e.name for e in result.events])
    assert result.metrics["shape_at_grasp"] == "circle"
    order = ["cue", "shape/circle:on", "grasp/side_cylinder:on", "approach/intention:on", "open_hand/cos:on",
             "approach/cos:on", "grasp/intention:on", "grasp/cos:on", "lift/intention:on", "lift/cos:on", "success"]
    times = [_first(result, n) for n in order]
    assert times == sorted(times)


def test_removing_the_target_mid_reach_returns_to_exploration() -> None:
    world = _world([ObjectPlacement(name="target", model="dft-cylinder", position=(0.68, -0.10))])
    remove = Perturbation("target", "remove", on_event="arm_moving", delay=0.5)
    brain = NeuralDynamicsBrain(NeuralDynamicsConfig(seed=2))
    result = run_trial(world, brain, "target", experimenter=Experimenter([remove]), protocol=Protocol(time_limit=11.0))
    brain.close()
    names = [e.name for e in result.events]
    assert "back_to_exploration" in names
    assert "grasp/intention:on" not in names
    assert result.failure in (FailureKind.TIMEOUT, FailureKind.PERCEPTION)


def test_an_empty_table_is_reported_as_a_perception_failure() -> None:
    world = _world([ObjectPlacement(name="target", model="dft-cylinder", position=(0.3, 0.6))])  # off the grid
    brain = NeuralDynamicsBrain(NeuralDynamicsConfig(cue_time=0.5, cue_timeout=3.0))
    result = run_trial(world, brain, "target", protocol=Protocol(time_limit=6.0))
    brain.close()
    assert result.failure is FailureKind.PERCEPTION
    assert "no object matching the cue (hue 0.64)" in result.events[-1].detail["detail"]
    assert result.sim_time == pytest.approx(3.5, abs=0.2)
