"""Reference policies: fixed controllers that the leaderboard shows next to learners.

A policy maps a batch of observations to a batch of actions with
``act(observations, deterministic)``; its random draws come from a generator seeded
at construction.
"""

from __future__ import annotations

import numpy as np
from gymnasium import spaces


class RandomPolicy:
    """Uniform over a discrete action space, for every env: the floor of every table.

    ``deterministic`` is accepted for the common interface and ignored: a uniform
    policy has no greedy action.
    """

    def __init__(self, action_space: spaces.Discrete, seed: int | None = None):
        if not isinstance(action_space, spaces.Discrete):
            raise TypeError(f"invalid action space {action_space}: expected a Discrete space")
        self.action_space = action_space
        self.rng = np.random.default_rng(seed)

    def act(self, observations: np.ndarray, deterministic: bool = False) -> np.ndarray:
        n = len(observations)
        return self.action_space.start + self.rng.integers(0, self.action_space.n, size=n)


REFERENCE_POLICIES = {"random": RandomPolicy}
"""Reference policies by name: each takes ``(action_space, seed)``."""
