"""The training-effort ladder (paper 002 §7.2, Fig. 21): networks by training time.

A NEAT run with a `SnapshotPolicy` keeps a network at chosen training times (its best
so far, or the best since the previous snapshot: `SnapshotPolicy.keep`); `train_ladder` runs such an evolution against a training-time budget and
writes `ladder.json` beside the snapshots and the checkpoint, so the same directory
both resumes the run and serves the ladder. While the run trains, `ladder.json` lists
the entries so far with `"complete": false`.

On disk, `<directory>/ladder.json`:
{"schema": "grasplab.neat-ladder/1", "object": ..., "bbox": ..., "complete": ...,
 "training_budget_s": ..., "keep": ..., "entries": [{"name", "generation", "training_s",
 "best_normalised", "network": "<file name beside ladder.json>"}]}
"""

from __future__ import annotations

import json
import shutil
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

from grasplab.atomic import write_atomic, write_text_atomic
from grasplab.brains.neuroevolution.evaluators import Evaluator
from grasplab.brains.neuroevolution.evolution import (
    Evolution,
    EvolutionConfig,
    GenerationStats,
    SnapshotPolicy,
)
from grasplab.brains.neuroevolution.network import GraspNetwork
from grasplab.errors import CheckpointError, NeatConfigError

LADDER_SCHEMA = "grasplab.neat-ladder/1"
LADDER_FILE = "ladder.json"
LADDERS_DIR = Path(__file__).resolve().parents[4] / "results" / "neat-ladders"


def ladder_directory(root: str | Path, training_object: str, bbox: bool) -> Path:
    """`<root>/<object>-bbox` (or `-nobox`): where the studies keep one object's ladder."""
    return Path(root) / f"{training_object}-{'bbox' if bbox else 'nobox'}"


@dataclass(frozen=True)
class LadderEntry:
    name: str  # e.g. "g0040"
    generation: int
    training_s: float  # wall-clock training time when this best genome was taken
    best_normalised: float  # best normalised fitness (§6.4 scale, ≤ 1) up to this generation
    network_path: Path  # a GraspNetwork JSON

    def network(self) -> GraspNetwork:
        return GraspNetwork.load(self.network_path)


@dataclass(frozen=True)
class Ladder:
    object_name: str  # training object, e.g. "neat-cylinder"
    bbox: bool
    entries: tuple[LadderEntry, ...]  # sorted by training_s; entry 0 may be generation 0
    complete: bool = True  # False while its evolution is still training
    training_budget_s: float | None = None  # the budget it was trained against, if any
    keep: str | None = None  # SnapshotPolicy.keep: "best-so-far" or "window-best"

    def __post_init__(self) -> None:
        if not self.entries:
            raise CheckpointError(f"ladder of {self.object_name} has no entries")
        times = [e.training_s for e in self.entries]
        if times != sorted(times):
            raise CheckpointError(f"ladder of {self.object_name}: entries are not sorted by training time")

    def entry_at(self, training_s: float) -> LadderEntry:
        """The network available after `training_s` of training: the last entry taken by then."""
        if training_s < self.entries[0].training_s:
            raise CheckpointError(f"ladder of {self.object_name} starts at {self.entries[0].training_s:g} s "
                                  f"of training, not at {training_s:g} s")
        return [e for e in self.entries if e.training_s <= training_s][-1]

    def write(self, directory: str | Path) -> Path:
        """Write `<directory>/ladder.json` atomically; networks kept elsewhere are copied beside it."""
        directory = Path(directory)
        directory.mkdir(parents=True, exist_ok=True)
        rows = []
        for e in self.entries:
            target = directory / e.network_path.name
            if e.network_path.resolve() != target.resolve():
                source = e.network_path
                write_atomic(target, lambda tmp, source=source: shutil.copyfile(source, tmp))
            rows.append({"name": e.name, "generation": e.generation, "training_s": e.training_s,
                         "best_normalised": e.best_normalised, "network": target.name})
        doc = {"schema": LADDER_SCHEMA, "object": self.object_name, "bbox": self.bbox,
               "complete": self.complete, "training_budget_s": self.training_budget_s, "keep": self.keep,
               "entries": rows}
        return write_text_atomic(directory / LADDER_FILE, json.dumps(doc, indent=1) + "\n")


