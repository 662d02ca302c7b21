"""The imprecise-computation runtime (paper 002 §2.3, §5.3): deadlines and monotone quality."""

import time

import pytest

from grasplab.errors import DeadlineError, DeadlineMissedError
from grasplab.realtime.anytime import (
    AnytimeTask,
    Candidate,
    calibrate_guard,
    run_anytime,
)


def _task(increment_s=0.004, n=50, mandatory_s=0.0, wcet=0.005, qualities=None):
    def mandatory():
        time.sleep(mandatory_s)
        return Candidate(0, 0.0, "mandatory")

    def optional(first):
        for i in range(1, n + 1):
            time.sleep(increment_s)
            q = float(i) if qualities is None else qualities[i - 1]
            yield Candidate(i, q, f"optional:{i}")

    return AnytimeTask(mandatory, optional, wcet)


def test_quality_does_not_decrease_with_budget():
    # 20 increments of 4 ms: budgets far apart, so a loaded machine cannot reorder them.
    task = _task(n=20)
    reached = [run_anytime(task, budget).best.quality for budget in (0.016, 0.5, 1.5)]
    assert reached == sorted(reached)
    assert reached[0] < 20 and reached[-1] == 20  # cut early; all optional work done late


def test_a_worse_late_candidate_does_not_replace_a_better_one():
    task = _task(increment_s=0.001, n=5, qualities=[1.0, 3.0, 2.0, 0.5, 2.5])
    r = run_anytime(task, 0.2)
    assert r.best.quality == 3.0 and r.best.stage == "optional:2"
    assert r.increments == 5 and r.met_deadline


def test_a_slow_increment_cannot_make_it_late():
    task = _task(increment_s=0.5, n=3)
    start = time.perf_counter()
    r = run_anytime(task, 0.1, guard_s=0.01)
    took = time.perf_counter() - start
    assert took < 0.4  # not the 0.5 s the increment needs (loose: the machine is shared)
    assert r.best.stage == "mandatory" and r.increments == 0


def test_the_caller_can_wait_for_an_increment_cut_at_the_deadline():
    task = _task(increment_s=0.3, n=1)
    r = run_anytime(task, 0.05, guard_s=0.01)
    assert r.met_deadline and r.increments == 0
    assert not r.background.is_set()  # the cut 0.3 s increment is still running ...
    assert r.wait_background(5.0)  # ... and ends on its own, discarded
    assert r.best.stage == "mandatory"


def test_a_deadline_shorter_than_the_mandatory_part_is_refused():
    with pytest.raises(DeadlineError, match="shorter than the mandatory part"):
        run_anytime(_task(wcet=0.05), 0.03)
    with pytest.raises(DeadlineError, match="positive"):
        run_anytime(_task(), 0.0)


def test_a_mandatory_overrun_is_reported_never_silent():
    task = _task(mandatory_s=0.06, wcet=0.0)
    r = run_anytime(task, 0.03, guard_s=0.001)
    assert not r.met_deadline and r.mandatory_overrun and r.lateness_s > 0.02
    with pytest.raises(DeadlineMissedError, match="mandatory part took"):
        run_anytime(task, 0.03, guard_s=0.001, strict=True)


def test_guard_calibration_is_positive_and_bounded():
    guard = calibrate_guard(samples=10, wait_s=0.002)
    assert 0.001 <= guard < 1.0
