"""The paper's domains as Gymnasium environments, registered on ``import pb_envs``.

Gymnasium 1.x discovers no plugins, so importing this package is what registers the
ids. Every env has a string ``entry_point`` (the single env, wrapped by ``TimeLimit``
at ``max_episode_steps``) and a ``vector_entry_point`` (a native numpy vector env,
which ``gymnasium.make_vec(id, num_envs=N)`` returns). The envs that run a
``BatchedDynamics`` (:mod:`pb_envs.classic`: the classic domains and the helicopter)
are registered from one table, :data:`BATCHED_ENVS`; their modules are imported here
for their horizons (their ``HORIZON``), which is why importing the package imports
numba.

How a registered env's episodes are scored is read without building an env:
:func:`episode_scoring`.
"""

from __future__ import annotations

import gymnasium as gym
from gymnasium.envs.registration import load_env_creator

from pb_core.scoring import EpisodeScoring, scoring_of
from pb_envs import acrobot, corridor_world, helicopter, mountain_car

HELICOPTER_ID = "HelicopterHover-PB-v0"
PACMAN_ID = "PacMan-PB-v0"

# id: (module, class name prefix, horizon) of every env that runs a BatchedDynamics, the
# classic domains first; each horizon is its env module's HORIZON, which its vector env's
# default max_episode_steps also is.
BATCHED_ENVS = {
    "CorridorWorld-PB-v0": ("corridor_world", "CorridorWorld", corridor_world.HORIZON),
    "MountainCar-PB-v0": ("mountain_car", "MountainCar", mountain_car.HORIZON),
    "Acrobot-PB-v0": ("acrobot", "Acrobot", acrobot.HORIZON),
    HELICOPTER_ID: ("helicopter", "HelicopterHover", helicopter.HORIZON),
}

CLASSIC_ENV_IDS: tuple[str, ...] = tuple(i for i in BATCHED_ENVS if i != HELICOPTER_ID)
"""The paper's three classic domains (goal tasks scored in steps to goal)."""

CLASSIC_ENVS = {env_id: BATCHED_ENVS[env_id] for env_id in CLASSIC_ENV_IDS}
"""The rows of :data:`BATCHED_ENVS` of the three classic domains."""

ENV_IDS: tuple[str, ...] = (*BATCHED_ENVS, PACMAN_ID)
"""Every id this package registers, in the order the leaderboard shows them."""


def _register() -> None:
    for env_id, (module, name, horizon) in BATCHED_ENVS.items():
        if env_id in gym.registry:
            continue
        gym.register(
            id=env_id,
            entry_point=f"pb_envs.{module}:{name}Env",
            vector_entry_point=f"pb_envs.{module}:{name}VectorEnv",
            max_episode_steps=horizon,
        )
    if PACMAN_ID not in gym.registry:
        # The env truncates itself at 4000 level ticks; TimeLimit's 4000 steps coincide
        # with that in decision="tick" and never bind first in decision="junction".
        gym.register(
            id=PACMAN_ID,
            entry_point="pb_envs.pacman.env:PacManEnv",
            vector_entry_point="pb_envs.pacman.env:PacManVectorEnv",
            max_episode_steps=4000,
        )


def episode_scoring(env_id: str) -> EpisodeScoring:
    """How the episodes of the registered env ``env_id`` are scored, without building it.

    The ``metadata["episode_scoring"]`` of the env class its ``entry_point`` names (the
    class is loaded, not constructed), which every env built from the id carries too;
    :data:`pb_core.scoring.RETURN` for a class that declares none (another package's
    env), as :func:`pb_core.scoring.scoring_of` reads a built env. An unknown id, or an
    entry point that is a factory function rather than an env class (whose scoring only
    a built env would tell), is a one-line ``ValueError``.
    """
    if not isinstance(env_id, str) or env_id not in gym.registry:
        raise ValueError(
            f"unknown env id {env_id!r}: expected a registered id, such as "
            f"{', '.join(ENV_IDS)}"
        )
    entry_point = gym.registry[env_id].entry_point
    env_class = load_env_creator(entry_point) if isinstance(entry_point, str) else entry_point
    if not isinstance(env_class, type):
        raise ValueError(
            f"cannot read the scoring of {env_id!r} without building it: its entry point "
            f"{entry_point!r} is not an env class"
        )
    return scoring_of(env_class)


_register()