def load_ladder(directory: str | Path) -> Ladder:
    """Read `<directory>/ladder.json`; CheckpointError names what is missing or malformed."""
    path = Path(directory) / LADDER_FILE
    try:
        doc = json.loads(path.read_text())
    except OSError as error:
        raise CheckpointError(f"cannot read ladder {path}: {error}") from error
    except ValueError as error:
        raise CheckpointError(f"{path} is not valid JSON: {error}") from error
    if not isinstance(doc, dict) or doc.get("schema") != LADDER_SCHEMA:
        raise CheckpointError(f"{path} is not a NEAT ladder (schema {LADDER_SCHEMA})")
    try:
        entries = tuple(LadderEntry(name=str(r["name"]), generation=int(r["generation"]),
                                    training_s=float(r["training_s"]), best_normalised=float(r["best_normalised"]),
                                    network_path=path.parent / str(r["network"])) for r in doc["entries"])
        ladder = Ladder(object_name=str(doc["object"]), bbox=bool(doc["bbox"]), entries=entries,
                        complete=bool(doc.get("complete", True)), training_budget_s=doc.get("training_budget_s"),
                        keep=doc.get("keep"))
    except (KeyError, TypeError, ValueError) as error:
        raise CheckpointError(f"{path}: malformed ladder: {type(error).__name__}: {error}") from error
    missing = [e.network_path.name for e in entries if not e.network_path.is_file()]
    if missing:
        raise CheckpointError(f"{path}: network files missing beside it: {', '.join(missing)}")
    return ladder


def ladder_of(evolution: Evolution, *, complete: bool, training_budget_s: float | None = None) -> Ladder:
    """The ladder of an evolution's snapshots so far."""
    entries = tuple(LadderEntry(name=s.name, generation=s.generation, training_s=s.training_s,
                                best_normalised=s.best_normalised,
                                network_path=evolution.directory / s.network_file) for s in evolution.snapshots)
    policy = evolution.snapshot_policy
    return Ladder(evolution.config.scene.target, evolution.config.inputs.bounding_box, entries, complete,
                  training_budget_s, policy.keep if policy else None)


def train_ladder(config: EvolutionConfig, directory: str | Path, evaluator: Evaluator, *, training_s: float,
                 policy: SnapshotPolicy, max_generations: int | None = None,
                 on_generation: Callable[[GenerationStats], None] | None = None) -> tuple[Ladder, Evolution]:
    """Evolve until `training_s` of training (or `max_generations`), keeping the ladder.

    Resumes from `directory`'s checkpoint; a run already past the budget only rewrites
    its ladder. The last evaluated generation always becomes the final entry.
    """
    if not training_s > 0 or (max_generations is not None and max_generations < 1):
        raise NeatConfigError(f"a ladder needs a training budget > 0 s and max_generations >= 1, "
                              f"got {training_s} s, {max_generations}")
    evolution = Evolution(config, directory, evaluator, policy)

    def write(complete: bool) -> None:
        ladder_of(evolution, complete=complete, training_budget_s=training_s).write(evolution.directory)

    if evolution.snapshots:
        write(False)  # a kill between checkpoint and ladder.json left it behind
    while evolution.elapsed < training_s and (max_generations is None or evolution.generation < max_generations):
        kept = len(evolution.snapshots)
        stats = evolution.step()
        if len(evolution.snapshots) > kept:
            write(False)
        if on_generation:
            on_generation(stats)
    evolution.snapshot()
    write(True)
    return ladder_of(evolution, complete=True, training_budget_s=training_s), evolution

