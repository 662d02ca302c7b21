"""Choose training checkpoint, completion time and optional budget for a deadline (§7.3).

"Figure 23 was meant to be used as a reference to indicate the expected success rate
when pre-conditions are given ... allowing decision-makers to make optimal tradeoffs
between the grasping quality, the task completion time and the training effort."

A `TradeoffMap` is that reference as data: measured success rates per (checkpoint,
completion time, optional budget). `TradeoffMap.read` takes a map file or the
`tradeoff-surface` study's result itself (`from_surface`: Fig. 23 measured on Dreamer's
five-state plan, one entry per ladder entry × completion time). `plan_deadline` picks, among the entries whose
time fits the deadline — mandatory part + optional budget + completion time +
overhead — and whose success rate reaches the target, the one with the least
training effort (then the highest success, then the shortest time); with
prefer="fastest" the shortest total time. If none qualifies it raises
InfeasiblePlanError saying what the deadline allows and what the target needs.
"""

from __future__ import annotations

import json
import math
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import Any, Literal

from grasplab.atomic import write_bytes_atomic
from grasplab.errors import ConfigError, InfeasiblePlanError, InvalidValueError

MAP_SCHEMA = "grasplab.tradeoff-map/1"
SURFACE_EXPERIMENT = "tradeoff-surface"  # grasplab.realtime.surface's result
MANDATORY_MARGIN = 1.5  # declared worst case = 1.5 × the slowest measured (as the anytime study)


@dataclass(frozen=True)
class MapEntry:
    checkpoint: str  # a training checkpoint's name (or a stand-in's)
    training_minutes: float  # training effort behind it (§7.2)
    completion_time_s: float  # T of the reach (§7.1)
    optional_budget_s: float  # time given to the optional part (§5.3)
    success_rate: float  # measured, 0–1
    n_trials: int

    def __post_init__(self) -> None:
        for name in ("training_minutes", "completion_time_s", "optional_budget_s"):
            v = getattr(self, name)
            if not (isinstance(v, (int, float)) and math.isfinite(v) and v >= 0):
                raise InvalidValueError(f"map entry {self.checkpoint!r}: {name} must be ≥ 0, got {v!r}")
        if not (0.0 <= self.success_rate <= 1.0):
            raise InvalidValueError(f"map entry {self.checkpoint!r}: success_rate must be in 0–1, "
                                    f"got {self.success_rate!r}")

    def total_s(self, mandatory_s: float, overhead_s: float) -> float:
        return mandatory_s + self.optional_budget_s + self.completion_time_s + overhead_s


@dataclass(frozen=True)
class TradeoffMap:
    entries: tuple[MapEntry, ...]
    mandatory_s: float  # worst case of the mandatory part (s)
    source: str  # what was measured, for the record

    def to_dict(self) -> dict:
        return {"schema": MAP_SCHEMA, "source": self.source,
                "mandatory_s": self.mandatory_s, "entries": [asdict(e) for e in self.entries]}

    def write(self, path: str | Path) -> Path:
        path = Path(path)
        write_bytes_atomic(path, (json.dumps(self.to_dict(), indent=1) + "\n").encode())
        return path

    @classmethod
    def from_surface(cls, result: dict[str, Any], source: str = SURFACE_EXPERIMENT) -> TradeoffMap:
        """The measured Fig. 23 (a `tradeoff-surface` result) as a map: one entry per
        (ladder entry, completion time), no optional part, the mandatory part declared as
        MANDATORY_MARGIN × the slowest one measured in its trials."""
        metrics = result["summary"]["metrics"]
        entries = tuple(MapEntry(checkpoint=str(c["entry"]), training_minutes=c["training_s"] / 60.0,
                                 completion_time_s=float(c["completion_time"]), optional_budget_s=0.0,
                                 success_rate=float(c["success_rate"]), n_trials=int(c["n"]))
                        for c in metrics["cells"])
        if metrics.get("mandatory_s_max") is None:
            raise ConfigError(f"{source}: the surface has no measured mandatory part")
        return cls(entries, MANDATORY_MARGIN * float(metrics["mandatory_s_max"]),
                   f"{source} (seed {result.get('seed')}, {len(entries)} cells)")

    @classmethod
    def read(cls, path: str | Path) -> TradeoffMap:
        """A tradeoff map file, or a `tradeoff-surface` result file (via `from_surface`)."""
        path = Path(path)
        try:
            raw = json.loads(path.read_text())
            if isinstance(raw, dict) and raw.get("experiment") == SURFACE_EXPERIMENT:
                return cls.from_surface(raw, str(path))
            if raw.get("schema") != MAP_SCHEMA:
                raise ConfigError(f"{path}: not a grasplab tradeoff map or a {SURFACE_EXPERIMENT} "
                                  f"result (schema {raw.get('schema')!r})")
            return cls(tuple(MapEntry(**e) for e in raw["entries"]), float(raw["mandatory_s"]),
                       str(raw.get("source", path.name)))
        except FileNotFoundError:
            raise ConfigError(f"tradeoff map not found: {path}") from None
        except (ValueError, KeyError, TypeError, AttributeError) as exc:
            raise ConfigError(f"{path}: malformed tradeoff map ({exc})") from None


