"""Rollouts of a reference controller: n episodes on a native vector env.

The run's seed splits (:func:`pb_core.seeds.split_seed`, as in the learners) into the env's
stream and the controller's, so the two never draw the same numbers.
"""

from __future__ import annotations

from agents.episodes import make_vector_env, run_episodes
from pb_bench.commands.memory import check_episodes_fit
from pb_bench.running.controllers import make_controller
from pb_core.checks import check_positive_int
from pb_core.seeds import seed_int, split_seed
from pb_core.trajectory import Trajectory


def rollout_seeds(seed: int) -> tuple[int, int]:
    """(env reset seed, controller seed) of a rollout with ``seed``."""
    env_seed, controller_seed = split_seed(seed, 2)
    return seed_int(env_seed), seed_int(controller_seed)


def rollout(
    env_id: str, controller: str, episodes: int, seed: int, num_envs: int = 50
) -> list[Trajectory]:
    """``episodes`` episodes of the named controller on ``env_id``, in episode order."""
    episodes = check_episodes_fit("episodes", check_positive_int("episodes", episodes), env_id, {})
    num_envs = check_positive_int("num_envs", num_envs)
    env_seed, controller_seed = rollout_seeds(seed)
    env = make_vector_env(env_id, min(num_envs, episodes))
    try:
        policy = make_controller(controller, env_id, env, controller_seed)
        return run_episodes(
            env, lambda obs, rows: (policy.act(obs, rows=rows), None, None), episodes, env_seed
        )
    finally:
        env.close()
