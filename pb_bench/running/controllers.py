"""Every reference controller by env: the classic domains' (:mod:`agents.reference`) and
Ms. Pac-Man's (:mod:`pb_envs.pacman.controllers`), which follow one protocol
(``Controller(env, seed)``, ``act(observations, deterministic=False)``)."""

from __future__ import annotations

from typing import Any

import pb_envs
from agents.reference import CONTROLLER_ENVS, CONTROLLERS
from pb_envs.pacman.controllers import CONTROLLERS as PACMAN_CONTROLLERS


def controllers_for(env_id: str) -> dict[str, type]:
    """The controllers that fit ``env_id``, by name."""
    if env_id == pb_envs.PACMAN_ID:
        return dict(PACMAN_CONTROLLERS)
    return {
        name: controller
        for name, controller in CONTROLLERS.items()
        if CONTROLLER_ENVS[name] is None or env_id in CONTROLLER_ENVS[name]
    }


def all_controller_names() -> tuple[str, ...]:
    return tuple(sorted(set(CONTROLLERS) | set(PACMAN_CONTROLLERS)))


def make_controller(name: str, env_id: str, env: Any, seed: int | None) -> Any:
    """The controller ``name`` for ``env``, or a one-line error if it does not fit."""
    fitting = controllers_for(env_id)
    if name not in fitting:
        if name not in all_controller_names():
            raise ValueError(
                f"unknown controller {name!r}: expected one of {', '.join(all_controller_names())}"
            )
        raise ValueError(
            f"controller {name!r} does not fit {env_id!r}: the controllers written for it "
            f"are {', '.join(sorted(fitting))}"
        )
    return fitting[name](env, seed=seed)
