"""A learning run under a wall-time budget, shared by the benchmarks that compare learners
by what they reach in the same minutes (``helicopter.py --curves``, ``pacman_demos.py``)."""

from __future__ import annotations

import contextlib
import time
from typing import Any


class _OutOfTime(Exception):
    """Raised by the callback of a run whose wall-time budget is spent."""


def budgeted_curve(learner: Any, env: Any, iterations: int, seed: int, minutes: float
                   ) -> tuple[list[float], float]:
    """Train ``learner`` on ``env`` for ``iterations`` iterations or until ``minutes`` of
    wall time are spent (the iteration running then is finished): the mean headline
    metric of every iteration's sample, and the seconds taken."""
    curve: list[float] = []

    def record(entry, _learner):
        curve.append(entry.mean_metric)
        if entry.wall_time > 60 * minutes:
            raise _OutOfTime

    clock = time.perf_counter()
    with contextlib.suppress(_OutOfTime):
        learner.learn(env, iterations, seed, callback=record)
    return curve, time.perf_counter() - clock
