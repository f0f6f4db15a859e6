"""Run whole episodes of a policy on a native vector env and collect their lengths and returns."""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import gymnasium as gym
import numpy as np


@dataclass(frozen=True)
class EpisodeStats:
    """Per-episode lengths (steps) and undiscounted returns, in episode order."""

    lengths: np.ndarray
    returns: np.ndarray


def run_episodes(
    env: gym.vector.VectorEnv,
    act: Callable[[np.ndarray], np.ndarray],
    episodes: int,
    seed: int,
    on_episode: Callable[[], None] | None = None,
) -> EpisodeStats:
    """Run exactly ``episodes`` episodes, spread over the env's rows.

    Row i runs episodes i, i + K, i + 2K, ... (K = ``num_envs``) and stops when its
    share is done, so that the sample is not biased towards short episodes, which
    would finish first. ``env`` must use NEXT_STEP autoreset (every env of
    ``pb_envs`` does).
    """
    if isinstance(episodes, bool) or not isinstance(episodes, int) or episodes < 1:
        raise ValueError(f"invalid episodes {episodes!r}: expected an int >= 1")
    num_envs = env.num_envs
    quota = np.array([len(range(i, episodes, num_envs)) for i in range(num_envs)])
    done_count = np.zeros(num_envs, dtype=np.int64)
    lengths = np.zeros(num_envs, dtype=np.int64)
    returns = np.zeros(num_envs)
    out_lengths = np.zeros(episodes, dtype=np.int64)
    out_returns = np.zeros(episodes)
    observations, _ = env.reset(seed=seed)
    resetting = np.zeros(num_envs, dtype=np.bool_)
    while (done_count < quota).any():
        actions = act(observations)
        observations, rewards, terminated, truncated, _ = env.step(actions)
        counting = ~resetting & (done_count < quota)
        lengths += counting
        returns += np.where(counting, rewards, 0.0)
        finished = counting & (terminated | truncated)
        for row in np.flatnonzero(finished):
            index = row + num_envs * done_count[row]
            out_lengths[index], out_returns[index] = lengths[row], returns[row]
            done_count[row] += 1
            if on_episode is not None:
                on_episode()
        lengths[finished] = 0
        returns[finished] = 0.0
        resetting = terminated | truncated
    return EpisodeStats(out_lengths, out_returns)
