"""Reference policies: fixed controllers that the leaderboard shows next to learners.

A policy maps a batch of observations to a batch of actions with
``act(observations, deterministic)``; its random draws come from a generator seeded
at construction. Every policy takes ``(action_space, seed)``. ``POLICY_ENVS`` says
which env ids a policy fits (``None``: every env with a Discrete action space).
"""

from __future__ import annotations

import numpy as np
from gymnasium import spaces


def _check_discrete(action_space: spaces.Space, n: int | None = None) -> spaces.Discrete:
    if not isinstance(action_space, spaces.Discrete):
        raise TypeError(f"invalid action space {action_space}: expected a Discrete space")
    if n is not None and (action_space.n != n or action_space.start != 0):
        raise TypeError(f"invalid action space {action_space}: expected Discrete({n})")
    return action_space


class RandomPolicy:
    """Uniform over a discrete action space, for every env: the floor of every table.

    ``deterministic`` is accepted for the common interface and ignored: a uniform
    policy has no greedy action.
    """

    def __init__(self, action_space: spaces.Discrete, seed: int | None = None):
        self.action_space = _check_discrete(action_space)
        self.rng = np.random.default_rng(seed)

    def act(self, observations: np.ndarray, deterministic: bool = False) -> np.ndarray:
        n = len(observations)
        return self.action_space.start + self.rng.integers(0, self.action_space.n, size=n)


class CorridorNearerExitPolicy:
    """Corridor World: walk to the nearer exit (left below x = 5, right from x = 5 on).

    The optimal behaviour of the spec (``classic-domains.md``); it is deterministic, so
    ``seed`` and ``deterministic`` are accepted for the common interface and unused.
    """

    MIDDLE = 5.0

    def __init__(self, action_space: spaces.Discrete, seed: int | None = None):
        self.action_space = _check_discrete(action_space, 2)

    def act(self, observations: np.ndarray, deterministic: bool = False) -> np.ndarray:
        position = np.asarray(observations, dtype=np.float64)[:, 0]
        return (position >= self.MIDDLE).astype(np.int64)  # 0 = left, 1 = right


class MountainCarVelocityPolicy:
    """Mountain Car: push with the sign of the velocity (right when v >= 0, else left).

    Pumping energy into the swing every step; at v = 0 (the start can have it) the car
    pushes right. Deterministic: ``seed`` and ``deterministic`` are unused.
    """

    def __init__(self, action_space: spaces.Discrete, seed: int | None = None):
        self.action_space = _check_discrete(action_space, 3)

    def act(self, observations: np.ndarray, deterministic: bool = False) -> np.ndarray:
        velocity = np.asarray(observations, dtype=np.float64)[:, 1]
        return np.where(velocity >= 0.0, 2, 0).astype(np.int64)  # 2 = right, 0 = left


REFERENCE_POLICIES = {
    "random": RandomPolicy,
    "nearer-exit": CorridorNearerExitPolicy,
    "velocity-sign": MountainCarVelocityPolicy,
}
"""Reference policies by name: each takes ``(action_space, seed)``."""

POLICY_ENVS: dict[str, tuple[str, ...] | None] = {
    "random": None,
    "nearer-exit": ("CorridorWorld-PB-v0",),
    "velocity-sign": ("MountainCar-PB-v0",),
}
"""The env ids each reference policy is written for (``None``: every env)."""


def check_policy_fits(policy: str, env_id: str) -> None:
    """A clear error when the named controller was not written for ``env_id``."""
    if policy not in REFERENCE_POLICIES:
        raise ValueError(
            f"unknown reference policy {policy!r}: expected one of "
            f"{', '.join(sorted(REFERENCE_POLICIES))}"
        )
    envs = POLICY_ENVS[policy]
    if envs is not None and env_id not in envs:
        raise ValueError(
            f"reference policy {policy!r} does not fit {env_id!r}: it is written for "
            f"{', '.join(envs)}"
        )