@dataclass(frozen=True)
class Plan:
    entry: MapEntry
    total_s: float
    deadline_s: float
    slack_s: float


def plan_deadline(tradeoff: TradeoffMap, target_success: float, deadline_s: float, *,
                  overhead_s: float = 0.0,
                  prefer: Literal["least-training", "fastest"] = "least-training") -> Plan:
    """The cheapest choice reaching `target_success` within `deadline_s` (see module doc)."""
    if not (0.0 < target_success <= 1.0):
        raise InvalidValueError(f"target success must be in (0, 1], got {target_success!r}")
    if not (deadline_s > 0 and math.isfinite(deadline_s)):
        raise InvalidValueError(f"deadline must be a positive number of seconds, got {deadline_s!r}")
    if not tradeoff.entries:
        raise InfeasiblePlanError("the tradeoff map is empty")
    if deadline_s < tradeoff.mandatory_s + overhead_s:
        raise InfeasiblePlanError(f"deadline {deadline_s:g} s is shorter than the mandatory part "
                                  f"({tradeoff.mandatory_s:g} s) plus overhead ({overhead_s:g} s)")
    m = tradeoff.mandatory_s
    in_time = [e for e in tradeoff.entries if e.total_s(m, overhead_s) <= deadline_s]
    good = [e for e in in_time if e.success_rate >= target_success]
    if not good:
        best = max(in_time, key=lambda e: e.success_rate, default=None)
        reaching = [e for e in tradeoff.entries if e.success_rate >= target_success]
        fastest = min(reaching, key=lambda e: e.total_s(m, overhead_s), default=None)
        allows = (f"the best within {deadline_s:g} s is {best.success_rate:.0%} "
                  f"({best.checkpoint}, T = {best.completion_time_s:g} s)" if best else
                  f"no entry fits {deadline_s:g} s at all")
        needs = (f"{target_success:.0%} needs {fastest.total_s(m, overhead_s):.3f} s "
                 f"({fastest.checkpoint}, T = {fastest.completion_time_s:g} s)" if fastest else
                 f"no entry reaches {target_success:.0%} at any time "
                 f"(max {max(e.success_rate for e in tradeoff.entries):.0%})")
        raise InfeasiblePlanError(f"infeasible: {allows}; {needs}")
    if prefer == "fastest":
        key = lambda e: (e.total_s(m, overhead_s), e.training_minutes, -e.success_rate)
    elif prefer == "least-training":
        key = lambda e: (e.training_minutes, -e.success_rate, e.total_s(m, overhead_s))
    else:
        raise InvalidValueError(f"prefer must be 'least-training' or 'fastest', got {prefer!r}")
    chosen = min(good, key=key)
    total = chosen.total_s(m, overhead_s)
    return Plan(chosen, total, deadline_s, deadline_s - total)
