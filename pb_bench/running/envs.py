"""The vector envs of the leaderboard's protocol (``protocol.md``): the one a learner
trains on and the one every policy is evaluated on.

Both are the env's native vector env in Gymnasium's DISABLED autoreset mode (what the
learners and :func:`agents.episodes.run_episodes` run on), built by the one factory,
:func:`agents.episodes.make_vector_env`, with the leaderboard's
constructor keywords for the env (``leaderboard.toml``, e.g. Ms. Pac-Man's
``decision="junction"``) and the env's registered horizon.

- Training: the "paper" protocol draws a fresh start at every episode; the "authors"
  protocol passes ``fixed_start=True`` (one start drawn per run and reused, as the
  authors' code did).
- Evaluation: always the paper protocol's starts, ``fixed_start`` left at its default
  (False), whatever protocol the policy was trained under.
"""

from __future__ import annotations

from typing import Any

import gymnasium as gym

from agents.episodes import make_vector_env
from pb_bench.results import PROTOCOLS
from pb_core.checks import check_choice


def training_env(
    env_id: str, env_kwargs: dict[str, Any], protocol: str, num_envs: int
) -> gym.vector.VectorEnv:
    """The env a learner trains on under ``protocol``, with ``num_envs`` rows."""
    check_choice("protocol", protocol, PROTOCOLS)
    fixed = {"fixed_start": True} if protocol == "authors" else {}
    return make_vector_env(env_id, num_envs, **env_kwargs, **fixed)


def evaluation_env(env_id: str, env_kwargs: dict[str, Any], episodes: int) -> gym.vector.VectorEnv:
    """A fresh env of ``episodes`` rows for the held-out evaluation (paper-protocol starts)."""
    return make_vector_env(env_id, episodes, **env_kwargs)
