"""Reference controllers of the classic domains and the helicopter: fixed policies that the
leaderboard shows next to the learners.

The project's one controller protocol (the Ms. Pac-Man controllers of
``pb_envs.pacman.controllers`` follow it too):

- ``Controller(env, seed=None)``: built for the env it drives (a single env or a vector
  env: it reads the action space, or more of the env if it needs to); its random draws
  come from a generator seeded with ``seed``; a deterministic controller ignores it.
- ``act(observations, deterministic=False, rows=None)``: the actions for a batch of
  observations the env just returned, ``(n,)``; ``rows`` says which of the env's rows
  they are (None: all of them, in order), for a controller that reads the env's state
  beyond the observation (Ms. Pac-Man's read the game). ``deterministic`` is accepted
  for the common interface with the learners; a controller has no other mode. Discrete
  actions come back as int64 ``(n,)``, continuous ones as float64 ``(n, k)``.

``CONTROLLERS`` names them; ``CONTROLLER_ENVS`` says which env ids each fits.
"""

from __future__ import annotations

from typing import Any

import numpy as np
from gymnasium import spaces


def _action_space(env: Any) -> spaces.Space:
    """The env's action space of one row (a vector env's ``single_action_space``)."""
    space = getattr(env, "single_action_space", None)
    return env.action_space if space is None else space


def _discrete_space(env: Any, n: int | None = None) -> spaces.Discrete:
    space = _action_space(env)
    if not isinstance(space, spaces.Discrete):
        raise ValueError(f"invalid env action space {space}: expected a Discrete space")
    if n is not None and (space.n != n or space.start != 0):
        raise ValueError(f"invalid env action space {space}: expected Discrete({n})")
    return space


def _box_space(env: Any, shape: tuple[int, ...]) -> spaces.Box:
    space = _action_space(env)
    if not isinstance(space, spaces.Box) or space.shape != shape:
        raise ValueError(f"invalid env action space {space}: expected a Box of shape {shape}")
    return space


class RandomPolicy:
    """Uniform over the action space, for every env: the floor of every table.

    A ``Discrete`` space: each action equally likely. A ``Box``: every element uniform
    between its bounds, independently (the helicopter's U(-1, 1) per control), which
    needs finite bounds.
    """

    def __init__(self, env: Any, seed: int | None = None):
        space = _action_space(env)
        if isinstance(space, spaces.Box):
            if not (np.isfinite(space.low).all() and np.isfinite(space.high).all()):
                raise ValueError(
                    f"invalid env action space {space}: expected a Box with finite bounds"
                )
        else:
            space = _discrete_space(env)
        self.action_space = space
        self.rng = np.random.default_rng(seed)

    def act(
        self, observations: np.ndarray, deterministic: bool = False, rows: Any = None
    ) -> np.ndarray:
        n = len(observations)
        space = self.action_space
        if isinstance(space, spaces.Box):
            low, high = space.low.astype(np.float64), space.high.astype(np.float64)
            return self.rng.uniform(low, high, size=(n, *space.shape))
        return space.start + self.rng.integers(0, space.n, size=n)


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


class HelicopterHoverPolicy:
    """The helicopter: the RL-Competition's hand-coded hover controller (``helicopter.md``).

    Linear in the observation (u, v, w, x, y, z, p, q, r, qx, qy, qz):

        a0 = -0.0196·y - 0.0367·v - 0.7475·qx + 0.02    (aileron)
        a1 = -0.0185·x - 0.0322·u + 0.7904·qy           (elevator)
        a2 = -0.1969·qz                                 (rudder)
        a3 = 0.0513·z + 0.1348·w + 0.23                 (collective)

    It hovers all 6000 steps of every episode with the noise on: the spec measured a
    return of about -960 to -995; here the mean over 100 episodes is about -985, with a
    standard deviation of about 57 between episodes. Deterministic.
    """

    def __init__(self, env: Any, seed: int | None = None):
        self.action_space = _box_space(env, (4,))

    def act(
        self, observations: np.ndarray, deterministic: bool = False, rows: Any = None
    ) -> np.ndarray:
        o = np.asarray(observations, dtype=np.float64)
        u, v, w, x, y, z = (o[:, i] for i in range(6))
        qx, qy, qz = o[:, 9], o[:, 10], o[:, 11]
        return np.column_stack((
            -0.0196 * y - 0.0367 * v - 0.7475 * qx + 0.02,
            -0.0185 * x - 0.0322 * u + 0.7904 * qy,
            -0.1969 * qz,
            0.0513 * z + 0.1348 * w + 0.23,
        ))


CONTROLLERS = {
    "random": RandomPolicy,
    "nearer-exit": CorridorNearerExitPolicy,
    "velocity-sign": MountainCarVelocityPolicy,
    "hover": HelicopterHoverPolicy,
}
"""The reference controllers of the classic domains and the helicopter by name."""

CONTROLLER_ENVS: dict[str, tuple[str, ...] | None] = {
    "random": None,
    "nearer-exit": ("CorridorWorld-PB-v0",),
    "velocity-sign": ("MountainCar-PB-v0",),
    "hover": ("HelicopterHover-PB-v0",),
}
"""The env ids each controller is written for (``None``: every env with a ``Discrete`` or
bounded ``Box`` action space)."""
