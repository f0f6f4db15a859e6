"""The per-iteration record of a learner, computed from the iteration's trajectories.

Shared by the baselines, so that every learner's curve uses the same definitions as
PolicyBoost's (``protocol.md``, curve 1; :class:`agents.base.IterationRecord`).
"""

from __future__ import annotations

import numpy as np

from agents.base import IterationRecord
from agents.sampling import Trajectory


def iteration_record(
    iteration: int,
    trajectories: list[Trajectory],
    env_steps: int,
    wall_time: float,
    time_sampling: float = 0.0,
    time_labels: float = 0.0,
    time_fit: float = 0.0,
) -> IterationRecord:
    """The record of one iteration; ``env_steps`` already counts these trajectories."""
    lengths = np.array([t.length for t in trajectories])
    returns = np.array([t.total_return for t in trajectories])
    return IterationRecord(
        iteration=iteration,
        env_steps=env_steps,
        mean_steps=float(lengths.mean()),
        std_steps=float(lengths.std()),
        mean_return=float(returns.mean()),
        std_return=float(returns.std()),
        mean_trajectory_reward=float(np.mean([t.trajectory_reward for t in trajectories])),
        goal_rate=float(np.mean([t.reached_goal for t in trajectories])),
        wall_time=wall_time,
        time_sampling=time_sampling,
        time_labels=time_labels,
        time_fit=time_fit,
    )
