"""The paper's domains as Gymnasium environments, registered on ``import pb_envs``.

Gymnasium 1.x discovers no plugins, so importing this package is what registers the
ids. Every env has a string ``entry_point`` (the single env, wrapped by ``TimeLimit``
at ``max_episode_steps``) and a ``vector_entry_point`` (a native numpy vector env,
which ``gymnasium.make_vec(id, num_envs=N)`` returns). The classic domains' and the
helicopter's modules are imported here for their horizons (their ``HORIZON``), which is
why importing the package imports numba.
"""

from __future__ import annotations

import gymnasium as gym

from pb_envs import acrobot, corridor_world, helicopter, mountain_car

# id: (module, class name prefix, horizon); each horizon is its env module's HORIZON,
# which its vector env's default max_episode_steps also is.
CLASSIC_ENVS = {
    "CorridorWorld-PB-v0": ("corridor_world", "CorridorWorld", corridor_world.HORIZON),
    "MountainCar-PB-v0": ("mountain_car", "MountainCar", mountain_car.HORIZON),
    "Acrobot-PB-v0": ("acrobot", "Acrobot", acrobot.HORIZON),
}
HELICOPTER_ID = "HelicopterHover-PB-v0"
PACMAN_ID = "PacMan-PB-v0"


def _register() -> None:
    for env_id, (module, name, horizon) in CLASSIC_ENVS.items():
        if env_id in gym.registry:
            continue
        gym.register(
            id=env_id,
            entry_point=f"pb_envs.{module}:{name}Env",
            vector_entry_point=f"pb_envs.{module}:{name}VectorEnv",
            max_episode_steps=horizon,
        )
    if HELICOPTER_ID not in gym.registry:
        gym.register(
            id=HELICOPTER_ID,
            entry_point="pb_envs.helicopter:HelicopterHoverEnv",
            vector_entry_point="pb_envs.helicopter:HelicopterHoverVectorEnv",
            max_episode_steps=helicopter.HORIZON,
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


_register()

CLASSIC_ENV_IDS: tuple[str, ...] = tuple(CLASSIC_ENVS)
"""The paper's three classic domains (goal tasks scored in steps to goal)."""

ENV_IDS: tuple[str, ...] = (*CLASSIC_ENV_IDS, HELICOPTER_ID, PACMAN_ID)
"""Every id this package registers, in the order the leaderboard shows them."""
