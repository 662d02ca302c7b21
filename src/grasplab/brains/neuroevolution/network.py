"""An evolved grasp network as data: export a NEAT genome, load it, run it (§5.2.2, Fig. 6).

The JSON holds the expressed nodes (bias, response, activation, aggregation) and
enabled connections of a feed-forward genome, plus the input/output configuration
it was evolved with, so a brain can run it with no NEAT configuration at hand. It
evaluates exactly as neat-python's FeedForwardNetwork (the same activation and
aggregation functions, the same layer order).
"""

from __future__ import annotations

import json
import os
import tempfile
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import Any

import numpy as np
from neat.activations import ActivationFunctionSet
from neat.aggregations import AggregationFunctionSet
from neat.graphs import feed_forward_layers

from grasplab.brains.neuroevolution.hand_pose import HandPose
from grasplab.brains.neuroevolution.inputs import InputConfig
from grasplab.brains.neuroevolution.outputs import (
    N_OUTPUTS,
    OutputConfig,
    outputs_to_pose,
)
from grasplab.errors import CheckpointError

FORMAT = "grasplab-neat-network"
VERSION = 1
_ACTIVATIONS = ActivationFunctionSet()
_AGGREGATIONS = AggregationFunctionSet()


@dataclass(frozen=True)
class GraspNetwork:
    inputs: tuple[int, ...]  # NEAT input keys (−1, −2, …)
    outputs: tuple[int, ...]  # NEAT output keys (0 … 6)
    nodes: dict[int, dict[str, Any]]  # key → bias, response, activation, aggregation
    connections: tuple[tuple[int, int, float], ...]  # enabled (in, out, weight)
    input_config: InputConfig
    output_config: OutputConfig
    metadata: dict[str, Any]

    @classmethod
    def from_genome(cls, genome: Any, neat_config: Any, input_config: InputConfig,
                    output_config: OutputConfig, metadata: dict[str, Any] | None = None) -> GraspNetwork:
        gc = neat_config.genome_config
        conns = tuple((int(k[0]), int(k[1]), float(c.weight)) for k, c in sorted(genome.connections.items())
                      if c.enabled)
        nodes = {int(k): {"bias": float(n.bias), "response": float(n.response), "activation": n.activation,
                          "aggregation": n.aggregation} for k, n in sorted(genome.nodes.items())}
        return cls(tuple(gc.input_keys), tuple(gc.output_keys), nodes, conns, input_config, output_config,
                   dict(metadata or {}))

    def __post_init__(self) -> None:
        layers, _ = feed_forward_layers(list(self.inputs), list(self.outputs),
                                        [(a, b) for a, b, _ in self.connections])
        links: dict[int, list[tuple[int, float]]] = {}
        for a, b, w in self.connections:
            links.setdefault(b, []).append((a, w))
        order = [n for layer in layers for n in layer]
        object.__setattr__(self, "_order", order)
        object.__setattr__(self, "_links", links)

    @property
    def n_hidden(self) -> int:
        return len(set(self.nodes) - set(self.outputs))

    def activate(self, x: np.ndarray) -> np.ndarray:
        """The 7 outputs for an input vector (neat-python's feed-forward semantics)."""
        x = np.asarray(x, dtype=float)
        if x.shape != (len(self.inputs),):
            raise CheckpointError(f"network takes {len(self.inputs)} inputs, got {x.shape}")
        values: dict[int, float] = {k: 0.0 for k in self.outputs}
        values.update(zip(self.inputs, x.tolist()))
        for node in self._order:  # type: ignore[attr-defined]
            spec = self.nodes[node]
            s = _AGGREGATIONS.get(spec["aggregation"])([values[i] * w for i, w in self._links.get(node, [])])  # type: ignore[attr-defined]
            values[node] = _ACTIVATIONS.get(spec["activation"])(spec["bias"] + spec["response"] * s)
        return np.array([values[k] for k in self.outputs])

    def pose(self, x: np.ndarray, origin_xy: tuple[float, float] | None = None) -> HandPose:
        return outputs_to_pose(self.activate(x), self.output_config,
                               origin_xy if self.input_config.bounding_box or self.input_config.click_origin
                               else None)

    # -- files ------------------------------------------------------------
    def to_dict(self) -> dict[str, Any]:
        return {"format": FORMAT, "version": VERSION, "inputs": list(self.inputs), "outputs": list(self.outputs),
                "nodes": {str(k): v for k, v in self.nodes.items()},
                "connections": [list(c) for c in self.connections],
                "input_config": asdict(self.input_config), "output_config": asdict(self.output_config),
                "metadata": self.metadata}

    def save(self, path: str | Path) -> Path:
        """Write atomically (temp file + os.replace)."""
        path = Path(path)
        path.parent.mkdir(parents=True, exist_ok=True)
        fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=path.name, suffix=".tmp")
        with os.fdopen(fd, "w") as f:
            json.dump(self.to_dict(), f, indent=1)
        os.chmod(tmp, 0o644)  # mkstemp makes it private; networks are shared files
        os.replace(tmp, path)
        return path

    @classmethod
    def load(cls, path: str | Path) -> GraspNetwork:
        try:
            data = json.loads(Path(path).read_text())
        except (OSError, ValueError) as error:
            raise CheckpointError(f"cannot read network file {path}: {error}") from error
        if not isinstance(data, dict) or data.get("format") != FORMAT:
            raise CheckpointError(f"{path} is not a grasplab NEAT network file")
        if data.get("version") != VERSION:
            raise CheckpointError(f"{path}: network format version {data.get('version')}, need {VERSION}")
        try:
            ic, oc = data["input_config"], data["output_config"]
            net = cls(tuple(data["inputs"]), tuple(data["outputs"]),
                      {int(k): v for k, v in data["nodes"].items()},
                      tuple((int(a), int(b), float(w)) for a, b, w in data["connections"]),
                      InputConfig(**{k: tuple(v) if isinstance(v, list) else v for k, v in ic.items()}),
                      OutputConfig(**{k: tuple(v) if isinstance(v, list) else v for k, v in oc.items()}),
                      data.get("metadata", {}))
        except (KeyError, TypeError, ValueError) as error:
            raise CheckpointError(f"{path}: malformed network file: {error}") from error
        if len(net.outputs) != N_OUTPUTS or len(net.inputs) != net.input_config.n_inputs:
            raise CheckpointError(f"{path}: network has {len(net.inputs)} inputs / {len(net.outputs)} outputs, "
                                  f"its input config needs {net.input_config.n_inputs} / {N_OUTPUTS}")
        return net
