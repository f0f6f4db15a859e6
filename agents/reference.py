"""Reference controllers of the classic domains: fixed policies that the leaderboard shows
next to the learners.

The project's one controller protocol (the Ms. Pac-Man controllers of
``pb_envs.pacman.controllers`` follow it too):

- ``Controller(env, seed=None)``: built for the env it drives (a single env or a vector
  env: it reads the action space, or more of the env if it needs to); its random draws
  come from a generator seeded with ``seed``; a deterministic controller ignores it.
- ``act(observations, deterministic=False, rows=None)``: the actions for a batch of
  observations the env just returned, ``(n,)``; ``rows`` says which of the env's rows
  they are (None: all of them, in order), for a controller that reads the env's state
  beyond the observation (Ms. Pac-Man's read the game). ``deterministic`` is accepted
  for the common interface with the learners; a controller has no other mode.

``CONTROLLERS`` names them; ``CONTROLLER_ENVS`` says which env ids each fits.
"""

from __future__ import annotations

from typing import Any

import numpy as np
from gymnasium import spaces


def _discrete_space(env: Any, n: int | None = None) -> spaces.Discrete:
    space = getattr(env, "single_action_space", None)
    if space is None:
        space = env.action_space
    if not isinstance(space, spaces.Discrete):
        raise ValueError(f"invalid env action space {space}: expected a Discrete space")
    if n is not None and (space.n != n or space.start != 0):
        raise ValueError(f"invalid env action space {space}: expected Discrete({n})")
    return space


class RandomPolicy:
    """Uniform over a discrete action space, for every env: the floor of every table."""

    def __init__(self, env: Any, seed: int | None = None):
        self.action_space = _discrete_space(env)
        self.rng = np.random.default_rng(seed)

    def act(
        self, observations: np.ndarray, deterministic: bool = False, rows: Any = None
    ) -> np.ndarray:
        n = len(observations)
        return self.action_space.start + self.rng.integers(0, self.action_space.n, size=n)


class CorridorNearerExitPolicy:
    """Corridor World: walk to the nearer exit (left below x = 5, right from x = 5 on).

    The optimal behaviour of the spec (``classic-domains.md``); deterministic.
    """

    MIDDLE = 5.0

    def __init__(self, env: Any, seed: int | None = None):
        self.action_space = _discrete_space(env, 2)

    def act(
        self, observations: np.ndarray, deterministic: bool = False, rows: Any = None
    ) -> np.ndarray:
        position = np.asarray(observations, dtype=np.float64)[:, 0]
        return (position >= self.MIDDLE).astype(np.int64)  # 0 = left, 1 = right


class MountainCarVelocityPolicy:
    """Mountain Car: push with the sign of the velocity (right when v >= 0, else left).

    Pumping energy into the swing every step; at v = 0 (the start can have it) the car
    pushes right. Deterministic.
    """

    def __init__(self, env: Any, seed: int | None = None):
        self.action_space = _discrete_space(env, 3)

    def act(
        self, observations: np.ndarray, deterministic: bool = False, rows: Any = None
    ) -> np.ndarray:
        velocity = np.asarray(observations, dtype=np.float64)[:, 1]
        return np.where(velocity >= 0.0, 2, 0).astype(np.int64)  # 2 = right, 0 = left


CONTROLLERS = {
    "random": RandomPolicy,
    "nearer-exit": CorridorNearerExitPolicy,
    "velocity-sign": MountainCarVelocityPolicy,
}
"""The classic domains' reference controllers by name."""

CONTROLLER_ENVS: dict[str, tuple[str, ...] | None] = {
    "random": None,
    "nearer-exit": ("CorridorWorld-PB-v0",),
    "velocity-sign": ("MountainCar-PB-v0",),
}
"""The env ids each controller is written for (``None``: every env with discrete actions)."""
