"""The demonstrations a leaderboard cell names (``"demonstrations": "shipped"``), as the
trajectories PolicyBoost puts into Pool_best (section 3.5).

``"shipped"`` is :data:`demos.SHIPPED_DEMOS`, the 10 scripted first-level Ms. Pac-Man
games of the ``demos`` package, replayed and verified by :func:`demos.load` into the
observation and decision mode of the env the cell trains on (its ``env_kwargs``, the
env's defaults for what they leave out), so the demonstrations' states are the
learner's observations. A worker process loads each mode once.
"""

from __future__ import annotations

import inspect
import json
from functools import cache
from typing import Any

import gymnasium as gym

import demos
import pb_envs
from pb_core.trajectory import Trajectory

DEMONSTRATION_ENVS: dict[str, str] = {"shipped": pb_envs.PACMAN_ID}
"""Each named set of demonstrations and the env it was recorded on."""


def _env_setting(env_id: str, env_kwargs: dict[str, Any], name: str) -> Any:
    """The value of the constructor keyword ``name``: given, or the env's default."""
    if name in env_kwargs:
        return env_kwargs[name]
    creator = gym.envs.registration.load_env_creator(gym.spec(env_id).vector_entry_point)
    return inspect.signature(creator).parameters[name].default


@cache
def _shipped(modes: str) -> tuple[Trajectory, ...]:
    return tuple(demos.load(demos.SHIPPED_DEMOS, **json.loads(modes)))


def resolve_demonstrations(name: str, env_id: str, env_kwargs: dict[str, Any]) -> list[Trajectory]:
    """The trajectories of the demonstrations ``name`` for ``env_id`` with ``env_kwargs``."""
    if name not in DEMONSTRATION_ENVS:
        raise ValueError(
            f"unknown demonstrations {name!r}: expected one of {', '.join(DEMONSTRATION_ENVS)}"
        )
    if env_id != DEMONSTRATION_ENVS[name]:
        raise ValueError(
            f"invalid demonstrations {name!r} for {env_id}: they are "
            f"{DEMONSTRATION_ENVS[name]} games"
        )
    modes = {key: _env_setting(env_id, env_kwargs, key) for key in ("obs_type", "decision")}
    return list(_shipped(json.dumps(modes, sort_keys=True)))
