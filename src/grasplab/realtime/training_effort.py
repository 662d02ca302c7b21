"""`tradeoff-training-effort` (paper 002 §7.2, Fig. 21): grasp quality against training time.

One trial per training object (cylinder, cube, sphere, mug; with the bounding box).
It evolves a NEAT population against a training-time budget, keeping every
`snapshot_every_s` seconds of training the best network of that window (§7.2: "for
each 10 minutes, the best-case value was recorded") as a ladder
(`results/neat-ladders/<object>-bbox/`, resumable: a rerun continues the evolution or
reuses it), which gives Fig. 21 a–d (best-case normalised fitness against training time). The best so far
is not used: fitness is measured on each generation's own random trials, and a lucky
early draw then stands for the whole run (measured: the cylinder's, found at generation
18, was never beaten in the next 117).
Then every ladder entry grasps the same `tests_per_entry` novel layouts with
`neat-generalization`'s test (shared trial protocol, Monitor-judged), which gives
Fig. 21 e–h (test success rate against training time). An entry whose network is the
same as an earlier entry's (the best-so-far did not change) reuses its outcomes: the
test is deterministic for a network and a layout.

The trial succeeds when the final network grasps in at least one test; the figures
are in its metrics and the summary. Sizes are reduced unless GRASPLAB_FULL=1 (or the
options override them).
"""

from __future__ import annotations

import hashlib
import json
import os
import tempfile
import time
import zlib
from collections import Counter
from contextlib import ExitStack
from typing import Any

import numpy as np

from grasplab.brains.neuroevolution.evaluators import SerialEvaluator
from grasplab.brains.neuroevolution.evolution import (
    EvolutionConfig,
    NeatParameters,
    SnapshotPolicy,
)
from grasplab.brains.neuroevolution.experiments import (
    TRAINING_OBJECTS,
    NeatGeneralization,
)
from grasplab.brains.neuroevolution.inputs import InputConfig
from grasplab.brains.neuroevolution.ladder import (
    LADDERS_DIR,
    LadderEntry,
    ladder_directory,
    train_ladder,
)
from grasplab.brains.neuroevolution.training_scene import SceneConfig
from grasplab.errors import ConfigError
from grasplab.experiments.options import Option, at_least, folder, positive_number
from grasplab.experiments.registry import TrialSpec, register, trial_seeds
from grasplab.experiments.schema import wilson_interval
from grasplab.tasks.result import FailureKind, TrialResult

# §7.2 trains for ~10⁵ s on 36 threads; here one process trains for minutes.
FULL = {"training_s": 480.0, "population": 150, "trials_per_network": 5, "snapshot_every_s": 60.0,
        "tests_per_entry": 60}
# The reduced size is CI's: three ladder entries (generation 0 and two windows), two test
# grasps each; it checks the study's machinery, not its curve. 3 s of evaluation is ~13
# generations of 10 genomes here (~4 on a CI worker that shares its core).
REDUCED = {"training_s": 3.0, "population": 10, "trials_per_network": 2, "snapshot_every_s": 1.5,
           "tests_per_entry": 2}
_INTEGER_SIZES = ("population", "trials_per_network", "tests_per_entry")


def _sizes(options: dict[str, Any]) -> dict[str, Any]:
    full = os.environ.get("GRASPLAB_FULL") == "1"
    base = FULL if full else REDUCED
    sizes: dict[str, Any] = {}
    for key, default in base.items():
        value = options.get(key, default)
        if isinstance(value, bool) or not isinstance(value, (int, float)) or not value > 0:
            raise ConfigError(f"option {key!r} must be a positive number, got {value!r}")
        if key in _INTEGER_SIZES and value != int(value):
            raise ConfigError(f"option {key!r} must be a whole number, got {value!r}")
        sizes[key] = int(value) if key in _INTEGER_SIZES else float(value)
    if sizes["population"] < 2:
        raise ConfigError("option 'population' must be at least 2")
    # Full-size ladders are the studies' shared ones; a reduced run keeps its own only if asked.
    sizes["ladders"] = str(options.get("ladders", LADDERS_DIR if full else "")) or None
    return sizes


def _objects(options: dict[str, Any]) -> list[str]:
    objects = options.get("objects", list(TRAINING_OBJECTS))
    objects = objects.split(",") if isinstance(objects, str) else list(objects)
    if not objects:
        raise ConfigError("option 'objects' lists no object")
    for o in objects:
        SceneConfig(target=o)  # unknown object → UnknownObjectError now
    return objects


def object_seed(seed: int, training_object: str) -> int:
    """An object's evolution seed: depends on (seed, object) only, not on the object list."""
    return int(np.random.SeedSequence([seed, zlib.crc32(training_object.encode())]).generate_state(1)[0])


def evolution_config(condition: dict[str, Any], seed: int) -> EvolutionConfig:
    return EvolutionConfig(scene=SceneConfig.with_default_others(condition["object"]),
                           neat=NeatParameters(pop_size=condition["population"]),
                           inputs=InputConfig(bounding_box=True), trials=condition["trials_per_network"],
                           seed=seed)


def _network_key(entry: LadderEntry) -> str:
    """The network without its metadata: equal keys test identically."""
    d = entry.network().to_dict()
    d.pop("metadata")
    return hashlib.sha256(json.dumps(d, sort_keys=True).encode()).hexdigest()


