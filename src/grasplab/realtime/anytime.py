"""An imprecise-computation runtime: a mandatory part, then optional parts cut at a deadline.

Paper 002 §2.3 and §5.3: a real-time task has "a mandatory part that the task must
complete before its deadline to achieve the minimum expected quality, and an optional
part that can be discarded at any time to improve the quality", and the optional
part's result "must be non-decreasing". Here:

* the mandatory part runs first, in the caller's thread; a deadline shorter than its
  declared worst case (plus the guard) is refused before anything runs (DeadlineError),
  and one it overruns is reported (`met_deadline` False, or DeadlineMissedError when
  strict) — never a silent overrun;
* the optional part is an iterator of ever better candidates, run in a worker thread
  that checks a stop flag between increments; the caller's thread wakes `guard_s`
  before the deadline and returns the best candidate so far, whatever the worker is
  doing, so a long increment cannot make it late;
* the result keeps the best-quality candidate seen (ties keep the later one), so its
  quality is non-decreasing in the budget.

An increment already running when the deadline comes finishes in the background and
is discarded (Python threads cannot be killed); its CPU time is the price of the
guarantee.
"""

from __future__ import annotations

import sys
import threading
import time
from collections.abc import Callable, Iterator
from dataclasses import dataclass, field
from typing import Generic, TypeVar

from grasplab.errors import DeadlineError, DeadlineMissedError, InvalidValueError

T = TypeVar("T")
DEFAULT_GUARD_S = 0.010  # s: wake-up margin before the deadline (see `calibrate_guard`)
SWITCH_INTERVAL_S = 0.0005  # s: CPython GIL hand-over interval while the optional part runs
# (default 5 ms), so the returning thread gets the interpreter back within 0.5 ms


@dataclass(frozen=True)
class Candidate(Generic[T]):
    value: T
    quality: float  # the computation's own score (higher is better), not ground truth
    stage: str


@dataclass
class AnytimeResult(Generic[T]):
    best: Candidate[T]
    met_deadline: bool
    mandatory_overrun: bool  # the miss (if any) was the mandatory part's own
    elapsed_s: float  # from start to return
    deadline_s: float
    mandatory_s: float
    increments: int  # optional candidates received before the cut
    stages: list[str] = field(default_factory=list)
    background: threading.Event | None = None  # set once a cut increment has finished too

    def wait_background(self, timeout_s: float) -> bool:
        """Wait (≤ timeout_s) for an increment cut at the deadline to finish in the
        background; True once nothing of this run is left running. A caller that times
        the next task right away would otherwise share the CPU with this one's leftover."""
        return self.background is None or self.background.wait(timeout_s)

    @property
    def lateness_s(self) -> float:
        return max(0.0, self.elapsed_s - self.deadline_s)


@dataclass(frozen=True)
class AnytimeTask(Generic[T]):
    """`mandatory()` → the first candidate; `optional(first)` → better ones, one per increment."""

    mandatory: Callable[[], Candidate[T]]
    optional: Callable[[Candidate[T]], Iterator[Candidate[T]]]
    mandatory_wcet_s: float  # declared worst-case time of the mandatory part (s)

    def __post_init__(self) -> None:
        if not (self.mandatory_wcet_s >= 0.0):
            raise InvalidValueError(f"mandatory_wcet_s must be ≥ 0, got {self.mandatory_wcet_s!r}")


class _Best(Generic[T]):
    def __init__(self, first: Candidate[T]) -> None:
        self._lock = threading.Lock()
        self.best = first
        self.count = 0
        self.stages = [first.stage]

    def offer(self, c: Candidate[T]) -> None:
        with self._lock:
            self.count += 1
            if c.quality >= self.best.quality:
                self.best = c
                self.stages.append(c.stage)

    def snapshot(self) -> tuple[Candidate[T], int, list[str]]:
        with self._lock:
            return self.best, self.count, list(self.stages)


def calibrate_guard(samples: int = 50, wait_s: float = 0.005, clock: Callable[[], float] = time.perf_counter
                    ) -> float:
    """A guard for the current machine load: twice the worst overshoot of a timed wait
    while another thread keeps the interpreter busy, plus 1 ms."""
    stop = threading.Event()

    def spin() -> None:
        x = 0
        while not stop.is_set():
            x += 1

    previous_interval = sys.getswitchinterval()
    sys.setswitchinterval(SWITCH_INTERVAL_S)
    worst = 0.0
    spinner = threading.Thread(target=spin, daemon=True)
    spinner.start()
    try:
        for _ in range(samples):
            start = clock()
            threading.Event().wait(wait_s)
            worst = max(worst, clock() - start - wait_s)
    finally:
        stop.set()
        spinner.join()
        sys.setswitchinterval(previous_interval)
    return 2.0 * worst + 0.001


def run_anytime(task: AnytimeTask[T], deadline_s: float, *, guard_s: float = DEFAULT_GUARD_S,
                strict: bool = False, clock: Callable[[], float] = time.perf_counter
                ) -> AnytimeResult[T]:
    """Run `task` against a deadline `deadline_s` seconds from now."""
    if not (deadline_s > 0.0):
        raise DeadlineError(f"deadline must be a positive number of seconds, got {deadline_s!r}")
    if deadline_s < task.mandatory_wcet_s + guard_s:
        raise DeadlineError(
            f"deadline {deadline_s * 1e3:.1f} ms is shorter than the mandatory part "
            f"({task.mandatory_wcet_s * 1e3:.1f} ms worst case) plus the {guard_s * 1e3:.1f} ms "
            "guard; the task cannot meet it")
    start = clock()
    first = task.mandatory()
    mandatory_s = clock() - start
    if mandatory_s > deadline_s:
        if strict:
            raise DeadlineMissedError(f"mandatory part took {mandatory_s * 1e3:.1f} ms, past the "
                                      f"{deadline_s * 1e3:.1f} ms deadline")
        return AnytimeResult(first, False, True, mandatory_s, deadline_s, mandatory_s, 0,
                             [first.stage])
    best = _Best(first)
    stop, finished = threading.Event(), threading.Event()

    def worker() -> None:
        try:
            for candidate in task.optional(first):
                if stop.is_set():
                    return
                best.offer(candidate)
        finally:
            finished.set()

    previous_interval = sys.getswitchinterval()
    sys.setswitchinterval(SWITCH_INTERVAL_S)
    try:
        threading.Thread(target=worker, name="anytime-optional", daemon=True).start()
        finished.wait(timeout=max(0.0, deadline_s - guard_s - (clock() - start)))
        stop.set()
        candidate, count, stages = best.snapshot()
        elapsed = clock() - start
    finally:
        sys.setswitchinterval(previous_interval)
    if elapsed > deadline_s and strict:
        raise DeadlineMissedError(f"returned after {elapsed * 1e3:.1f} ms, past the "
                                  f"{deadline_s * 1e3:.1f} ms deadline")
    return AnytimeResult(candidate, elapsed <= deadline_s, False, elapsed, deadline_s, mandatory_s,
                         count, stages, finished)
