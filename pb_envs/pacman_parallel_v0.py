"""Ms. Pac-Man with the four ghosts as agents, under PettingZoo's module convention
(``from pb_envs import pacman_parallel_v0``; ``parallel_env()``, ``env()``).

The env lives in :mod:`pb_envs.pacman.parallel`, whose docstring is its manual; this
module re-exports it under the versioned name.
"""

from pb_envs.pacman.parallel import (
    GHOSTS,
    HEADINGS,
    MAX_LAIR_TIME,
    N_GHOST_FEATURES,
    PACMAN,
    PacManParallelEnv,
    deciding_next,
    env,
    ghost_observations,
    parallel_env,
)

__all__ = [
    "GHOSTS",
    "HEADINGS",
    "MAX_LAIR_TIME",
    "N_GHOST_FEATURES",
    "PACMAN",
    "PacManParallelEnv",
    "deciding_next",
    "env",
    "ghost_observations",
    "parallel_env",
]