def run_entry_tests(entry: LadderEntry, training_object: str, seeds: list[int]) -> list[TrialResult]:
    """`neat-generalization`'s test of one ladder network at the layouts of `seeds`."""
    generalization = NeatGeneralization()
    return [generalization.run_trial(
        TrialSpec(trial_id=f"{entry.name}-{i:03d}", seed=s,
                  condition={"object": training_object, "bbox": True, "network": str(entry.network_path)}), {})
        for i, s in enumerate(seeds)]


def _entry_row(entry: LadderEntry, outcomes: list[TrialResult], same_as: str | None) -> dict[str, Any]:
    successes = sum(r.success for r in outcomes)
    return {"name": entry.name, "generation": entry.generation, "training_s": entry.training_s,
            "best_normalised": round(entry.best_normalised, 4), "tests": len(outcomes), "successes": successes,
            "success_rate": successes / len(outcomes),
            "success_ci95": [round(v, 4) for v in wilson_interval(successes, len(outcomes))],
            "failures": dict(Counter(r.failure.value for r in outcomes if r.failure)),
            "same_network_as": same_as}


class TradeoffTrainingEffort:
    name = "tradeoff-training-effort"
    description = ("NEAT best fitness and test success at novel positions against training time, "
                   "cylinder/cube/sphere/mug with the bounding box (paper 002 §7.2, Fig. 21)")
    options = (
        Option("objects", (str, list), "training objects (comma-separated or a list)",
               default=",".join(TRAINING_OBJECTS), check=lambda value: _objects({"objects": value})),
        *(Option(key, (int,) if key in _INTEGER_SIZES else (float,), help,
                 default_text=f"GRASPLAB_FULL=1: {FULL[key]:g}, else {REDUCED[key]:g}",
                 check=at_least(key, 2 if key == "population" else 1) if key in _INTEGER_SIZES
                 else positive_number(key))
          for key, help in (("training_s", "training time per object in s"),
                            ("population", "NEAT population size"),
                            ("trials_per_network", "grasp trials per genome"),
                            ("snapshot_every_s", "ladder snapshot period in s"),
                            ("tests_per_entry", "test grasps per ladder entry"))),
        Option("ladders", (str,), "folder to keep the ladders in",
               default_text="GRASPLAB_FULL=1: the shared results/neat-ladders, else not kept",
               check=lambda value: value == "" or folder("ladders")(value)),
    )

    def trials(self, n: int | None, seed: int, options: dict[str, Any]) -> list[TrialSpec]:
        objects = _objects(options)
        if n is not None:
            objects = objects[:n]
        sizes = _sizes(options)
        return [TrialSpec(trial_id=f"{o}-bbox", seed=object_seed(seed, o), condition={"object": o, **sizes})
                for o in objects]

    def run_trial(self, spec: TrialSpec, options: dict[str, Any]) -> TrialResult:
        c = spec.condition
        t0 = time.monotonic()
        with ExitStack() as stack:
            root = c["ladders"] or stack.enter_context(tempfile.TemporaryDirectory())
            directory = ladder_directory(root, c["object"], bbox=True)
            config = evolution_config(c, spec.seed)
            with SerialEvaluator(config.simulator_spec()) as evaluator:
                ladder, evolution = train_ladder(config, directory, evaluator, training_s=c["training_s"],
                                                 policy=SnapshotPolicy(every_s=c["snapshot_every_s"], keep="window-best"))
            test_t0 = time.monotonic()
            seeds = trial_seeds(spec.seed, c["tests_per_entry"])  # the same novel layouts for every entry
            tested: dict[str, tuple[str, list[TrialResult]]] = {}
            rows = []
            for entry in ladder.entries:
                key = _network_key(entry)
                if key in tested:
                    same_as, outcomes = tested[key]
                else:
                    same_as, outcomes = None, run_entry_tests(entry, c["object"], seeds)
                    tested[key] = (entry.name, outcomes)
                rows.append(_entry_row(entry, outcomes, same_as))
            test_wall = time.monotonic() - test_t0
        h = evolution.history
        final = rows[-1]
        failure = None if final["successes"] else FailureKind(max(final["failures"], key=final["failures"].get))
        return TrialResult(
            trial_id=spec.trial_id, seed=spec.seed, success=failure is None, failure=failure, condition=c,
            wall_time=time.monotonic() - t0,
            metrics={"entries": rows,
                     "history": {"generation": [s.generation for s in h], "elapsed_s": [s.elapsed_s for s in h],
                                 "best_normalised": [round(s.best_normalised, 4) for s in h],
                                 "mean_fitness": [round(s.mean_fitness, 3) for s in h]},
                     "generations": len(h), "training_s": evolution.elapsed,
                     "distinct_networks": len(tested), "test_wall_s": round(test_wall, 2),
                     "ladder": str(directory) if c["ladders"] else None})

    def group_keys(self) -> list[str]:
        return ["object"]

    def summarize(self, results: list[TrialResult]) -> dict[str, Any]:
        per_object = {}
        for r in results:
            rows = r.metrics.get("entries")
            if not rows:
                continue
            best = max(rows, key=lambda row: row["success_rate"])
            per_object[r.condition["object"]] = {
                "training_s": round(r.metrics["training_s"], 1), "generations": r.metrics["generations"],
                "entries": len(rows), "distinct_networks": r.metrics["distinct_networks"],
                "tests_per_entry": rows[0]["tests"],
                "first_success_rate": rows[0]["success_rate"], "final_success_rate": rows[-1]["success_rate"],
                "max_success_rate": best["success_rate"], "max_success_at_s": best["training_s"],
                "final_best_normalised": rows[-1]["best_normalised"]}
        return {"by_object": per_object}


register(TradeoffTrainingEffort)
