"""Distributed grasp evaluation on a Ray cluster (§5.2.4: GraspIt! processes on many computers).

Each actor is a `GraspSimulator` (its world stays loaded) on whichever node Ray
places it; `evaluate` spreads chunks of jobs over the actors and keeps each actor
busy with one chunk at a time. An actor that dies (its node or process is lost) or
does not answer within `job_timeout` is killed, replaced, re-shuffled, and its chunk
re-run; `max_retries` failures of one chunk raise EvaluationFailedError. Results
equal the serial evaluator's (a grasp depends only on its layout and pose).

Ray is imported only when this evaluator is built: it is an optional dependency.
"""

from __future__ import annotations

from collections import deque
from typing import Any, Self

from grasplab.brains.neuroevolution.evaluators import GraspJob, SimulatorSpec
from grasplab.brains.neuroevolution.grasp_evaluation import GraspOutcome
from grasplab.brains.neuroevolution.inputs import SceneObservation
from grasplab.errors import EvaluationFailedError, NeatConfigError


class _SimulatorActor:
    """The body of a Ray actor (decorated with ray.remote in `RayEvaluator`)."""

    def __init__(self, spec: SimulatorSpec) -> None:
        import os

        os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")
        self.simulator = spec.build()

    def shuffle(self, seed: int, n_scenes: int, target_spread: float = 1.0) -> int:
        return len(self.simulator.shuffle(seed, n_scenes, target_spread))

    def get_info(self, index: int) -> SceneObservation:
        return self.simulator.get_info(index)

    def get_quality(self, jobs: list[GraspJob]) -> list[GraspOutcome]:
        return [self.simulator.get_quality(i, pose) for i, pose in jobs]

    def node(self) -> str:
        import ray

        return ray.get_runtime_context().get_node_id()


class RayEvaluator:
    def __init__(self, spec: SimulatorSpec, n_actors: int = 2, *, address: str | None = None,
                 chunk_size: int = 8, job_timeout: float = 60.0, max_retries: int = 3,
                 num_cpus_per_actor: float = 1.0) -> None:
        if n_actors < 1 or chunk_size < 1 or job_timeout <= 0 or max_retries < 0:
            raise NeatConfigError("Ray evaluator needs n_actors >= 1, chunk_size >= 1, job_timeout > 0, "
                                  "max_retries >= 0")
        import ray

        self._ray = ray
        if not ray.is_initialized():
            ray.init(address=address, include_dashboard=False, log_to_driver=False,
                     configure_logging=False)
        self._actor_class = ray.remote(num_cpus=num_cpus_per_actor, max_restarts=0)(_SimulatorActor)
        self.spec, self.chunk_size = spec, chunk_size
        self.job_timeout, self.max_retries = job_timeout, max_retries
        self._shuffle: tuple[int, int, float] | None = None
        self.restarts = 0
        self.actors = [self._start() for _ in range(n_actors)]

    def _start(self) -> Any:
        actor = self._actor_class.remote(self.spec)
        if self._shuffle is not None:
            self._ray.get(actor.shuffle.remote(*self._shuffle), timeout=self.job_timeout)
        return actor

    def _replace(self, index: int) -> None:
        self._ray.kill(self.actors[index], no_restart=True)
        self.restarts += 1
        self.actors[index] = self._start()

    def nodes(self) -> list[str]:
        """The Ray node each actor runs on."""
        return self._ray.get([a.node.remote() for a in self.actors], timeout=self.job_timeout)

    def shuffle(self, seed: int, n_scenes: int, target_spread: float = 1.0) -> None:
        self._shuffle = (seed, n_scenes, target_spread)
        refs = [a.shuffle.remote(*self._shuffle) for a in self.actors]
        for i, ref in enumerate(refs):
            try:
                self._ray.get(ref, timeout=self.job_timeout)
            except (self._ray.exceptions.RayError, self._ray.exceptions.GetTimeoutError):
                self._replace(i)

    def get_info(self, index: int) -> SceneObservation:
        for _ in range(self.max_retries + 1):
            try:
                return self._ray.get(self.actors[0].get_info.remote(index), timeout=self.job_timeout)
            except (self._ray.exceptions.RayActorError, self._ray.exceptions.GetTimeoutError):
                self._replace(0)
        raise EvaluationFailedError(f"get_info for scene {index} failed {self.max_retries + 1} times")

    def evaluate(self, jobs: list[GraspJob]) -> list[GraspOutcome]:
        ray = self._ray
        pending = deque((s, jobs[s:s + self.chunk_size]) for s in range(0, len(jobs), self.chunk_size))
        attempts: dict[int, int] = {}
        results: list[GraspOutcome | None] = [None] * len(jobs)
        running: dict[Any, tuple[int, int, list[GraspJob]]] = {}  # ref → (actor index, start, chunk)

        def submit(i: int) -> None:
            if pending:
                start, chunk = pending.popleft()
                running[self.actors[i].get_quality.remote(chunk)] = (i, start, chunk)

        for i in range(len(self.actors)):
            submit(i)
        while running:
            ready, _ = ray.wait(list(running), num_returns=1, timeout=self.job_timeout)
            if not ready:  # every actor silent for a whole timeout: all hung
                stalled = list(running.items())
            else:
                stalled = []
                ref = ready[0]
                i, start, chunk = running.pop(ref)
                try:
                    outcomes = ray.get(ref)
                    results[start:start + len(outcomes)] = outcomes
                    submit(i)
                    continue
                except ray.exceptions.RayActorError:
                    stalled = [(ref, (i, start, chunk))]
                    running[ref] = (i, start, chunk)
                except ray.exceptions.RayTaskError as error:
                    raise EvaluationFailedError(f"simulator actor failed: {error}") from error
            for ref, (i, start, chunk) in stalled:
                running.pop(ref, None)
                attempts[start] = attempts.get(start, 0) + 1
                if attempts[start] > self.max_retries:
                    raise EvaluationFailedError(f"grasp jobs {start}–{start + len(chunk) - 1} failed "
                                                f"{attempts[start]} times on Ray actors")
                pending.appendleft((start, chunk))
                self._replace(i)
                submit(i)
        return results  # type: ignore[return-value]

    def close(self) -> None:
        for actor in self.actors:
            self._ray.kill(actor, no_restart=True)
        self.actors = []

    def __enter__(self) -> Self:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()
